// check_solid: a solid made of several closed files (faulted formations) is checked part by
// part, and its parts against each other (touching is fine, overlapping is not).
#include <unordered_map>

#include "check_internal.hpp"

namespace hulk {
namespace detail {

std::vector<Part> split_parts(const TriangleSoup& soup) {
  const std::size_t nt = soup.triangles.size();
  if (soup.files.size() < 2 || soup.patch.size() != nt) return {};
  std::vector<std::uint32_t> file_of(nt);
  std::uint32_t nfiles = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    std::uint32_t p = soup.patch[t];
    if (p >= soup.file_of_patch.size()) return {};
    file_of[t] = soup.file_of_patch[p];
    nfiles = std::max(nfiles, file_of[t] + 1);
  }
  std::vector<Part> parts(nfiles);
  std::vector<std::unordered_map<std::uint32_t, std::uint32_t>> remap(nfiles);
  for (std::size_t t = 0; t < nt; ++t) {
    Part& part = parts[file_of[t]];
    auto& m = remap[file_of[t]];
    Tri f;
    for (int c = 0; c < 3; ++c) {
      auto [it, fresh] = m.try_emplace(soup.triangles[t][c], static_cast<std::uint32_t>(part.soup.points.size()));
      if (fresh) part.soup.points.push_back(soup.points[soup.triangles[t][c]]);
      f[c] = it->second;
    }
    part.soup.triangles.push_back(f);
    part.tri.push_back(static_cast<std::uint32_t>(t));
  }
  std::erase_if(parts, [](const Part& p) { return p.soup.triangles.empty(); });
  if (parts.size() < 2) return {};
  // Parts mode only when every file is closed by itself (no edge used exactly once).
  for (std::size_t i = 0; i < parts.size(); ++i) {
    Part& p = parts[i];
    std::vector<std::uint64_t> keys;
    keys.reserve(3 * p.soup.triangles.size());
    for (const Tri& f : p.soup.triangles)
      for (int c = 0; c < 3; ++c) {
        std::uint64_t u = f[c], v = f[(c + 1) % 3];
        if (u != v) keys.push_back((std::min(u, v) << 32) | std::max(u, v));
      }
    std::sort(keys.begin(), keys.end());
    for (std::size_t k = 0; k < keys.size();) {
      std::size_t j = k;
      while (j < keys.size() && keys[j] == keys[k]) ++j;
      if (j - k == 1) return {};
      k = j;
    }
    p.soup.name = soup.name + "#" + std::to_string(i + 1);
  }
  for (auto& p : parts) {
    std::uint32_t f = soup.file_of_patch[soup.patch[p.tri[0]]];
    if (f < soup.files.size()) p.soup.files = {soup.files[f]};
  }
  return parts;
}

}  // namespace detail

namespace {

void merge_defect(Defect& into, const Defect& part, const std::vector<std::uint32_t>& tri, std::size_t k) {
  into.count += part.count;
  for (auto t : part.triangles) detail::keep_smallest(into.triangles, static_cast<std::size_t>(tri[t]), k);
}

}  // namespace

SolidCheck check_solid(const TriangleSoup& soup, const CheckOptions& opt) {
  std::vector<detail::Part> parts = detail::split_parts(soup);
  if (parts.empty()) return detail::check_part(soup, opt);

  const std::size_t k = opt.examples;
  SolidCheck out;
  detail::Prepared whole;
  {
    SolidCheck scratch;
    detail::analyze_topology(soup, opt, whole, scratch);
    out.vertices = scratch.vertices;
    out.bbox = scratch.bbox;
    whole.shell.assign(whole.tris.size(), 0);  // only the total volume is wanted
    whole.shells = 1;
    detail::Volumes v = detail::exact_volumes(whole);
    out.volume = v.total;
    out.volume_sign = v.total_sign;
  }
  out.name = soup.name;
  out.files = soup.files;
  out.triangles = soup.triangles.size();
  out.parts = parts.size();
  out.self_intersections_checked = opt.self_intersections;
  out.nesting_checked = true;
  std::vector<SolidCheck> checks;
  std::vector<TriangleSoup> soups;
  for (const detail::Part& p : parts) {
    SolidCheck c = detail::check_part(p.soup, opt);
    merge_defect(out.degenerate, c.degenerate, p.tri, k);
    merge_defect(out.duplicate, c.duplicate, p.tri, k);
    merge_defect(out.boundary_edges, c.boundary_edges, p.tri, k);
    merge_defect(out.non_manifold_edges, c.non_manifold_edges, p.tri, k);
    merge_defect(out.non_manifold_vertices, c.non_manifold_vertices, p.tri, k);
    merge_defect(out.inconsistent_edges, c.inconsistent_edges, p.tri, k);
    merge_defect(out.self_intersections, c.self_intersections, p.tri, k);
    merge_defect(out.misoriented_shells, c.misoriented_shells, p.tri, k);
    for (auto& pr : c.self_intersection_pairs) {
      std::size_t a = p.tri[pr[0]], b = p.tri[pr[1]];
      detail::keep_smallest(out.self_intersection_pairs, {std::min(a, b), std::max(a, b)}, k);
    }
    out.boundary_loops += c.boundary_loops;
    out.shells += c.shells;
    out.self_intersections_checked = out.self_intersections_checked && c.self_intersections_checked;
    out.nesting_checked = out.nesting_checked && c.nesting_checked;
    checks.push_back(std::move(c));
    soups.push_back(p.soup);
  }
  if (!opt.part_overlaps) return out;
  OverlapReport r = check_overlaps(soups, checks, opt);
  out.overlapping_parts.count = r.overlaps.size();
  for (const Overlap& o : r.overlaps)
    for (auto& e : o.examples) {
      detail::keep_smallest(out.overlapping_parts.triangles, static_cast<std::size_t>(parts[o.a].tri[e[0]]), k);
      detail::keep_smallest(out.overlapping_parts.triangles, static_cast<std::size_t>(parts[o.b].tri[e[1]]), k);
    }
  return out;
}

}  // namespace hulk
