// The part index (a box tree over the model's parts) must not change any answer of the model:
// classify, materials_in_box, surface_within, surface_meets and the surface distance against
// brute-force loops over every solid and part in priority order, on models of many small solids
// that overlap and touch (coordinates on a coarse lattice, so query points fall exactly on faces,
// edges and vertices), with solids of several parts and materials shared by several solids.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "hulk/model/model.hpp"
#include "hulk/model/part_index.hpp"
#include "test_repair_common.hpp"

using namespace hulk;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

namespace {

// Independent of Box3::distance2: p's distance to its nearest point of the box (p clamped).
double clamped_distance2(const Box3& b, Vec3 p) {
  if (b.empty()) return std::numeric_limits<double>::infinity();
  const Vec3 q{std::clamp(p.x, b.lo.x, b.hi.x), std::clamp(p.y, b.lo.y, b.hi.y), std::clamp(p.z, b.lo.z, b.hi.z)};
  const Vec3 d = p - q;
  return d.x * d.x + d.y * d.y + d.z * d.z;
}

// A closed, outward octahedron of "radius" r around c.
TriangleSoup octahedron(Vec3 c, double r) {
  TriangleSoup s;
  s.name = "octahedron";
  s.points = {{c.x + r, c.y, c.z}, {c.x - r, c.y, c.z}, {c.x, c.y + r, c.z},
              {c.x, c.y - r, c.z}, {c.x, c.y, c.z + r}, {c.x, c.y, c.z - r}};
  s.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return s;
}

// Brute force, as the model answered before the index: every solid in order, every part.
Classification brute_classify(const Model& m, Vec3 p) {
  for (std::size_t i = 0; i < m.solids().size(); ++i) {
    const Solid& s = m.solids()[i];
    Side side = Side::Outside;
    for (const SolidPart& part : s.parts) {
      const Side ps = part.bsp().side(p);
      if (ps == Side::Inside) {
        side = ps;
        break;
      }
      if (ps == Side::OnBoundary) side = ps;
    }
    if (side != Side::Outside) return {s.material, static_cast<int>(i), side};
  }
  return {m.background(), -1, Side::Outside};
}

bool brute_within(const Model& m, int material, Vec3 p, double eps2) {
  for (const Solid& s : m.solids())
    if (material == m.background() || s.material == material)
      for (const SolidPart& part : s.parts)
        if (part.surface().within(p, eps2)) return true;
  return false;
}

bool brute_meets(const Model& m, const Box3& b) {
  for (const Solid& s : m.solids())
    for (const SolidPart& part : s.parts)
      if (part.surface().meets(b)) return true;
  return false;
}

double brute_distance(const Model& m, int material, Vec3 p) {
  double best = std::numeric_limits<double>::infinity();
  const K::Point_3 q(p.x, p.y, p.z);
  for (const Solid& s : m.solids()) {
    if (material != m.background() && s.material != material) continue;
    for (const SolidPart& part : s.parts)
      for (const Tri& t : part.soup().triangles) {
        auto pt = [&](int k) {
          const Vec3 v = part.soup().points[t[k]];
          return K::Point_3(v.x, v.y, v.z);
        };
        best = std::min(best, CGAL::squared_distance(q, K::Triangle_3(pt(0), pt(1), pt(2))));
      }
  }
  return std::sqrt(best);
}

// n solids on a 0.5 lattice in [0, 10]^3: cubes and octahedra of lattice sizes, so that many
// overlap or share faces exactly; every fifth solid has a second part; materials 1..7 repeat.
Model lattice_model(int n, std::mt19937& rng) {
  std::uniform_int_distribution<int> cell(0, 16), size(1, 6), kind(0, 2), material(1, 7);
  std::vector<SolidInput> in;
  for (int i = 0; i < n; ++i) {
    SolidInput s;
    s.name = "s" + std::to_string(i);
    s.material = material(rng);
    const int parts = i % 5 == 0 ? 2 : 1;
    for (int k = 0; k < parts; ++k) {
      const Vec3 lo{0.5 * cell(rng), 0.5 * cell(rng), 0.5 * cell(rng)};
      const double a = 0.5 * size(rng);
      if (kind(rng) == 0) s.parts.push_back(octahedron(lo + Vec3{a, a, a}, a));
      else s.parts.push_back(repair_test::grid_cube(1 + k, a, lo));
    }
    in.push_back(std::move(s));
  }
  ModelOptions opt;
  opt.threads = 2;
  return Model::from_solids(std::move(in), opt);
}

Vec3 query_point(std::mt19937& rng, bool on_lattice) {
  std::uniform_real_distribution<double> u(-0.5, 12);
  std::uniform_int_distribution<int> l(-1, 26);
  if (on_lattice) return {0.5 * l(rng), 0.5 * l(rng), 0.5 * l(rng)};
  return {u(rng), u(rng), u(rng)};
}

}  // namespace

TEST_CASE("box distance: the branch-free gap equals the distance to the clamped point") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int q = 0; q < 20000; ++q) {
    Box3 b;
    b.add(Vec3{u(rng), u(rng), u(rng)});
    b.add(Vec3{u(rng), u(rng), u(rng)});
    Vec3 p{u(rng), u(rng), u(rng)};
    if (q % 4 == 1) p.x = b.lo.x;  // on a face plane, inside or beyond the box on the other axes
    if (q % 4 == 2) p = {b.hi.x, b.lo.y, b.hi.z};
    REQUIRE(b.distance2(p) == clamped_distance2(b, p));
  }
  Box3 b;
  b.add(Vec3{0, 0, 0});
  b.add(Vec3{1, 2, 3});
  CHECK(b.distance2({0.5, 1, 1}) == 0);
  CHECK(b.distance2({-1, 1, 1}) == 1);
  CHECK(b.distance2({2, 4, 5}) == 1 + 4 + 4);
  CHECK(Box3{}.distance2({0, 0, 0}) == std::numeric_limits<double>::infinity());  // empty: nothing near
}

TEST_CASE("part index: containing, meeting and nearest visit exactly the boxes brute force finds") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 100), w(0, 8);
  std::vector<Box3> boxes;
  std::vector<std::uint32_t> ids;
  for (std::uint32_t i = 0; i < 3000; ++i) {
    Box3 b;
    const Vec3 lo{u(rng), u(rng), u(rng)};
    b.add(lo);
    b.add(lo + Vec3{w(rng), w(rng), w(rng)});
    boxes.push_back(b);
    ids.push_back(3 * i + 1);  // ids need not be positions
  }
  const PartIndex index(boxes, ids);
  REQUIRE(index.size() == boxes.size());
  for (int q = 0; q < 300; ++q) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    std::vector<std::uint32_t> got, want;
    index.containing(p, [&](std::uint32_t id) { got.push_back(id); });
    for (std::size_t i = 0; i < boxes.size(); ++i)
      if (boxes[i].contains(p)) want.push_back(ids[i]);
    std::sort(got.begin(), got.end());
    CHECK(got == want);

    Box3 qb;
    qb.add(p);
    qb.add(p + Vec3{w(rng), w(rng), w(rng)});
    got.clear();
    want.clear();
    index.meeting(qb, [&](std::uint32_t id) {
      got.push_back(id);
      return false;
    });
    for (std::size_t i = 0; i < boxes.size(); ++i)
      if (boxes[i].meets(qb)) want.push_back(ids[i]);
    std::sort(got.begin(), got.end());
    CHECK(got == want);

    // Nearest box (distance 0 when p is inside one) with a shrinking bound, against the minimum.
    double bound2 = std::numeric_limits<double>::infinity();
    index.nearest(p, bound2, [&](std::uint32_t id) {
      bound2 = std::min(bound2, clamped_distance2(boxes[(id - 1) / 3], p));
    });
    double want2 = std::numeric_limits<double>::infinity();
    for (const Box3& b : boxes) want2 = std::min(want2, clamped_distance2(b, p));
    CHECK(bound2 == want2);
  }
}

TEST_CASE("part index: the model's answers equal brute force over every solid in priority order") {
  std::mt19937 rng(2024);
  const Model m = lattice_model(120, rng);
  std::size_t boundary = 0, inside = 0, overlapped = 0;
  for (int q = 0; q < 4000; ++q) {
    const Vec3 p = query_point(rng, q % 2 == 0);
    const Classification got = m.classify(p), want = brute_classify(m, p);
    INFO("point (" << p.x << ", " << p.y << ", " << p.z << ")");
    CHECK(got.material == want.material);
    CHECK(got.solid == want.solid);
    CHECK(got.where == want.where);
    boundary += want.where == Side::OnBoundary;
    inside += want.where == Side::Inside;
    // Points inside a later solid too: the priority order decided them.
    if (want.solid >= 0)
      for (std::size_t s = static_cast<std::size_t>(want.solid) + 1; s < m.solids().size(); ++s)
        if (m.solids()[s].parts[0].bsp().side(p) != Side::Outside) {
          ++overlapped;
          break;
        }
  }
  // The oracle's cases must all occur for the comparison to mean something.
  CHECK(boundary > 100);
  CHECK(inside > 100);
  CHECK(overlapped > 100);

  for (int q = 0; q < 1500; ++q) {
    const Vec3 p = query_point(rng, q % 3 == 0);
    const int material = q % 8;  // 0: the background, every solid
    const double eps = 0.25 * (q % 5);
    INFO("point (" << p.x << ", " << p.y << ", " << p.z << "), material " << material << ", eps " << eps);
    CHECK(m.surface_within(material, p, eps * eps) == brute_within(m, material, p, eps * eps));
    const double d = m.surface_distance(material, p), want = brute_distance(m, material, p);
    CHECK(d == Approx(want).margin(1e-12));
    // The bounded search: the same point within the bound, nothing beyond it.
    const double bound = 0.5 * (q % 4);
    const auto r = m.nearest_surface_point(material, p, bound * bound, 0xFFFFFFFFu, nullptr);
    if (want < bound * (1 - 1e-12)) CHECK(r.distance == Approx(want).margin(1e-12));
    if (want > bound * (1 + 1e-12)) CHECK(std::isinf(r.distance));
  }

  for (int q = 0; q < 600; ++q) {
    const Vec3 lo = query_point(rng, true);
    const double a = 0.5 * (q % 4), b = 0.25 * (q % 3);
    Box3 box;
    box.add(lo);
    box.add(lo + Vec3{a, b, a + b});
    INFO("box (" << box.lo.x << ", " << box.lo.y << ", " << box.lo.z << ") - (" << box.hi.x << ", " << box.hi.y
                 << ", " << box.hi.z << ")");
    CHECK(m.surface_meets(box) == brute_meets(m, box));
    std::vector<Vec3> pts;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          pts.push_back(box.lo + Vec3{0.5 * i * (box.hi.x - box.lo.x), 0.5 * j * (box.hi.y - box.lo.y),
                                      0.5 * k * (box.hi.z - box.lo.z)});
    std::vector<std::int32_t> got(pts.size());
    m.materials_in_box(box, pts, got);
    for (std::size_t i = 0; i < pts.size(); ++i) CHECK(got[i] == brute_classify(m, pts[i]).material);
  }
}

TEST_CASE("part index: a material without solids has no surface; the background sees every solid") {
  std::mt19937 rng(5);
  const Model m = lattice_model(10, rng);
  CHECK(std::isinf(m.surface_distance(99, {1, 1, 1})));
  CHECK_FALSE(m.surface_within(99, {1, 1, 1}, 1e6));
  CHECK(m.surface_within(m.background(), {1, 1, 1}, 1e6));
}
