// check_solid: a solid made of several closed files (faulted formations) is checked part by
// part, and its parts against each other (touching is fine, overlapping is not).
#include "check_internal.hpp"

namespace hulk {
namespace detail {

std::vector<Part> split_parts(const TriangleSoup& soup, const CheckOptions& opt, WeldMap* weld_out) {
  if (soup.files.size() < 2 || soup.patch.size() != soup.triangles.size()) return {};
  // Split the welded soup, so that each part's points are distinct and its topology stage
  // needs no weld of its own.
  WeldMap weld = weld_exact(soup.points);
  std::vector<std::vector<std::uint32_t>> origin;
  std::vector<TriangleSoup> files;
  {
    TriangleSoup welded;
    welded.name = soup.name;
    welded.files = soup.files;
    welded.patch = soup.patch;
    welded.patch_names = soup.patch_names;
    welded.file_of_patch = soup.file_of_patch;
    welded.points = weld.points;
    welded.triangles.resize(soup.triangles.size());
    for (std::size_t t = 0; t < soup.triangles.size(); ++t)
      for (int c = 0; c < 3; ++c) welded.triangles[t][c] = weld.canon[soup.triangles[t][c]];
    files = split_by_file(welded, &origin);
  }
  if (files.size() < 2) return {};
  std::vector<Part> parts(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    Part& p = parts[i];
    p.soup = std::move(files[i]);
    p.soup.name = soup.name + "#" + std::to_string(i + 1);
    p.tri = std::move(origin[i]);
    analyze_topology(p.soup, opt, p.prep, p.check, true);
    // Parts mode only when every file is closed by itself (every edge used at least twice).
    // Without a triangle with a repeated vertex, that is the topology stage's "no boundary
    // edge"; with one, ask the edge count of all triangles, as it stands.
    const bool collapsed = std::any_of(p.prep.tris.begin(), p.prep.tris.end(),
                                       [](const Tri& f) { return f[0] == f[1] || f[1] == f[2] || f[0] == f[2]; });
    if (collapsed ? !soup::closed(p.soup.triangles) : p.check.boundary_edges.any()) return {};
  }
  if (weld_out) *weld_out = std::move(weld);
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
  if (opt.edge_uses) opt.edge_uses->clear();  // this check's lists only
  WeldMap weld;
  std::vector<detail::Part> parts = detail::split_parts(soup, opt, &weld);
  if (parts.empty()) return detail::check_part(soup, opt);

  const std::size_t k = opt.examples;
  SolidCheck out;
  {
    // The whole solid's distinct points, box and volume; its topology is the parts'.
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
  for (detail::Part& p : parts) {
    SolidCheck c = std::move(p.check);
    detail::check_geometry(p.prep, opt, c);
    if (opt.edge_uses) opt.edge_uses->push_back(std::move(p.prep.edges));
    p.prep = {};  // done with it: the next part's stages need the memory more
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
    const bool stop = opt.stop_at_first_defect && detail::early_defect(c);
    checks.push_back(std::move(c));
    if (opt.part_overlaps) soups.push_back(std::move(p.soup));
    if (stop) return out;  // the merged defect makes valid() false; the other parts need no look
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
