// check_solid: exact welding, degenerate and duplicate triangles, edge and vertex topology,
// shells, then the geometric stages (volume, self-intersections, shell nesting).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <numeric>
#include <tuple>

#include "common/disjoint_sets.hpp"
#include "check_internal.hpp"
#include "hulk/common/parallel.hpp"

namespace hulk {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;


bool less_point(const Vec3& a, const Vec3& b) {
  return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
}

void add_example(Defect& d, std::size_t t, std::size_t k) { detail::keep_smallest(d.triangles, t, k); }

}  // namespace

bool SolidCheck::valid() const {
  return triangles > 0 && !degenerate.any() && !duplicate.any() && closed() && manifold() &&
         oriented() && self_intersections_checked && !self_intersections.any() &&
         volume_sign > 0 && !misoriented_shells.any() && !overlapping_parts.any();
}

namespace detail {

void analyze_topology(const TriangleSoup& soup, const CheckOptions& opt, Prepared& prep,
                      SolidCheck& out) {
  const std::size_t k = opt.examples;
  const std::size_t nt = soup.triangles.size();
  out.name = soup.name;
  out.files = soup.files;
  out.triangles = nt;

  // Weld on exact coordinates (-0 and +0 are the same point).
  const std::size_t np = soup.points.size();
  std::vector<std::uint32_t> order(np);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return less_point(soup.points[a], soup.points[b]);
  });
  std::vector<std::uint32_t> canon(np);
  prep.points.clear();
  for (std::size_t i = 0; i < np; ++i) {
    const Vec3& p = soup.points[order[i]];
    if (prep.points.empty() || !(prep.points.back() == p)) prep.points.push_back(p);
    canon[order[i]] = static_cast<std::uint32_t>(prep.points.size() - 1);
  }
  prep.tris.resize(nt);
  std::vector<std::uint8_t> used(prep.points.size(), 0);
  for (std::size_t t = 0; t < nt; ++t)
    for (int c = 0; c < 3; ++c) {
      prep.tris[t][c] = canon[soup.triangles[t][c]];
      used[prep.tris[t][c]] = 1;
    }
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
    std::vector<std::pair<std::array<std::uint32_t, 3>, std::uint32_t>> keys(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      std::array<std::uint32_t, 3> s = prep.tris[t];
      std::sort(s.begin(), s.end());
      keys[t] = {s, static_cast<std::uint32_t>(t)};
    }
    std::sort(keys.begin(), keys.end());
    for (std::size_t i = 1; i < nt; ++i)
      if (keys[i].first == keys[i - 1].first) {
        std::size_t t = keys[i].second;
        prep.skip[t] = 1;
        ++out.duplicate.count;
        add_example(out.duplicate, t, k);
      }
  }

  // Edges of triangles without a repeated vertex: key (min, max), payload = corner 3t+c where
  // the edge runs from corner c to corner c+1.
  struct EdgeRec {
    std::uint64_t key;
    std::uint32_t corner;
    bool operator<(const EdgeRec& o) const { return key != o.key ? key < o.key : corner < o.corner; }
  };
  std::vector<EdgeRec> edges;
  edges.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    if (collapsed[t]) continue;
    for (int c = 0; c < 3; ++c) {
      std::uint64_t u = prep.tris[t][c], v = prep.tris[t][(c + 1) % 3];
      edges.push_back({(std::min(u, v) << 32) | std::max(u, v), static_cast<std::uint32_t>(3 * t + c)});
    }
  }
  std::sort(edges.begin(), edges.end());

  DisjointSets tri_dsu(nt), corner_dsu(3 * nt), vert_dsu(prep.points.size());
  std::vector<std::uint8_t> on_boundary(prep.points.size(), 0);
  auto start_of = [&](std::uint32_t corner) { return prep.tris[corner / 3][corner % 3]; };
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    const std::size_t n = j - i;
    const std::uint32_t lo = static_cast<std::uint32_t>(edges[i].key >> 32);
    if (n == 1) {
      ++out.boundary_edges.count;
      add_example(out.boundary_edges, edges[i].corner / 3, k);
      std::uint32_t hi = static_cast<std::uint32_t>(edges[i].key & 0xffffffffu);
      vert_dsu.unite(lo, hi);
      on_boundary[lo] = on_boundary[hi] = 1;
    } else if (n > 2) {
      ++out.non_manifold_edges.count;
      for (std::size_t e = i; e < j; ++e) add_example(out.non_manifold_edges, edges[e].corner / 3, k);
    } else if (start_of(edges[i].corner) == start_of(edges[i + 1].corner)) {
      ++out.inconsistent_edges.count;
      add_example(out.inconsistent_edges, edges[i].corner / 3, k);
      add_example(out.inconsistent_edges, edges[i + 1].corner / 3, k);
    }
    // Fans around each endpoint are joined through this edge, whatever its multiplicity.
    for (std::size_t e = i + 1; e < j; ++e) {
      std::uint32_t c0 = edges[i].corner, c1 = edges[e].corner;
      tri_dsu.unite(c0 / 3, c1 / 3);
      auto corner_at = [&](std::uint32_t c, std::uint32_t v) {
        std::uint32_t t = c / 3, nx = 3 * t + (c % 3 + 1) % 3;
        return start_of(c) == v ? c : nx;
      };
      corner_dsu.unite(corner_at(c0, lo), corner_at(c1, lo));
      std::uint32_t hi = static_cast<std::uint32_t>(edges[i].key & 0xffffffffu);
      corner_dsu.unite(corner_at(c0, hi), corner_at(c1, hi));
    }
    i = j;
  }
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

  // Shells, numbered in order of their first triangle.
  prep.shell.assign(nt, detail::kNone);
  std::vector<std::uint32_t> id_of_root(nt, detail::kNone);
  prep.shells = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    if (collapsed[t]) continue;
    std::uint32_t r = tri_dsu.find(static_cast<std::uint32_t>(t));
    if (id_of_root[r] == detail::kNone) id_of_root[r] = static_cast<std::uint32_t>(prep.shells++);
    prep.shell[t] = id_of_root[r];
  }
  out.shells = prep.shells;
}

}  // namespace detail

namespace {

// Orientation of nested shells: a shell at even depth (inside 0, 2, ... other shells) must
// enclose positive volume, one at odd depth (a cavity) negative. Needs a closed, manifold,
// intersection-free soup; only done for a modest number of shells.
void check_nesting(const detail::Prepared& prep, const detail::Volumes& vol, std::size_t k,
                   SolidCheck& out) {
  constexpr std::size_t kMaxShells = 64;
  const std::size_t ns = prep.shells;
  std::vector<std::size_t> first(ns, detail::kNone);
  for (std::size_t t = 0; t < prep.tris.size(); ++t)
    if (prep.shell[t] != detail::kNone && first[prep.shell[t]] == detail::kNone) first[prep.shell[t]] = t;
  std::vector<int> depth(ns, 0);
  if (ns > 1 && ns <= kMaxShells) {
    std::vector<std::vector<std::uint32_t>> members(ns);
    for (std::size_t t = 0; t < prep.tris.size(); ++t)
      if (prep.shell[t] != detail::kNone) members[prep.shell[t]].push_back(static_cast<std::uint32_t>(t));
    std::vector<Box3> boxes(ns);
    for (std::size_t s = 0; s < ns; ++s)
      for (auto t : members[s])
        for (int c = 0; c < 3; ++c) boxes[s].add(prep.points[prep.tris[t][c]]);
    for (std::size_t s = 0; s < ns; ++s) {
      std::unique_ptr<detail::InsideTester> tester;
      for (std::size_t o = 0; o < ns; ++o) {
        if (o == s) continue;
        Vec3 p = prep.points[prep.tris[first[o]][0]];
        if (!boxes[s].contains(p)) continue;
        if (!tester) tester = std::make_unique<detail::InsideTester>(prep.points, prep.tris, members[s]);
        if (!tester->ok()) return;
        if (tester->side(p) > 0) ++depth[o];
      }
    }
    out.nesting_checked = true;
  } else if (ns <= 1) {
    out.nesting_checked = true;
  }
  for (std::size_t s = 0; s < ns; ++s) {
    int want = depth[s] % 2 == 0 ? 1 : -1;
    if (out.nesting_checked && vol.shell_sign[s] != want) {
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

  const detail::Volumes vol = detail::exact_volumes(prep);
  out.volume = vol.total;
  out.volume_sign = vol.total_sign;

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
  return out;
}

}  // namespace detail

}  // namespace hulk
