// The soup's own operations: bounding box, appending and splitting by file, exact welding.
#include "hulk/soup/soup.hpp"

#include <algorithm>

#include "soup/welder.hpp"

namespace hulk {

Box3 TriangleSoup::bbox() const {
  Box3 b;
  for (const Tri& t : triangles)
    for (int k = 0; k < 3; ++k) b.add(points[t[k]]);
  return b;
}

void append_soup(TriangleSoup& into, const TriangleSoup& part) {
  auto file_base = static_cast<std::uint32_t>(into.files.size());
  auto patch_base = static_cast<std::uint32_t>(into.patch_names.size());
  into.files.insert(into.files.end(), part.files.begin(), part.files.end());
  into.patch_names.insert(into.patch_names.end(), part.patch_names.begin(), part.patch_names.end());
  for (auto f : part.file_of_patch) into.file_of_patch.push_back(file_base + f);
  detail::Welder welder(into.points, into.points.size() + part.points.size());
  std::vector<std::uint32_t> remap(part.points.size());
  for (std::size_t i = 0; i < part.points.size(); ++i) remap[i] = welder.index_of(part.points[i]);
  into.triangles.reserve(into.triangles.size() + part.triangles.size());
  for (std::size_t t = 0; t < part.triangles.size(); ++t) {
    const Tri& tri = part.triangles[t];
    into.triangles.push_back({remap[tri[0]], remap[tri[1]], remap[tri[2]]});
    into.patch.push_back(patch_base + part.patch[t]);
  }
}

std::vector<std::uint32_t> file_of_triangles(const TriangleSoup& soup) {
  std::vector<std::uint32_t> file(soup.triangles.size(), 0);
  for (std::size_t t = 0; t < file.size() && t < soup.patch.size(); ++t) {
    const std::uint32_t patch = soup.patch[t];
    if (patch < soup.file_of_patch.size() && soup.file_of_patch[patch] < soup.files.size())
      file[t] = soup.file_of_patch[patch];
  }
  return file;
}

std::vector<TriangleSoup> split_by_file(const TriangleSoup& soup,
                                        std::vector<std::vector<std::uint32_t>>* triangle_of) {
  const std::size_t nfiles = std::max<std::size_t>(1, soup.files.size());
  const std::vector<std::uint32_t> file = file_of_triangles(soup);
  std::vector<TriangleSoup> parts(nfiles);
  std::vector<std::vector<std::uint32_t>> origin(nfiles);
  std::vector<std::vector<std::uint32_t>> remap(nfiles);
  std::vector<std::vector<std::uint32_t>> patch_remap(nfiles);
  constexpr std::uint32_t kNone = ~0u;
  std::vector<std::size_t> count(nfiles, 0);
  for (std::uint32_t f : file) ++count[f];
  for (std::size_t f = 0; f < nfiles; ++f) {
    parts[f].name = soup.name;
    if (f < soup.files.size()) parts[f].files = {soup.files[f]};
    parts[f].triangles.reserve(count[f]);
    parts[f].patch.reserve(count[f]);
    origin[f].reserve(count[f]);
  }
  for (std::size_t t = 0; t < soup.triangles.size(); ++t) {
    const std::uint32_t f = file[t];
    std::uint32_t patch = t < soup.patch.size() ? soup.patch[t] : 0;
    if (patch >= soup.patch_names.size()) patch = 0;
    TriangleSoup& part = parts[f];
    auto& m = remap[f];
    if (m.empty()) m.assign(soup.points.size(), kNone);
    auto& pm = patch_remap[f];
    if (pm.empty()) pm.assign(std::max<std::size_t>(1, soup.patch_names.size()), kNone);
    if (pm[patch] == kNone) {
      pm[patch] = static_cast<std::uint32_t>(part.patch_names.size());
      part.patch_names.push_back(patch < soup.patch_names.size() ? soup.patch_names[patch] : soup.name);
      part.file_of_patch.push_back(0);
    }
    Tri tri;
    for (int c = 0; c < 3; ++c) {
      std::uint32_t v = soup.triangles[t][c];
      if (m[v] == kNone) {
        m[v] = static_cast<std::uint32_t>(part.points.size());
        part.points.push_back(soup.points[v]);
      }
      tri[c] = m[v];
    }
    part.triangles.push_back(tri);
    part.patch.push_back(pm[patch]);
    origin[f].push_back(static_cast<std::uint32_t>(t));
  }
  std::vector<TriangleSoup> kept;
  if (triangle_of) triangle_of->clear();
  for (std::size_t f = 0; f < nfiles; ++f) {
    if (parts[f].triangles.empty()) continue;
    kept.push_back(std::move(parts[f]));
    if (triangle_of) triangle_of->push_back(std::move(origin[f]));
  }
  return kept;
}

void weld_into(TriangleSoup& soup, const std::vector<Vec3>& corners) {
  detail::Welder welder(soup.points, soup.points.size() + corners.size() / 2 + 16);
  if (soup.patch_names.empty()) {
    soup.patch_names.push_back(soup.name.empty() ? "solid" : soup.name);
    soup.file_of_patch.push_back(0);
  }
  for (std::size_t i = 0; i + 2 < corners.size(); i += 3) {
    soup.triangles.push_back(
        {welder.index_of(corners[i]), welder.index_of(corners[i + 1]), welder.index_of(corners[i + 2])});
    soup.patch.push_back(0);
  }
}

WeldMap weld_exact(const std::vector<Vec3>& points) {
  WeldMap w;
  w.canon.resize(points.size());
  w.points.reserve(points.size());
  detail::Welder welder(w.points, points.size());
  for (std::size_t i = 0; i < points.size(); ++i) w.canon[i] = welder.index_of(points[i]);
  return w;
}

}  // namespace hulk
