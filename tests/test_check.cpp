// check module: every defect kind on a purpose-made bad model, overlaps vs touching solids,
// against independent oracles (CGAL PMP volume / self_intersections, Side_of_triangle_mesh
// sampling), and the CLI's exit codes and JSON.
#include <catch2/catch.hpp>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <set>
#include <sys/wait.h>

#include "../src/check/check_internal.hpp"
#include "../src/check/check_kernel.hpp"
#include "hulk/bsp/bsp.hpp"
#include "hulk/check/check.hpp"
#include "hulk/generate/generate.hpp"
#include "hulk/surface_io/stl.hpp"

using namespace hulk;
namespace fs = std::filesystem;
using EK = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<EK::Point_3>;

namespace {

// The surface of the lattice box [0,n]^3 (integer corners mapped by `map`), outward oriented,
// two triangles per lattice square; `flip_diag` picks the other diagonal.
TriangleSoup lattice_box(int n, const std::function<Vec3(int, int, int)>& map, bool flip_diag = false) {
  std::vector<Vec3> corners;
  auto pt = [&](int u, int v, int axis, int level) {
    int c[3];
    c[axis] = level;
    c[(axis + 1) % 3] = u;
    c[(axis + 2) % 3] = v;
    return map(c[0], c[1], c[2]);
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int level : {0, n})
      for (int u = 0; u < n; ++u)
        for (int v = 0; v < n; ++v) {
          Vec3 q[4] = {pt(u, v, axis, level), pt(u + 1, v, axis, level),
                       pt(u + 1, v + 1, axis, level), pt(u, v + 1, axis, level)};
          if (level == 0) std::swap(q[1], q[3]);  // outward normal -axis
          int tri[2][3] = {{0, 1, 2}, {0, 2, 3}};
          if (flip_diag) tri[0][2] = 3, tri[1][0] = 1;  // diagonal 1-3: (0,1,3), (1,2,3)
          for (auto& t : tri)
            for (int k : t) corners.push_back(q[k]);
        }
  TriangleSoup s;
  s.name = "box";
  weld_into(s, corners);
  return s;
}

TriangleSoup cube(Vec3 lo, Vec3 hi, bool flip_diag = false) {
  return lattice_box(1, [=](int i, int j, int k) {
    return Vec3{i ? hi.x : lo.x, j ? hi.y : lo.y, k ? hi.z : lo.z};
  }, flip_diag);
}

TriangleSoup sphere(int n, Vec3 c = {0, 0, 0}, double r = 1) {
  return lattice_box(n, [=](int i, int j, int k) {
    Vec3 p{i - n / 2.0, j - n / 2.0, k - n / 2.0};
    double l = std::sqrt(dot(p, p));
    return c + (r / l) * p;
  });
}

TriangleSoup merged(const std::vector<TriangleSoup>& parts) {
  TriangleSoup s = parts.at(0);
  for (std::size_t i = 1; i < parts.size(); ++i) append_soup(s, parts[i]);
  return s;
}

TriangleSoup flipped(TriangleSoup s) {
  for (auto& t : s.triangles) std::swap(t[1], t[2]);
  return s;
}

Mesh to_mesh(const TriangleSoup& s) {
  Mesh m;
  for (auto& p : s.points) m.add_vertex(EK::Point_3(p.x, p.y, p.z));
  for (auto& t : s.triangles) {
    auto f = m.add_face(Mesh::Vertex_index(t[0]), Mesh::Vertex_index(t[1]), Mesh::Vertex_index(t[2]));
    REQUIRE(f != Mesh::null_face());
  }
  return m;
}

bool has(const Defect& d, std::size_t t) {
  return std::find(d.triangles.begin(), d.triangles.end(), t) != d.triangles.end();
}

// Oracle for overlaps: random points strictly inside both solids (CGAL Side_of_triangle_mesh).
bool sampled_overlap(const TriangleSoup& a, const TriangleSoup& b, int samples = 20000) {
  Mesh ma = to_mesh(a), mb = to_mesh(b);
  CGAL::Side_of_triangle_mesh<Mesh, EK> sa(ma), sb(mb);
  Box3 ba = a.bbox(), bb = b.bbox(), box;
  for (int d = 0; d < 3; ++d) box.lo[d] = std::max(ba.lo[d], bb.lo[d]), box.hi[d] = std::min(ba.hi[d], bb.hi[d]);
  if (box.empty()) return false;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < samples; ++i) {
    EK::Point_3 p(box.lo.x + u(rng) * (box.hi.x - box.lo.x), box.lo.y + u(rng) * (box.hi.y - box.lo.y),
                  box.lo.z + u(rng) * (box.hi.z - box.lo.z));
    if (sa(p) == CGAL::ON_BOUNDED_SIDE && sb(p) == CGAL::ON_BOUNDED_SIDE) return true;
  }
  return false;
}

OverlapReport overlaps_of(const std::vector<TriangleSoup>& solids) {
  std::vector<SolidCheck> checks;
  for (auto& s : solids) checks.push_back(check_solid(s));
  return check_overlaps(solids, checks);
}

// The mesher's way: each solid's BSP tree as the inside oracle, on `threads` threads.
OverlapReport overlaps_by_bsp(const std::vector<TriangleSoup>& solids, const std::vector<SolidCheck>& checks,
                              unsigned threads, std::size_t* oracle_calls = nullptr) {
  std::vector<BspTree> trees;
  std::vector<const TriangleSoup*> ptrs;
  for (auto& s : solids) {
    trees.push_back(BspTree::build(s));
    ptrs.push_back(&s);
  }
  std::atomic<std::size_t> asked{0};
  CheckOptions opt;
  opt.threads = threads;
  OverlapReport r = check_overlaps(ptrs, checks, opt, [&](std::size_t i, Vec3 p) {
    ++asked;
    const Side s = trees[i].side(p);
    return s == Side::Inside ? 1 : s == Side::OnBoundary ? 0 : -1;
  });
  if (oracle_calls) *oracle_calls = asked;
  return r;
}

// The checks with self-intersections marked untested: the overlap check then tests every
// triangle pair, reversed twins included (the reference for the twin shortcut).
std::vector<SolidCheck> untested(std::vector<SolidCheck> checks) {
  for (auto& c : checks) c.self_intersections_checked = false;
  return checks;
}

// Two reports say the same thing: pairs, evidence counts, flags and examples.
void same_report(const OverlapReport& a, const OverlapReport& b) {
  REQUIRE(a.overlaps.size() == b.overlaps.size());
  CHECK(a.pairs_checked == b.pairs_checked);
  CHECK(a.skipped == b.skipped);
  for (std::size_t k = 0; k < a.overlaps.size(); ++k) {
    const Overlap &x = a.overlaps[k], &y = b.overlaps[k];
    CHECK(x.a == y.a);
    CHECK(x.b == y.b);
    CHECK(x.crossing_pairs == y.crossing_pairs);
    CHECK(x.coincident_pairs == y.coincident_pairs);
    CHECK(x.wedge_edges == y.wedge_edges);
    CHECK(x.inside_vertices == y.inside_vertices);
    CHECK(x.witness_points == y.witness_points);
    CHECK(x.a_in_b == y.a_in_b);
    CHECK(x.b_in_a == y.b_in_a);
    CHECK(x.examples == y.examples);
  }
}

}  // namespace

TEST_CASE("clean closed solids are valid, volumes agree with CGAL PMP::volume") {
  for (const TriangleSoup& s : {cube({0, 0, 0}, {1, 1, 1}), cube({-3, 2, 5}, {-1, 2.5, 9}, true), sphere(12)}) {
    SolidCheck c = check_solid(s);
    CAPTURE(to_text(c));
    CHECK(c.valid());
    CHECK(c.triangles == s.triangles.size());
    CHECK(c.vertices == s.points.size());
    CHECK(c.shells == 1);
    CHECK(c.volume_sign == 1);
    Mesh m = to_mesh(s);
    CHECK(c.volume == Approx(CGAL::to_double(CGAL::Polygon_mesh_processing::volume(m))).epsilon(1e-12));
    CHECK(c.bbox == s.bbox());
  }
  SolidCheck c = check_solid(cube({0, 0, 0}, {1, 1, 1}));
  CHECK(c.triangles == 12);
  CHECK(c.vertices == 8);
}

TEST_CASE("holes: boundary edges and loops") {
  TriangleSoup s = sphere(6);
  const std::size_t n = s.triangles.size();
  s.triangles.erase(s.triangles.begin() + 40);  // one hole of 3 edges
  SolidCheck c = check_solid(s);
  CHECK_FALSE(c.valid());
  CHECK(c.boundary_edges.count == 3);
  CHECK(c.boundary_loops == 1);
  CHECK_FALSE(c.closed());
  // Two triangles far apart removed: two loops. Then an adjacent pair: one loop of 4 edges.
  s = sphere(6);
  s.triangles.erase(s.triangles.begin() + (n - 1));
  s.triangles.erase(s.triangles.begin() + 3);
  c = check_solid(s);
  CHECK(c.boundary_edges.count == 6);
  CHECK(c.boundary_loops == 2);
  CHECK(c.boundary_edges.triangles.size() == 5);
  s = sphere(6);
  s.triangles.erase(s.triangles.begin(), s.triangles.begin() + 2);  // one lattice square
  c = check_solid(s);
  CHECK(c.boundary_edges.count == 4);
  CHECK(c.boundary_loops == 1);
}

TEST_CASE("orientation: one flipped triangle, all flipped") {
  TriangleSoup s = sphere(4);
  std::swap(s.triangles[17][0], s.triangles[17][1]);
  SolidCheck c = check_solid(s);
  CHECK(c.inconsistent_edges.count == 3);
  CHECK(has(c.inconsistent_edges, 17));
  CHECK(c.closed());
  CHECK_FALSE(c.valid());

  c = check_solid(flipped(sphere(4)));
  CHECK(c.inconsistent_edges.count == 0);
  CHECK(c.volume_sign == -1);
  CHECK(c.volume < 0);
  CHECK(c.misoriented_shells.count == 1);
  CHECK_FALSE(c.valid());
}

TEST_CASE("non-manifold edges and vertices") {
  // Two cubes sharing an edge: the edge has four triangles.
  SolidCheck c = check_solid(merged({cube({0, 0, 0}, {1, 1, 1}), cube({1, 1, 0}, {2, 2, 1})}));
  CHECK(c.non_manifold_edges.count == 1);
  CHECK(c.non_manifold_edges.triangles.size() == 4);
  CHECK(c.closed());
  CHECK_FALSE(c.valid());
  // Two cubes touching at a corner: one vertex with two fans, two shells.
  c = check_solid(merged({cube({0, 0, 0}, {1, 1, 1}), cube({1, 1, 1}, {2, 2, 2})}));
  CHECK(c.non_manifold_edges.count == 0);
  CHECK(c.non_manifold_vertices.count == 1);
  CHECK(c.shells == 2);
  CHECK(c.closed());
  CHECK_FALSE(c.valid());
  // A fin on a cube edge: one edge with three triangles, two boundary edges.
  TriangleSoup s = cube({0, 0, 0}, {1, 1, 1});
  std::vector<Vec3> fin = {{0, 0, 0}, {0, 0, 1}, {-1, -1, 0.5}};
  weld_into(s, fin);
  c = check_solid(s);
  CHECK(c.non_manifold_edges.count == 1);
  CHECK(has(c.non_manifold_edges, 12));
  CHECK(c.boundary_edges.count == 2);
}

TEST_CASE("duplicate and degenerate triangles, decided exactly") {
  TriangleSoup s = cube({0, 0, 0}, {1, 1, 1});
  s.triangles.push_back(s.triangles[3]);
  s.triangles.push_back({s.triangles[5][0], s.triangles[5][2], s.triangles[5][1]});  // reversed
  SolidCheck c = check_solid(s);
  CHECK(c.duplicate.count == 2);
  CHECK(c.duplicate.triangles == std::vector<std::size_t>{12, 13});
  CHECK(c.non_manifold_edges.any());
  CHECK_FALSE(c.valid());

  // Exactly collinear (coordinates scaled by powers of two) vs one ulp off the line.
  s = cube({0, 0, 0}, {1, 1, 1});
  const double x = 0.1, y = 0.7, z = 0.3;
  weld_into(s, {{x, y, z}, {2 * x, 2 * y, 2 * z}, {8 * x, 8 * y, 8 * z}});
  weld_into(s, {{x, y, z}, {2 * x, 2 * y, 2 * z}, {8 * x, std::nextafter(8 * y, 9.0), 8 * z}});
  s.triangles.push_back({0, 0, 1});  // repeated vertex
  c = check_solid(s);
  CHECK(c.degenerate.count == 2);
  CHECK(c.degenerate.triangles == std::vector<std::size_t>{12, 14});

  // Input that is not welded: equal coordinates under different indices are one vertex.
  s = cube({0, 0, 0}, {1, 1, 1});
  s.points.push_back(s.points[s.triangles[0][0]]);
  s.triangles[0][0] = static_cast<std::uint32_t>(s.points.size() - 1);
  c = check_solid(s);
  CHECK(c.vertices == 8);
  CHECK(c.valid());
}

TEST_CASE("self-intersections agree with CGAL PMP::self_intersections") {
  // A vertex of a cube pushed through the opposite face.
  TriangleSoup s = cube({0, 0, 0}, {1, 1, 1});
  for (auto& p : s.points)
    if (p == Vec3{1, 1, 1}) p = {0.3, 0.4, -0.5};
  SolidCheck c = check_solid(s);
  CHECK(c.self_intersections.count > 0);
  CHECK_FALSE(c.valid());
  nlohmann::json j = to_json(c);
  CHECK(j["self_intersections"]["checked"] == true);
  CHECK(j["self_intersections"]["count"] == c.self_intersections.count);
  CHECK(j["self_intersections"]["pairs"].size() == std::min<std::size_t>(5, c.self_intersections.count));
  CHECK(j["valid"] == false);

  std::mt19937 rng(3);
  for (int trial = 0; trial < 6; ++trial) {
    TriangleSoup t = sphere(10);
    std::uniform_int_distribution<std::size_t> pick(0, t.points.size() - 1);
    for (int k = 0; k < trial; ++k) t.points[pick(rng)] = -1.3 * t.points[pick(rng)];
    Mesh m = to_mesh(t);
    std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
    CGAL::Polygon_mesh_processing::self_intersections(m, std::back_inserter(pairs));
    CheckOptions opt;
    opt.examples = 1000000;
    SolidCheck r = check_solid(t, opt);
    std::set<std::array<std::size_t, 2>> mine(r.self_intersection_pairs.begin(), r.self_intersection_pairs.end()), oracle;
    for (auto& [f, g] : pairs) oracle.insert({std::min<std::size_t>(f, g), std::max<std::size_t>(f, g)});
    CAPTURE(trial);
    CHECK(r.self_intersections.count == oracle.size());
    CHECK(mine == oracle);
    CHECK(r.valid() == (oracle.empty() && r.degenerate.count == 0 && r.volume_sign > 0));
  }
}

TEST_CASE("shells: separate parts, cavities, misoriented nesting") {
  SolidCheck c = check_solid(merged({cube({0, 0, 0}, {1, 1, 1}), cube({3, 0, 0}, {4, 1, 1})}));
  CHECK(c.shells == 2);
  CHECK(c.valid());
  CHECK(c.volume == Approx(2));
  // A cavity: an inverted cube inside a cube.
  c = check_solid(merged({cube({0, 0, 0}, {4, 4, 4}), flipped(cube({1, 1, 1}, {2, 2, 2}))}));
  CHECK(c.shells == 2);
  CHECK(c.valid());
  CHECK(c.volume == Approx(63));
  // The inner cube outward oriented: material counted twice.
  c = check_solid(merged({cube({0, 0, 0}, {4, 4, 4}), cube({1, 1, 1}, {2, 2, 2})}));
  CHECK(c.misoriented_shells.count == 1);
  CHECK(has(c.misoriented_shells, 12));
  CHECK_FALSE(c.valid());
  // One of two separate parts inverted: total volume still positive.
  c = check_solid(merged({cube({0, 0, 0}, {3, 3, 3}), flipped(cube({5, 0, 0}, {6, 1, 1}))}));
  CHECK(c.volume_sign == 1);
  CHECK(c.misoriented_shells.count == 1);
  CHECK_FALSE(c.valid());
}

TEST_CASE("overlapping solids are found, touching ones are clean (sampling oracle)") {
  struct Case {
    const char* what;
    TriangleSoup a, b;
    bool overlap;
  };
  const Vec3 o{0, 0, 0}, one{1, 1, 1};
  std::vector<Case> cases = {
      {"generic offset", cube(o, one), cube({0.5, 0.3, 0.2}, {1.5, 1.3, 1.2}), true},
      {"inside, no contact", cube(o, {4, 4, 4}), cube(one, {2, 2, 2}), true},
      {"inside, sharing a corner and three faces", cube(o, {2, 2, 2}), cube(o, one), true},
      {"identical", cube(o, one), cube(o, one), true},
      {"identical, other diagonals", cube(o, one), cube(o, one, true), true},
      {"poking through a face, lattice aligned", cube(o, {2, 2, 2}), cube({1, 0.5, 0.5}, {3, 1.5, 1.5}), true},
      {"half shifted along a face", cube(o, one), cube({0.5, 0, 0}, {1.5, 1, 1}), true},
      {"sharing a face", cube(o, one), cube({1, 0, 0}, {2, 1, 1}), false},
      {"sharing a face, other diagonals", cube(o, one), cube({1, 0, 0}, {2, 1, 1}, true), false},
      {"sharing part of a face", cube(o, one), cube({1, 0.5, 0.25}, {2, 1.5, 1.25}), false},
      {"sharing an edge", cube(o, one), cube({1, 1, 0}, {2, 2, 1}), false},
      {"sharing a corner", cube(o, one), cube(one, {2, 2, 2}), false},
      {"apart", cube(o, one), cube({1.5, 0, 0}, {2, 1, 1}), false},
      {"sphere poking into a cube", cube(o, {2, 2, 2}), sphere(8, {2.5, 1, 1}, 1), true},
      {"sphere touching a cube face at its lattice vertex", cube({1, -1, -1}, {3, 1, 1}), sphere(8), false},
  };
  // A tetrahedron on alternate cube corners: inside the cube, every vertex on its surface.
  {
    TriangleSoup t;
    Vec3 p[4] = {{0, 0, 0}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}};
    weld_into(t, {p[0], p[1], p[2], p[0], p[3], p[1], p[0], p[2], p[3], p[1], p[3], p[2]});
    REQUIRE(check_solid(t).valid());
    cases.push_back({"inscribed tetrahedron", cube(o, one), t, true});
    cases.push_back({"inscribed tetrahedron, other diagonals", cube(o, one, true), t, true});
  }
  for (auto& cs : cases) {
    CAPTURE(cs.what);
    REQUIRE(check_solid(cs.a).valid());
    REQUIRE(check_solid(cs.b).valid());
    CHECK(sampled_overlap(cs.a, cs.b) == cs.overlap);
    std::vector<SolidCheck> checks = {check_solid(cs.a), check_solid(cs.b)};
    OverlapReport r = check_overlaps({cs.a, cs.b}, checks);
    CAPTURE(to_text(r, checks));
    CHECK(r.overlaps.size() == (cs.overlap ? 1u : 0u));
    CHECK(r.skipped.empty());
    // The BSP trees as oracle, and two threads, give the same report.
    std::size_t asked = 0;
    same_report(r, overlaps_by_bsp({cs.a, cs.b}, checks, 1, &asked));
    same_report(r, overlaps_by_bsp({cs.a, cs.b}, checks, 2));
    same_report(r, check_overlaps({cs.a, cs.b}, untested(checks)));
    if (!r.overlaps.empty() && !r.overlaps[0].crossing_pairs && !r.overlaps[0].coincident_pairs &&
        !r.overlaps[0].wedge_edges)
      CHECK(asked > 0);  // the verdict rests on inside tests: the oracle was used
  }
  // Containment is reported as such, and invalid solids are skipped.
  OverlapReport r = overlaps_of({cube(o, {4, 4, 4}), cube(one, {2, 2, 2})});
  REQUIRE(r.overlaps.size() == 1);
  {
    std::vector<TriangleSoup> nested = {cube(o, {4, 4, 4}), cube(one, {2, 2, 2})};
    same_report(r, overlaps_by_bsp(nested, {check_solid(nested[0]), check_solid(nested[1])}, 2));
  }
  CHECK(r.overlaps[0].b_in_a);
  CHECK_FALSE(r.overlaps[0].a_in_b);
  CHECK(r.overlaps[0].crossing_pairs == 0);
  r = overlaps_of({cube(o, one), flipped(cube(o, one)), cube({5, 5, 5}, {6, 6, 6})});
  CHECK(r.skipped == std::vector<std::size_t>{1});
  CHECK(r.overlaps.empty());
}

TEST_CASE("orientation shortcuts in axis-parallel planes agree with CGAL's predicates") {
  // Points on a small integer lattice (many collinear and coplanar cases), some quadruples
  // forced into one plane x, y or z = const, some general.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> c(-2, 2);
  std::size_t flat = 0, compared = 0;
  for (int n = 0; n < 20000; ++n) {
    std::array<detail::P3, 4> p;
    const int d = n % 4;  // 3: no shared coordinate forced
    const double plane = c(rng) * 0.5;
    for (auto& x : p) {
      double v[3] = {c(rng) * 0.25, c(rng) * 0.25, c(rng) * 0.25};
      if (d < 3) v[d] = plane;
      x = detail::P3(v[0], v[1], v[2]);
    }
    CHECK(detail::orientation(p[0], p[1], p[2], p[3]) == CGAL::orientation(p[0], p[1], p[2], p[3]));
    if (CGAL::collinear(p[0], p[1], p[2]) || CGAL::orientation(p[0], p[1], p[2], p[3]) != CGAL::COPLANAR) continue;
    ++compared;
    flat += d < 3;
    CHECK(detail::coplanar_orientation(p[0], p[1], p[2], p[3]) == CGAL::coplanar_orientation(p[0], p[1], p[2], p[3]));
  }
  CHECK(flat > 5000);
  CHECK(compared > flat);
}

TEST_CASE("coplanar triangles sharing a vertex: the angle test agrees with CGAL's segment tests") {
  // Five points of one plane on a small lattice: z = 0, and the inclined plane x + 2y - z = 0.
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> c(-3, 3);
  std::size_t meet = 0, apart = 0;
  for (int n = 0; n < 40000; ++n) {
    auto pt = [&](int x, int y) {
      return n % 2 ? detail::P3(x, y, 0) : detail::P3(x, y, x + 2.0 * y);
    };
    const detail::P3 p = pt(0, 0), q = pt(c(rng), c(rng)), r = pt(c(rng), c(rng)), s = pt(c(rng), c(rng)),
                     t = pt(c(rng), c(rng));
    if (CGAL::collinear(p, q, r) || CGAL::collinear(p, s, t)) continue;
    if (q == s || q == t || r == s || r == t) continue;  // share only p
    const bool want = CGAL::do_intersect(detail::K::Segment_3(q, r), detail::K::Triangle_3(p, s, t)) ||
                      CGAL::do_intersect(detail::K::Segment_3(s, t), detail::K::Triangle_3(p, q, r));
    CHECK(detail::coplanar_meet_beyond_vertex(p, q, r, s, t) == want);
    (want ? meet : apart) += 1;
  }
  CHECK(meet > 1000);
  CHECK(apart > 1000);
}

TEST_CASE("triangle pairs: triangles_meet agrees with CGAL's do_intersect, coplanar or not") {
  std::mt19937 rng(13);
  std::uniform_int_distribution<int> c(-3, 3);
  std::size_t coplanar_meet = 0, coplanar_apart = 0, other = 0;
  for (int n = 0; n < 60000; ++n) {
    const int kind = n % 3;  // 0: z = 0; 1: x + 2y - z = 0; 2: anywhere
    auto pt = [&] {
      const double x = c(rng), y = c(rng);
      return kind == 0 ? detail::P3(x, y, 0) : kind == 1 ? detail::P3(x, y, x + 2 * y) : detail::P3(x, y, c(rng));
    };
    std::array<detail::P3, 3> a = {pt(), pt(), pt()}, b = {pt(), pt(), pt()};
    if (CGAL::collinear(a[0], a[1], a[2]) || CGAL::collinear(b[0], b[1], b[2])) continue;
    const bool want = CGAL::do_intersect(detail::K::Triangle_3(a[0], a[1], a[2]), detail::K::Triangle_3(b[0], b[1], b[2]));
    CHECK(detail::triangles_meet(a, b) == want);
    if (kind < 2) (want ? coplanar_meet : coplanar_apart) += 1;
    else other += want;
  }
  CHECK(coplanar_meet > 1000);
  CHECK(coplanar_apart > 1000);
  CHECK(other > 1000);
}

TEST_CASE("reversed twins: exact pairs across units in opposite order, nothing else") {
  // Unit 0: two triangles; unit 1 repeats the first reversed and the second in the same order;
  // unit 2 repeats the first reversed once more (three on one point set: none is marked) only
  // when asked; a skipped triangle takes no part.
  std::vector<Tri> u0 = {{0, 1, 2}, {1, 3, 2}}, u1 = {{2, 1, 0}, {1, 3, 2}, {4, 5, 6}}, u2 = {{0, 2, 1}};
  std::vector<std::uint8_t> s0(2, 0), s1(3, 0), s2(1, 0);
  auto t = detail::reversed_twins({&u0, &u1}, {&s0, &s1});
  CHECK(t[0] == std::vector<std::uint32_t>{1, detail::kNone});
  CHECK(t[1] == std::vector<std::uint32_t>{0, detail::kNone, detail::kNone});
  t = detail::reversed_twins({&u0, &u1, &u2}, {&s0, &s1, &s2});
  CHECK(t[0][0] == detail::kNone);
  CHECK(t[1][0] == detail::kNone);
  CHECK(t[2][0] == detail::kNone);
  s2[0] = 1;
  t = detail::reversed_twins({&u0, &u1, &u2}, {&s0, &s1, &s2});
  CHECK(t[0][0] == 1);
  CHECK(t[1][0] == 0);
  CHECK(t[2][0] == detail::kNone);
}

TEST_CASE("a stack of layers sharing interfaces exactly is clean") {
  // Three layers of a folded column: each interface is one heightfield with identical vertices.
  const int n = 6;
  auto height = [](int level, int i, int j) {
    return level == 0 ? 0.0 : level == 3 ? 3.0 : level + 0.3 * std::sin(i * 0.9 + level) * std::cos(j * 0.7);
  };
  std::vector<TriangleSoup> layers;
  for (int l = 0; l < 3; ++l)
    layers.push_back(lattice_box(n, [&](int i, int j, int k) {
      double zlo = height(l, i, j), zhi = height(l + 1, i, j);
      return Vec3{double(i), double(j), k == 0 ? zlo : k == n ? zhi : zlo + (zhi - zlo) * k / n};
    }));
  std::vector<SolidCheck> checks;
  double total = 0;
  for (auto& s : layers) {
    checks.push_back(check_solid(s));
    CHECK(checks.back().valid());
    total += checks.back().volume;
  }
  CHECK(total == Approx(n * n * 3.0));
  OverlapReport r = check_overlaps(layers, checks);
  CAPTURE(to_text(r, checks));
  CHECK(r.overlaps.empty());
  CHECK(r.pairs_checked == 2);  // the bottom and top layers' boxes do not meet
  same_report(r, check_overlaps(layers, untested(checks)));
  // Lift the middle layer's interior points: it now crosses its neighbours.
  std::vector<TriangleSoup> bad = layers;
  for (auto& p : bad[1].points)
    if (p.x > 0 && p.x < n && p.y > 0 && p.y < n) p.z += 0.5;
  checks[1] = check_solid(bad[1]);
  r = check_overlaps(bad, checks);
  CHECK(r.overlaps.size() == 1);
  same_report(r, check_overlaps(bad, untested(checks)));
  // A layer shifted by half a cell in x: its interfaces no longer repeat its neighbours'
  // triangles, and it crosses them.
  bad = layers;
  for (auto& p : bad[1].points) p.x += 0.5;
  checks[1] = check_solid(bad[1]);
  r = check_overlaps(bad, checks);
  CHECK(r.overlaps.size() == 2);
  same_report(r, check_overlaps(bad, untested(checks)));
  CHECK(sampled_overlap(bad[1], bad[2]));
}

TEST_CASE("generated models are reported clean; faulted formations are checked part by part") {
  for (const GeneratedModel& m : {make_dike(16), make_basin(4, 16), make_faulted(4, 16)}) {
    CAPTURE(m.kind);
    std::vector<TriangleSoup> solids;
    std::vector<SolidCheck> checks;
    double total = 0;
    for (const GeneratedSolid& g : m.solids) {
      TriangleSoup s = g.parts.at(0).soup;
      for (std::size_t i = 1; i < g.parts.size(); ++i) append_soup(s, g.parts[i].soup);
      s.name = g.name;
      checks.push_back(check_solid(s));
      CAPTURE(to_text(checks.back()));
      CHECK(checks.back().valid());
      CHECK(checks.back().parts == g.parts.size());
      CHECK(checks.back().volume == Approx(g.volume).epsilon(1e-9));
      total += checks.back().volume;
      solids.push_back(std::move(s));
    }
    if (m.kind != "dike") CHECK(total == Approx(m.box.volume()).epsilon(1e-9));
    OverlapReport r = check_overlaps(solids, checks);
    CAPTURE(to_text(r, checks));
    CHECK(r.overlaps.empty());
    CHECK(r.skipped.empty());
    same_report(r, overlaps_by_bsp(solids, checks, 2));
    same_report(r, check_overlaps(solids, untested(checks)));
    if (m.kind == "faulted") {
      // Lift one formation by a few metres: it now overlaps its neighbours.
      TriangleSoup moved = solids[1];
      for (auto& p : moved.points) p.z += 7;
      std::vector<TriangleSoup> bad = solids;
      bad[1] = moved;
      checks[1] = check_solid(moved);
      REQUIRE(checks[1].valid());
      r = check_overlaps(bad, checks);
      CHECK(r.overlaps.size() >= 1);
      CHECK(sampled_overlap(moved, solids[2]));
      // Formations of two parts are split into units; the oracle is asked only about whole
      // ones, so the report is the same with it, on any thread count.
      same_report(r, overlaps_by_bsp(bad, checks, 1));
      same_report(r, overlaps_by_bsp(bad, checks, 2));
      same_report(r, check_overlaps(bad, untested(checks)));
    }
  }
}

TEST_CASE("parts of one solid: touching parts are fine, overlapping parts are a defect") {
  auto part = [](TriangleSoup s, const char* file) {
    s.files = {file};
    return s;
  };
  TriangleSoup a = part(cube({0, 0, 0}, {1, 1, 1}), "a.stl");
  SolidCheck c = check_solid(merged({a, part(cube({1, 0, 0}, {2, 1, 1}, true), "b.stl")}));
  CHECK(c.parts == 2);
  CHECK(c.valid());
  CHECK(c.volume == Approx(2));
  c = check_solid(merged({a, part(cube({0.5, 0.2, 0.1}, {1.5, 1.2, 1.1}), "b.stl")}));
  CHECK(c.parts == 2);
  CHECK(c.overlapping_parts.count == 1);
  CHECK_FALSE(c.overlapping_parts.triangles.empty());
  CHECK_FALSE(c.valid());
  // Files that are patches of one closed surface (each open) are checked as one surface.
  TriangleSoup whole = cube({0, 0, 0}, {1, 1, 1});
  TriangleSoup top, rest;
  for (std::size_t t = 0; t < whole.triangles.size(); ++t) {
    std::vector<Vec3> tri = {whole.corner(t, 0), whole.corner(t, 1), whole.corner(t, 2)};
    weld_into(t < 4 ? top : rest, tri);
  }
  c = check_solid(merged({part(top, "top.stl"), part(rest, "rest.stl")}));
  CHECK(c.parts == 1);
  CHECK(c.valid());
}

// ---- CLI -------------------------------------------------------------------------------------

namespace {

fs::path scratch() {
  fs::path d = fs::path(HULK_BINARY_DIR) / "test_check";
  fs::create_directories(d);
  return d;
}

int run(const std::string& args, const std::string& out) {
  std::string cmd = std::string(HULK_CLI) + " check " + args + " > " + out + " 2> " + out + ".err";
  int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_CASE("CLI: exit codes, JSON fields, --solid groups, manifests") {
  const fs::path d = scratch();
  auto file = [&](const char* name) { return (d / name).string(); };
  write_stl(file("a.stl"), cube({0, 0, 0}, {1, 1, 1}));
  write_stl(file("b.stl"), cube({1, 0, 0}, {2, 1, 1}), StlFormat::Ascii);  // shares a face with a
  write_stl(file("c.stl"), cube({0.5, 0.5, 0.5}, {1.5, 1.5, 1.5}));           // overlaps a and b
  TriangleSoup holed = sphere(4);
  holed.triangles.pop_back();
  write_stl(file("holed.stl"), holed);
  std::ofstream(file("garbage.stl")) << "solid x\n facet normal 0 0 0\n outer loop\n vertex 1 2 nan\n";
  const std::string out = file("out.txt");

  CHECK(run(file("a.stl") + " " + file("b.stl"), out) == 0);
  CHECK(slurp(out).find("valid") != std::string::npos);

  REQUIRE(run(file("a.stl") + " " + file("holed.stl") + " --json", out) == 1);
  nlohmann::json j = read_json(out);
  REQUIRE(j["solids"].size() == 2);
  CHECK(j["solids"][0]["name"] == "a");
  CHECK(j["solids"][0]["valid"] == true);
  CHECK(j["solids"][0]["triangles"] == 12);
  CHECK(j["solids"][0]["vertices"] == 8);
  CHECK(j["solids"][0]["volume"].get<double>() == Approx(1));
  CHECK(j["solids"][0]["bbox"]["max"][0] == 1.0);
  CHECK(j["solids"][1]["valid"] == false);
  CHECK(j["solids"][1]["boundary_edges"]["count"] == 3);
  CHECK(j["solids"][1]["boundary_edges"]["loops"] == 1);
  CHECK(j["solids"][1]["boundary_edges"]["triangles"].size() == 3);
  CHECK(j["solids"][1]["closed"] == false);
  CHECK(j["valid"] == false);
  CHECK(j["exit_code"] == 1);

  REQUIRE(run(file("a.stl") + " " + file("b.stl") + " " + file("c.stl") + " --json", out) == 1);
  j = read_json(out);
  REQUIRE(j["overlaps"].size() == 2);
  CHECK(j["overlaps"][0]["a_name"] == "a");
  CHECK(j["overlaps"][0]["b_name"] == "c");
  CHECK(j["overlaps"][1]["a_name"] == "b");
  CHECK(j["overlaps"][0]["crossing_pairs"].get<int>() > 0);
  CHECK(j["overlap_pairs_checked"] == 3);

  // An unreadable file: exit 2, named in the message, the other files still checked.
  REQUIRE(run(file("a.stl") + " " + file("garbage.stl") + " --json", out) == 2);
  j = read_json(out);
  CHECK(j["solids"].size() == 1);
  REQUIRE(j["errors"].size() == 1);
  CHECK(j["errors"][0]["message"].get<std::string>().find("garbage.stl") != std::string::npos);
  CHECK(slurp(out + ".err").find("garbage.stl") != std::string::npos);
  CHECK(run(file("missing.stl"), out) == 2);

  // Two separate cubes grouped into one solid (two shells), and a manifest.
  write_stl(file("far.stl"), cube({5, 0, 0}, {6, 1, 1}));
  REQUIRE(run("--solid body=" + file("a.stl") + "," + file("far.stl") + " --json", out) == 0);
  j = read_json(out);
  REQUIRE(j["solids"].size() == 1);
  CHECK(j["solids"][0]["name"] == "body");
  CHECK(j["solids"][0]["shells"] == 2);
  CHECK(j["solids"][0]["files"].size() == 2);
  std::ofstream(file("model.json"))
      << R"({"solids":[{"name":"left","material":1,"files":["a.stl"]},)"
      << R"({"name":"right","material":2,"files":["b.stl","far.stl"]}]})";
  REQUIRE(run(file("model.json") + " --json", out) == 0);
  j = read_json(out);
  REQUIRE(j["solids"].size() == 2);
  CHECK(j["solids"][1]["name"] == "right");
  CHECK(j["solids"][1]["shells"] == 2);
  CHECK(j["overlaps"].empty());
}
