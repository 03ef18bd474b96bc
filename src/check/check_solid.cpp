// check_solid: a solid made of several closed files (faulted formations) is checked part by
// part, and its parts against each other (touching is fine, overlapping is not).
#include "check_internal.hpp"

namespace hulk {
namespace detail {

std::vector<Part> split_parts(const TriangleSoup& soup) {
  if (soup.files.size() < 2 || soup.patch.size() != soup.triangles.size()) return {};
  std::vector<std::vector<std::uint32_t>> origin;
  std::vector<TriangleSoup> files = split_by_file(soup, &origin);
  if (files.size() < 2) return {};
  // Parts mode only when every file is closed by itself.
  for (const TriangleSoup& f : files)
    if (!soup::closed(f.triangles)) return {};
  std::vector<Part> parts(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    parts[i].soup = std::move(files[i]);
    parts[i].soup.name = soup.name + "#" + std::to_string(i + 1);
    parts[i].tri = std::move(origin[i]);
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
  {
    // The whole solid's distinct points, box and volume; its topology is the parts'.
    const WeldMap weld = weld_exact(soup.points);
    std::vector<std::uint8_t> used(weld.points.size(), 0);
    for (const Tri& t : soup.triangles)
      for (std::uint32_t v : t) used[weld.canon[v]] = 1;
    out.vertices = 0;
    out.bbox = Box3{};
    for (std::size_t i = 0; i < used.size(); ++i)
      if (used[i]) {
        ++out.vertices;
        out.bbox.add(weld.points[i]);
      }
    // The signed volume is a sum over triangles: welding does not change it.
    const std::vector<std::uint32_t> one_shell(soup.triangles.size(), 0);
    const detail::Volumes v = soup::exact_volumes(soup.points, soup.triangles, one_shell, 1);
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
