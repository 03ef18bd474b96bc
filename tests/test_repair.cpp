// Repair pre-pass: one purpose-made defect per test on a generated or grid model; the
// repaired solid is compared with the clean one through independent CGAL oracles (PMP::volume,
// Side_of_triangle_mesh on 10k random points), classifies those points like the clean one
// through the project's BspTree too, and must pass check_solid.
#include <catch2/catch.hpp>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <fstream>
#include <set>

#include "hulk/bsp/bsp.hpp"
#include "hulk/surface_io/stl.hpp"
#include "hulk/check/check.hpp"
#include "hulk/common/error.hpp"
#include "hulk/repair/repair.hpp"
#include "test_repair_common.hpp"

using namespace hulk;
using namespace repair_test;

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

Mesh to_mesh(const TriangleSoup& s) {
  std::vector<K::Point_3> pts;
  for (const Vec3& p : s.points) pts.emplace_back(p.x, p.y, p.z);
  std::vector<std::vector<std::size_t>> polys;
  for (const Tri& t : s.triangles) polys.push_back({t[0], t[1], t[2]});
  REQUIRE(PMP::is_polygon_soup_a_polygon_mesh(polys));
  Mesh m;
  PMP::polygon_soup_to_polygon_mesh(pts, polys, m);
  m.collect_garbage();
  return m;
}

double cgal_volume(const TriangleSoup& s) {
  Mesh m = to_mesh(s);
  return CGAL::to_double(PMP::volume(m));
}

// 10k random points in the (slightly enlarged) box (braced init: evaluated left to right).
std::vector<Vec3> sample_points(const Box3& box, unsigned seed = 7) {
  std::mt19937_64 rng(seed);
  const Vec3 e = box.extent();
  std::uniform_real_distribution<double> u(-0.05, 1.05);
  std::vector<Vec3> pts;
  for (int i = 0; i < 10000; ++i) pts.push_back(Vec3{box.lo.x + u(rng) * e.x, box.lo.y + u(rng) * e.y, box.lo.z + u(rng) * e.z});
  return pts;
}

// Answers of CGAL's Side_of_triangle_mesh: +1 inside, 0 on the boundary, -1 outside.
std::vector<int> classify(const TriangleSoup& s, const std::vector<Vec3>& pts) {
  Mesh m = to_mesh(s);
  REQUIRE(CGAL::is_closed(m));
  CGAL::Side_of_triangle_mesh<Mesh, K> side(m);
  std::vector<int> out;
  for (const Vec3& p : pts) out.push_back(static_cast<int>(side(K::Point_3(p.x, p.y, p.z))));
  return out;
}

// The same through the project's exact BSP classifier (what the mesher uses), same encoding.
std::vector<int> classify_bsp(const TriangleSoup& s, const std::vector<Vec3>& pts) {
  BspTree tree = BspTree::build(s);
  std::vector<int> out;
  for (const Vec3& p : pts) {
    Side x = tree.side(p);
    out.push_back(x == Side::Inside ? 1 : x == Side::Outside ? -1 : 0);
  }
  return out;
}

// The repaired solid must be valid and equal the clean one in volume and point classification.
void require_same_solid(const TriangleSoup& repaired, const TriangleSoup& clean) {
  SolidCheck chk = check_solid(repaired);
  INFO(to_text(chk));
  REQUIRE(chk.valid());
  const double v0 = cgal_volume(clean), v1 = cgal_volume(repaired);
  REQUIRE(v0 > 0);
  REQUIRE(std::abs(v1 - v0) <= 1e-9 * v0);
  const auto pts = sample_points(clean.bbox());
  const auto a = classify(clean, pts), b = classify(repaired, pts);
  REQUIRE(std::count(a.begin(), a.end(), 1) > 500);  // the sample really probes the interior
  REQUIRE(a == b);
  const auto c = classify_bsp(clean, pts), d = classify_bsp(repaired, pts);
  REQUIRE(c == a);  // the two classifiers agree on the clean solid
  REQUIRE(d == b);
}

std::string refusal(TriangleSoup s, const RepairOptions& opt = {}) {
  const TriangleSoup before = s;
  try {
    repair_solid(s, opt);
  } catch (const ModelError& e) {
    REQUIRE(s.triangles == before.triangles);  // left untouched
    REQUIRE(s.points == before.points);
    return e.what();
  }
  FAIL("repair did not refuse");
  return "";
}

}  // namespace

TEST_CASE("repair: a clean solid is left as it is", "[repair]") {
  TriangleSoup clean = dike(), s = clean;
  RepairReport r = repair_solid(s);
  CHECK_FALSE(r.changed());
  CHECK(r.ok);
  CHECK(r.float_exact);
  CHECK(s.triangles == clean.triangles);
  CHECK(r.summary() == "solid 'dike': no changes");
  CHECK(std::abs(r.volume_after - cgal_volume(clean)) <= 1e-9 * r.volume_after);
}

TEST_CASE("repair: all normals flipped (GeoModeller-style inverted solid)", "[repair]") {
  TriangleSoup clean = dike(), s = clean;
  flip_all(s);
  RepairReport r = repair_solid(s);
  CHECK(r.shells_inverted == 1);
  CHECK(r.triangles_flipped == 0);
  CHECK(r.volume_before < 0);
  CHECK(std::abs(r.volume_before + r.volume_after) <= 1e-9 * r.volume_after);
  require_same_solid(s, clean);
}

TEST_CASE("repair: 10% of triangles flipped, also on an inverted solid", "[repair]") {
  TriangleSoup clean = dike();
  const auto which = random_subset(clean.size(), clean.size() / 10, 3);
  for (bool inverted : {false, true}) {
    TriangleSoup s = clean;
    if (inverted) flip_all(s);
    for (auto t : which) flip(s, t);
    RepairReport r = repair_solid(s);
    CHECK(r.triangles_flipped == which.size());
    CHECK(r.shells_inverted == (inverted ? 1u : 0u));
    require_same_solid(s, clean);
  }
}

TEST_CASE("repair: vertices perturbed by 1e-9 relative are welded with --weld-tol", "[repair]") {
  TriangleSoup clean = dike();
  TriangleSoup s = unweld_perturbed(clean, 1e-9, 11);
  const double size = clean.bbox().max_extent();
  RepairOptions opt;
  opt.weld_tol = 1e-7 * size;
  RepairReport r = repair_solid(s, opt);
  CHECK(r.tol_welded == 3 * clean.size() - clean.points.size());
  CHECK(r.vertices_out == clean.points.size());
  CHECK(r.max_weld_move > 0);
  CHECK(r.max_weld_move <= 2 * std::sqrt(3.0) * 1e-9 * size);
  CHECK_FALSE(r.float_exact);  // noise is not float32: the CLI must write such points as ASCII
  require_same_solid(s, clean);

  SECTION("without a tolerance the pieces stay apart and the repair is refused") {
    std::string msg = refusal(unweld_perturbed(clean, 1e-9, 11));
    CHECK_THAT(msg, Catch::Contains("solid 'dike'"));
    CHECK_THAT(msg, Catch::Contains("could not be closed"));
  }
  SECTION("a tolerance of half the shortest edge or more is refused") {
    RepairOptions big;
    big.weld_tol = 0.5 * r.shortest_edge;
    std::string msg = refusal(unweld_perturbed(clean, 1e-9, 11), big);
    CHECK_THAT(msg, Catch::Contains("at least half the shortest triangle edge"));
  }
}

TEST_CASE("repair: a few triangles removed leave holes that are closed", "[repair]") {
  SECTION("scattered single triangles on the curved dike: 3-edge holes") {
    TriangleSoup clean = dike(), s = clean;
    const auto gone = scattered_triangles(clean, 5, 5);
    REQUIRE(gone.size() == 5);
    remove_triangles(s, gone);
    RepairReport r = repair_solid(s);
    CHECK(r.holes_closed == std::vector<std::size_t>(5, 3));
    CHECK(r.hole_triangles_added == 5);
    CHECK(r.float_exact);
    require_same_solid(s, clean);
  }
  SECTION("a planar patch with collinear boundary points on a grid cube") {
    TriangleSoup clean = grid_cube(8, 8), s = clean;
    // Cells (i, j) in 1..3 x 2..3 of the first face: 12 triangles, a 10-edge hole whose
    // sides hold collinear vertices (a degenerate triangle there would fail the check).
    std::vector<std::size_t> gone;
    for (int i = 1; i <= 3; ++i)
      for (int j = 2; j <= 3; ++j) gone.push_back(2 * (8 * i + j)), gone.push_back(2 * (8 * i + j) + 1);
    remove_triangles(s, gone);
    RepairReport r = repair_solid(s);
    CHECK(r.holes_closed == std::vector<std::size_t>{10});
    CHECK(r.hole_triangles_added == 8);  // n - 2 triangles, no new vertex
    CHECK(r.vertices_out == clean.points.size() - 2);  // the two inner grid points went away
    require_same_solid(s, clean);
  }
}

TEST_CASE("repair: two holes pinched at one vertex are closed separately", "[repair]") {
  TriangleSoup clean = grid_cube(8, 8), s = clean;
  // Triangle 0 of cell (0,0) and triangle 0 of cell (1,1) share only the grid point (1,1).
  remove_triangles(s, {0, 2 * (8 * 1 + 1)});
  {
    SolidCheck c = check_solid(s);
    REQUIRE(c.boundary_edges.count == 6);
    REQUIRE(c.non_manifold_vertices.count == 1);
  }
  RepairReport r = repair_solid(s);
  CHECK(r.holes_closed == std::vector<std::size_t>{3, 3});
  require_same_solid(s, clean);
}

TEST_CASE("repair: zero-area triangles inserted", "[repair]") {
  TriangleSoup clean = dike(), s = clean;
  // A repeated-vertex triangle and a free-standing collinear one.
  const Tri t0 = clean.triangles[10];
  add_triangle(s, {t0[0], t0[1], t0[0]});
  Vec3 a = clean.points[t0[0]], b = clean.points[t0[1]];
  s.points.push_back(0.5 * (a + b));
  add_triangle(s, {t0[0], t0[1], static_cast<std::uint32_t>(s.points.size() - 1)});
  // A cap: split the edge (a, b) of one neighbour at its midpoint m and put the degenerate
  // triangle (a, m, b) between the halves and the other neighbour (the surface stays closed).
  const std::size_t t1 = 200;
  const Tri T1 = clean.triangles[t1];
  const std::uint32_t ca = T1[0], cb = T1[1];
  std::size_t t2 = clean.size();
  for (std::size_t t = 0; t < clean.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (clean.triangles[t][k] == cb && clean.triangles[t][(k + 1) % 3] == ca) t2 = t;
  REQUIRE(t2 < clean.size());
  const Tri T2 = clean.triangles[t2];
  const std::uint32_t d = T2[0] + T2[1] + T2[2] - ca - cb;
  s.points.push_back(0.5 * (clean.points[ca] + clean.points[cb]));
  const auto m = static_cast<std::uint32_t>(s.points.size() - 1);
  s.triangles[t2] = {cb, m, d};
  add_triangle(s, {m, ca, d});
  add_triangle(s, {ca, m, cb});
  {
    SolidCheck before = check_solid(s);
    REQUIRE(before.degenerate.count == 3);
    REQUIRE(before.boundary_edges.count == 2);  // only the free-standing collinear triangle's
  }
  RepairReport r = repair_solid(s);
  CHECK(r.degenerate_dropped == 1);
  CHECK(r.collinear_dropped == 2);
  CHECK(r.caps_split == 1);
  CHECK(r.triangles_out == clean.size() + 2);  // both neighbours now split at m
  require_same_solid(s, clean);
}

TEST_CASE("repair: duplicated triangles", "[repair]") {
  TriangleSoup clean = dike(), s = clean;
  const auto which = random_subset(clean.size(), 40, 9);
  for (std::size_t i = 0; i < which.size(); ++i) {
    Tri t = clean.triangles[which[i]];
    if (i % 3 == 1) t = {t[1], t[2], t[0]};  // same triangle, other starting corner
    if (i % 3 == 2) t = {t[0], t[2], t[1]};  // reversed copy
    add_triangle(s, t);
  }
  RepairReport r = repair_solid(s);
  CHECK(r.duplicates_dropped == which.size());
  CHECK(r.triangles_out == clean.size());
  require_same_solid(s, clean);
}

TEST_CASE("repair: an ASCII file with several solid blocks, some inverted", "[repair]") {
  TriangleSoup clean = grid_cube(3, 6);
  // One block per cube face (as exporters write patches); faces 1 and 4 written inward.
  std::string text;
  for (int face = 0; face < 6; ++face) {
    text += "solid face" + std::to_string(face) + "\n";
    for (int k = 0; k < 18; ++k) {
      Tri t = clean.triangles[18 * face + k];
      if (face == 1 || face == 4) std::swap(t[1], t[2]);
      text += " facet normal 0 0 0\n  outer loop\n";
      for (auto v : t) {
        const Vec3& p = clean.points[v];
        text += "   vertex " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
      }
      text += "  endloop\n endfacet\n";
    }
    text += "endsolid face" + std::to_string(face) + "\n";
  }
  auto path = scratch("blocks") / "cube_blocks.stl";
  std::ofstream(path) << text;
  TriangleSoup s = read_stl(path.string());
  REQUIRE(s.patch_names.size() == 6);
  RepairReport r = repair_solid(s);
  CHECK(r.triangles_flipped == 36);
  CHECK(r.shells_inverted == 0);
  CHECK(s.patch_names.size() == 6);
  require_same_solid(s, clean);
}

TEST_CASE("repair: nested shells face the right way (cavity inward)", "[repair]") {
  TriangleSoup outer = grid_cube(2, 8), inner = grid_cube(2, 2, {3, 3, 3});  // both outward
  TriangleSoup s = outer;
  append_soup(s, inner);
  TriangleSoup clean = outer;
  append_soup(clean, grid_cube(2, 2, {3, 3, 3}, true));
  RepairReport r = repair_solid(s);
  CHECK(r.shells == 2);
  CHECK(r.shells_inverted == 1);
  CHECK(std::abs(r.volume_after - (512.0 - 8.0)) <= 1e-9 * 504.0);
  require_same_solid(s, clean);
  flip_all(s);  // both wrong now
  r = repair_solid(s);
  CHECK(r.shells_inverted == 2);
  require_same_solid(s, clean);
}

TEST_CASE("repair: a hole too large to close is refused, or closed with a higher limit", "[repair]") {
  TriangleSoup clean = grid_cube(12, 12), s = clean;
  std::vector<std::size_t> face;  // the whole first face: a hole of 4 x 12 edges
  for (std::size_t t = 0; t < 2 * 12 * 12; ++t) face.push_back(t);
  remove_triangles(s, face);
  std::string msg = refusal(s);
  CHECK_THAT(msg, Catch::Contains("solid 'cube': hole with 48 edges exceeds --max-hole-edges 32"));
  try {
    TriangleSoup copy = s;
    repair_solid(copy);
  } catch (const RepairError& e) {
    CHECK(e.report.holes_too_large == std::vector<std::size_t>{48});
    CHECK_FALSE(e.report.ok);
  }
  RepairOptions opt;
  opt.max_hole_edges = 48;
  RepairReport r = repair_solid(s, opt);
  CHECK(r.holes_closed == std::vector<std::size_t>{48});
  require_same_solid(s, clean);
}

TEST_CASE("repair: a self-intersecting solid is refused with the place", "[repair]") {
  TriangleSoup s = grid_cube(2, 4);
  append_soup(s, grid_cube(2, 4, {1.5, 1.5, 1.5}));  // two overlapping closed boxes in one solid
  s.name = "clay";
  std::string msg = refusal(s);
  CHECK_THAT(msg, Catch::Contains("solid 'clay': "));
  CHECK_THAT(msg, Catch::Contains("self-intersecting triangle pairs near ("));
}

TEST_CASE("repair: a T-junction (edge split on one side only) is zipped", "[repair]") {
  TriangleSoup clean = dike(), s = clean;
  const Tri T1 = clean.triangles[333];
  const std::uint32_t ca = T1[0], cb = T1[1];
  std::size_t t2 = clean.size();
  for (std::size_t t = 0; t < clean.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (clean.triangles[t][k] == cb && clean.triangles[t][(k + 1) % 3] == ca) t2 = t;
  REQUIRE(t2 < clean.size());
  const Tri T2 = clean.triangles[t2];
  const std::uint32_t d = T2[0] + T2[1] + T2[2] - ca - cb;
  s.points.push_back(0.5 * (clean.points[ca] + clean.points[cb]));
  const auto m = static_cast<std::uint32_t>(s.points.size() - 1);
  s.triangles[t2] = {cb, m, d};
  add_triangle(s, {m, ca, d});
  REQUIRE(check_solid(s).boundary_edges.count == 3);
  RepairReport r = repair_solid(s);
  CHECK(r.caps_split == 1);
  CHECK(r.holes_closed.empty());
  CHECK(r.triangles_out == clean.size() + 2);
  require_same_solid(s, clean);
}

TEST_CASE("repair: repairing a repaired solid changes nothing", "[repair]") {
  TriangleSoup clean = dike(), s = clean;
  flip_all(s);
  for (auto t : random_subset(s.size(), 50, 21)) flip(s, t);
  remove_triangles(s, scattered_triangles(s, 4, 8));
  add_triangle(s, s.triangles[7]);
  RepairReport first = repair_solid(s);
  CHECK(first.changed());
  const TriangleSoup once = s;
  RepairReport second = repair_solid(s);
  CHECK_FALSE(second.changed());
  CHECK(s.triangles == once.triangles);
  CHECK(s.points == once.points);
  CHECK(second.volume_before == first.volume_after);
  require_same_solid(s, clean);
}

TEST_CASE("repair: a larger hole on the curved surface closes without self-intersection", "[repair]") {
  TriangleSoup clean = dike(24), s = clean;
  // All triangles around one vertex and around its neighbours: a hole of a dozen edges or more.
  const std::uint32_t centre = clean.triangles[900][0];
  std::set<std::uint32_t> ring{centre};
  for (const Tri& t : clean.triangles)
    if (std::find(t.begin(), t.end(), centre) != t.end()) ring.insert(t.begin(), t.end());
  std::vector<std::size_t> gone;
  for (std::size_t t = 0; t < clean.size(); ++t)
    for (auto v : clean.triangles[t])
      if (ring.count(v)) {
        gone.push_back(t);
        break;
      }
  remove_triangles(s, gone);
  RepairReport r = repair_solid(s);
  REQUIRE(r.holes_closed.size() == 1);
  CHECK(r.holes_closed[0] >= 10);
  CHECK(r.hole_triangles_added == r.holes_closed[0] - 2);
  CHECK(r.float_exact);
  SolidCheck c = check_solid(s);
  INFO(to_text(c));
  REQUIRE(c.valid());  // closed, oriented, no self-intersection
  // The patch is a different surface; its volume differs from the clean one by a sliver only.
  const double v0 = cgal_volume(clean), v1 = cgal_volume(s);
  CHECK(std::abs(v1 - v0) < 1e-3 * v0);
}

TEST_CASE("repair: needle slivers are collapsed only when asked (--sliver-ratio)", "[repair]") {
  TriangleSoup clean = dike(), s = clean;
  // Split an edge (a, b) on both sides at a point a' a hair from a: the four triangles around
  // a' include two needles (a, a', c) and (a', a, d) with a 1e-8 short edge.
  const Tri T1 = clean.triangles[420];
  const std::uint32_t ca = T1[0], cb = T1[1], c = T1[2];
  std::size_t t2 = clean.size();
  for (std::size_t t = 0; t < clean.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (clean.triangles[t][k] == cb && clean.triangles[t][(k + 1) % 3] == ca) t2 = t;
  REQUIRE(t2 < clean.size());
  const Tri T2 = clean.triangles[t2];
  const std::uint32_t d = T2[0] + T2[1] + T2[2] - ca - cb;
  const Vec3 pa = clean.points[ca], pb = clean.points[cb];
  s.points.push_back(pa + 1e-8 * (pb - pa));
  const auto m = static_cast<std::uint32_t>(s.points.size() - 1);
  s.triangles[420] = {ca, m, c};
  add_triangle(s, {m, cb, c});
  s.triangles[t2] = {cb, m, d};
  add_triangle(s, {m, ca, d});
  REQUIRE(check_solid(s).valid());  // thin, but not a defect the check knows

  TriangleSoup untouched = s;
  RepairReport r0 = repair_solid(untouched);
  CHECK_FALSE(r0.changed());

  RepairOptions opt;
  opt.sliver_ratio = 1e-6;
  RepairReport r = repair_solid(s, opt);
  CHECK(r.needles_collapsed == 1);
  CHECK(r.max_needle_move == Approx(1e-8 * std::sqrt(dot(pb - pa, pb - pa))).epsilon(1e-6));
  CHECK(r.triangles_out == clean.size());
  CHECK(r.float_exact);  // the vertex kept is the input's
  require_same_solid(s, clean);
  // The generated model itself has no needles at that ratio.
  TriangleSoup c2 = clean;
  CHECK_FALSE(repair_solid(c2, opt).changed());
}

TEST_CASE("repair: small patch files of one surface are not closed up on their own", "[repair]") {
  // A cube written as six files, one per face (2 x 2 cells each, one face inward): each face
  // could be "closed" by filling its 8-edge boundary, which would make six flat pillows.
  TriangleSoup clean = grid_cube(2, 4), s = clean;
  s.name = "faces";
  s.files.clear();
  s.patch_names.clear();
  s.file_of_patch.clear();
  for (std::uint32_t f = 0; f < 6; ++f) {
    s.files.push_back("face" + std::to_string(f) + ".stl");
    s.patch_names.push_back("face" + std::to_string(f));
    s.file_of_patch.push_back(f);
  }
  for (std::size_t t = 0; t < s.size(); ++t) s.patch[t] = static_cast<std::uint32_t>(t / 8);
  for (std::size_t t = 16; t < 24; ++t) flip(s, t);
  RepairReport r = repair_solid(s);
  CHECK(r.parts == 1);
  CHECK(r.holes_closed.empty());
  CHECK(r.triangles_flipped == 8);
  require_same_solid(s, clean);
}

namespace {

// The same soup with its points renumbered in reverse: a numbering repair would change, so
// repair_solid takes its full path (weld, drop, orient, holes, re-check) on it.
TriangleSoup renumbered(const TriangleSoup& s) {
  TriangleSoup r = s;
  const auto n = static_cast<std::uint32_t>(s.points.size());
  for (std::uint32_t i = 0; i < n; ++i) r.points[n - 1 - i] = s.points[i];
  for (Tri& t : r.triangles)
    for (auto& v : t) v = n - 1 - v;
  return r;
}

// The soup with its points in order of first use (what repair leaves).
TriangleSoup first_use_order(const TriangleSoup& s) {
  TriangleSoup r = s;
  std::vector<std::uint32_t> to(s.points.size(), 0xffffffffu);
  r.points.clear();
  for (Tri& t : r.triangles)
    for (auto& v : t) {
      if (to[v] == 0xffffffffu) {
        to[v] = static_cast<std::uint32_t>(r.points.size());
        r.points.push_back(s.points[v]);
      }
      v = to[v];
    }
  return r;
}

// Two disjoint cubes as two files of one solid (the faulted formations' case).
TriangleSoup two_part_solid() {
  TriangleSoup a = grid_cube(3, 3), b = grid_cube(2, 2, {5, 0, 0});
  TriangleSoup s = a;
  s.name = "blocks";
  const auto off = static_cast<std::uint32_t>(a.points.size());
  s.points.insert(s.points.end(), b.points.begin(), b.points.end());
  for (Tri t : b.triangles) {
    for (auto& v : t) v += off;
    s.triangles.push_back(t);
  }
  s.files = {"west.stl", "east.stl"};
  s.patch_names = {"west", "east"};
  s.file_of_patch = {0, 1};
  s.patch.assign(a.size(), 0);
  s.patch.resize(s.size(), 1);
  return s;
}

}  // namespace

TEST_CASE("repair: a valid solid is checked once and not repaired, with the full repair's report",
          "[repair]") {
  for (const TriangleSoup& input : {first_use_order(dike()), first_use_order(two_part_solid())}) {
    INFO(input.name);
    TriangleSoup quick = input, full = renumbered(input);
    const RepairReport q = repair_solid(quick), f = repair_solid(full);
    // The shortcut left the soup exactly as it was and spent nothing on repairing.
    CHECK(quick.points == input.points);
    CHECK(quick.triangles == input.triangles);
    CHECK(quick.patch == input.patch);
    CHECK(q.seconds_repair == 0);
    CHECK(f.seconds_repair > 0);
    // Every figure of the full repair's report is the same.
    CHECK_FALSE(q.changed());
    CHECK_FALSE(f.changed());
    CHECK(q.ok);
    CHECK(q.checked);
    CHECK(q.summary() == f.summary());
    CHECK(q.parts == f.parts);
    CHECK(q.shells == f.shells);
    CHECK(q.shortest_edge == f.shortest_edge);
    CHECK(q.triangles_in == f.triangles_in);
    CHECK(q.vertices_in == f.vertices_in);
    CHECK(q.triangles_out == f.triangles_out);
    CHECK(q.vertices_out == f.vertices_out);
    CHECK(q.volume_before == f.volume_before);
    CHECK(q.volume_after == f.volume_after);
    CHECK(q.float_exact == f.float_exact);
    // and the full path's result is the same solid, renumbered.
    CHECK(first_use_order(full).points == input.points);
    CHECK(first_use_order(full).triangles == input.triangles);
    CHECK(q.parts == input.files.size());
  }
}

TEST_CASE("repair: a valid solid that still needs a change goes through the full repair", "[repair]") {
  // An unused point and an exact duplicate point: the check passes, repair drops and welds them.
  TriangleSoup s = first_use_order(dike());
  s.points.push_back({1e6, 1e6, 1e6});
  RepairReport r = repair_solid(s);
  CHECK(r.vertices_out == s.points.size());
  CHECK(s.points.back() != Vec3{1e6, 1e6, 1e6});
  CHECK(r.seconds_repair > 0);

  TriangleSoup d = first_use_order(dike());
  const std::uint32_t v = d.triangles[0][0];
  d.points.push_back(d.points[v]);
  d.triangles[0][0] = static_cast<std::uint32_t>(d.points.size() - 1);
  CHECK(check_solid(d).valid());  // exact coordinates: still a closed manifold
  RepairReport w = repair_solid(d);
  CHECK(w.exact_welded == 1);
  CHECK(w.changed());
  CHECK(d.points.size() == w.vertices_out);
}

TEST_CASE("check: stop_at_first_defect skips the later stages only for broken input", "[repair][check]") {
  CheckOptions stop;
  stop.stop_at_first_defect = true;
  const TriangleSoup clean = first_use_order(dike());
  // Valid: the same answer as the full check, every stage run.
  const SolidCheck full = check_solid(clean), quick = check_solid(clean, stop);
  CHECK(quick.valid());
  CHECK(quick.self_intersections_checked);
  CHECK(quick.nesting_checked);
  CHECK(quick.volume == full.volume);
  // Inverted (negative volume): no self-intersection pass, not valid.
  TriangleSoup inverted = clean;
  flip_all(inverted);
  const SolidCheck inv = check_solid(inverted, stop);
  CHECK_FALSE(inv.valid());
  CHECK(inv.volume_sign < 0);
  CHECK_FALSE(inv.self_intersections_checked);
  CHECK(check_solid(inverted).self_intersections_checked);
  // A hole: stops after the topology stage (no volume either).
  TriangleSoup holed = clean;
  remove_triangles(holed, {3});
  const SolidCheck hole = check_solid(holed, stop);
  CHECK_FALSE(hole.valid());
  CHECK(hole.boundary_edges.count == 3);
  CHECK(hole.volume_sign == 0);
  CHECK_FALSE(hole.self_intersections_checked);
  // Repair still turns the inverted solid outward.
  RepairReport r = repair_solid(inverted);
  CHECK(r.ok);
  CHECK(r.shells_inverted == 1);
}
