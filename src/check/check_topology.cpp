// check_solid: exact welding, degenerate and duplicate triangles, edge and vertex topology,
// shells, then the geometric stages (volume, self-intersections, shell nesting).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>


#include "common/disjoint_sets.hpp"
#include "check_internal.hpp"
#include "hulk/common/parallel.hpp"

namespace hulk {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;


void add_example(Defect& d, std::size_t t, std::size_t k) { detail::keep_smallest(d.triangles, t, k); }

}  // namespace

bool SolidCheck::valid() const {
  return triangles > 0 && !degenerate.any() && !duplicate.any() && closed() && manifold() &&
         oriented() && self_intersections_checked && !self_intersections.any() &&
         volume_sign > 0 && nesting_checked && !misoriented_shells.any() && !overlapping_parts.any();
}

namespace detail {

void analyze_topology(const TriangleSoup& soup, const CheckOptions& opt, Prepared& prep,
                      SolidCheck& out, bool welded) {
  const std::size_t k = opt.examples;
  const std::size_t nt = soup.triangles.size();
  out.name = soup.name;
  out.files = soup.files;
  out.triangles = nt;

  // Weld on exact coordinates (-0 and +0 are the same point), unless the caller did.
  if (welded) {
    prep.points = soup.points;
    prep.tris = soup.triangles;
  } else {
    WeldMap weld = weld_exact(soup.points);
    const std::vector<std::uint32_t>& canon = weld.canon;
    prep.points = std::move(weld.points);
    prep.tris.resize(nt);
    for (std::size_t t = 0; t < nt; ++t)
      for (int c = 0; c < 3; ++c) prep.tris[t][c] = canon[soup.triangles[t][c]];
  }
  std::vector<std::uint8_t> used(prep.points.size(), 0);
  for (const Tri& f : prep.tris)
    for (std::uint32_t v : f) used[v] = 1;
  out.vertices = std::count(used.begin(), used.end(), std::uint8_t(1));
  out.bbox = Box3{};
  for (std::size_t i = 0; i < used.size(); ++i)
    if (used[i]) out.bbox.add(prep.points[i]);

  // Degenerate: a repeated vertex, or three collinear points (exact predicate).
  prep.degenerate.assign(nt, 0);
  std::vector<std::uint8_t> collapsed(nt, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    const Tri& f = prep.tris[t];
    bool bad = f[0] == f[1] || f[1] == f[2] || f[0] == f[2];
    collapsed[t] = bad;
    if (!bad) {
      const Vec3 &a = prep.points[f[0]], &b = prep.points[f[1]], &c = prep.points[f[2]];
      bad = CGAL::collinear(K::Point_3(a.x, a.y, a.z), K::Point_3(b.x, b.y, b.z),
                            K::Point_3(c.x, c.y, c.z));
    }
    if (bad) {
      prep.degenerate[t] = 1;
      ++out.degenerate.count;
      add_example(out.degenerate, t, k);
    }
  }
  prep.skip = prep.degenerate;

  // Duplicates: same vertex set, either orientation; the first occurrence is kept.
  {
    const std::vector<std::uint8_t> later = soup::later_duplicates(prep.tris);
    for (std::size_t t = 0; t < nt; ++t)
      if (later[t]) {
        prep.skip[t] = 1;
        ++out.duplicate.count;
        add_example(out.duplicate, t, k);
      }
  }

  // Edges of triangles without a repeated vertex, each use as corner 3t+c (the edge runs from
  // corner c to corner c+1).
  std::vector<soup::EdgeUse> edges = soup::edge_uses(prep.tris, collapsed);
  auto corner_of = [](const soup::EdgeUse& e) { return 3 * e.t + e.c; };
  DisjointSets corner_dsu(3 * nt), vert_dsu(prep.points.size());
  std::vector<std::uint8_t> on_boundary(prep.points.size(), 0);
  soup::for_each_edge(edges, [&](std::size_t i, std::size_t j) {
    const std::size_t n = j - i;
    const std::uint32_t lo = edges[i].a, hi = edges[i].b;
    if (n == 1) {
      ++out.boundary_edges.count;
      add_example(out.boundary_edges, edges[i].t, k);
      vert_dsu.unite(lo, hi);
      on_boundary[lo] = on_boundary[hi] = 1;
    } else if (n > 2) {
      ++out.non_manifold_edges.count;
      for (std::size_t e = i; e < j; ++e) add_example(out.non_manifold_edges, edges[e].t, k);
    } else if (edges[i].forward == edges[i + 1].forward) {
      ++out.inconsistent_edges.count;
      add_example(out.inconsistent_edges, edges[i].t, k);
      add_example(out.inconsistent_edges, edges[i + 1].t, k);
    }
    // Fans around each endpoint are joined through this edge, whatever its multiplicity.
    for (std::size_t e = i + 1; e < j; ++e) {
      const std::uint32_t c0 = corner_of(edges[i]), c1 = corner_of(edges[e]);
      auto corner_at = [&](const soup::EdgeUse& u, std::uint32_t c, std::uint32_t v) {
        const bool starts_at_v = (u.forward ? u.a : u.b) == v;
        return starts_at_v ? c : 3 * u.t + (u.c + 1) % 3;
      };
      corner_dsu.unite(corner_at(edges[i], c0, lo), corner_at(edges[e], c1, lo));
      corner_dsu.unite(corner_at(edges[i], c0, hi), corner_at(edges[e], c1, hi));
    }
  });
  for (std::size_t v = 0; v < on_boundary.size(); ++v)
    if (on_boundary[v] && vert_dsu.find(static_cast<std::uint32_t>(v)) == v) ++out.boundary_loops;

  // Non-manifold vertices: the corners at a vertex fall into more than one fan.
  std::vector<std::uint32_t> fan(prep.points.size(), detail::kNone);
  std::vector<std::uint8_t> bad_vertex(prep.points.size(), 0);
  for (std::size_t t = 0; t < nt; ++t) {
    if (collapsed[t]) continue;
    for (int c = 0; c < 3; ++c) {
      std::uint32_t v = prep.tris[t][c], r = corner_dsu.find(static_cast<std::uint32_t>(3 * t + c));
      if (fan[v] == detail::kNone) fan[v] = r;
      else if (fan[v] != r && !bad_vertex[v]) {
        bad_vertex[v] = 1;
        ++out.non_manifold_vertices.count;
      }
    }
  }
  if (out.non_manifold_vertices.any())
    for (std::size_t t = 0; t < nt && out.non_manifold_vertices.triangles.size() < k; ++t)
      if (!collapsed[t] && (bad_vertex[prep.tris[t][0]] || bad_vertex[prep.tris[t][1]] ||
                            bad_vertex[prep.tris[t][2]]))
        out.non_manifold_vertices.triangles.push_back(t);

  soup::Shells shells = soup::shells_of(nt, edges, collapsed);
  prep.shell = std::move(shells.of);
  prep.shells = shells.count;
  out.shells = prep.shells;
  if (opt.edge_uses) prep.edges = std::move(edges);
}

}  // namespace detail

namespace {

// Orientation of nested shells: a shell at even depth (inside 0, 2, ... other shells) must
// enclose positive volume, one at odd depth (a cavity) negative. Needs a closed, manifold,
// intersection-free soup.
void check_nesting(const detail::Prepared& prep, const detail::Volumes& vol, std::size_t k,
                   SolidCheck& out) {
  const std::size_t ns = prep.shells;
  const soup::ShellNesting nesting = soup::shell_nesting(prep.points, prep.tris, prep.shell, ns);
  out.nesting_checked = nesting.decided;
  if (!nesting.decided) return;
  std::vector<std::size_t> first(ns, detail::kNone);
  for (std::size_t t = prep.tris.size(); t-- > 0;)
    if (prep.shell[t] != detail::kNone) first[prep.shell[t]] = t;
  for (std::size_t s = 0; s < ns; ++s) {
    const int want = nesting.depth[s] % 2 == 0 ? 1 : -1;
    if (vol.shell_sign[s] != want) {
      ++out.misoriented_shells.count;
      add_example(out.misoriented_shells, first[s], k);
    }
  }
}

}  // namespace

namespace detail {

SolidCheck check_part(const TriangleSoup& soup, const CheckOptions& opt) {
  SolidCheck out;
  detail::Prepared prep;
  detail::analyze_topology(soup, opt, prep, out);
  if (opt.edge_uses) opt.edge_uses->push_back(std::move(prep.edges));
  check_geometry(prep, opt, out);
  return out;
}

void check_geometry(const Prepared& prep, const CheckOptions& opt, SolidCheck& out) {
  if (opt.stop_at_first_defect && detail::topology_defect(out)) return;
  const detail::Volumes vol = detail::exact_volumes(prep);
  out.volume = vol.total;
  out.volume_sign = vol.total_sign;
  if (opt.stop_at_first_defect && out.volume_sign <= 0) return;

  if (opt.self_intersections) {
    const unsigned threads = resolve_threads(opt.threads);
    detail::PairList si = detail::find_self_intersections(prep, opt.examples, threads);
    out.self_intersections.count = si.count;
    out.self_intersection_pairs = si.smallest;
    for (auto& pr : si.smallest) {
      add_example(out.self_intersections, pr[0], opt.examples);
      add_example(out.self_intersections, pr[1], opt.examples);
    }
    out.self_intersections_checked = true;
  }
  // Shell orientation is only meaningful on a closed oriented manifold.
  if (out.closed() && out.manifold() && out.oriented() && !out.self_intersections.any() &&
      out.self_intersections_checked)
    check_nesting(prep, vol, opt.examples, out);
}

}  // namespace detail

}  // namespace hulk
