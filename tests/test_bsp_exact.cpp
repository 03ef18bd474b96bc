// Why split vertices must stay implicit: rounding an intersection point to doubles puts it on the
// wrong side of nearby planes. The BSP's implicit-point predicates are checked against CGAL's
// exact constructions (Epeck), and a near-degenerate solid against Side_of_triangle_mesh.
#include <catch2/catch.hpp>

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include "../src/common/orient_filter.hpp"
#include "test_bsp_common.hpp"

using namespace bsptest;
using hulk::bsp_detail::Plane3;
using EK = CGAL::Exact_predicates_exact_constructions_kernel;

namespace {

EK::Point_3 ep(Vec3 p) { return {p.x, p.y, p.z}; }
Vec3 rounded(const EK::Point_3& p) { return {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())}; }
int esign(const Plane3& q, const EK::Point_3& x) {
  return static_cast<int>(CGAL::orientation(ep(q.a), ep(q.b), ep(q.c), x));
}
EK::Plane_3 eplane(const Plane3& p) { return {ep(p.a), ep(p.b), ep(p.c)}; }

struct Gen {
  std::mt19937_64 g;
  double scale, offset;
  Vec3 point() {
    std::uniform_real_distribution<double> u(-1, 1);
    return {offset + fl(scale * u(g)), offset + fl(scale * u(g)), fl(scale * u(g))};
  }
  // A plane through `x` moved by a few ulps: the rounded point is (nearly) in it, the exact one
  // is off by less than the rounding error.
  Plane3 plane_through(Vec3 x) {
    int axis = static_cast<int>(g() % 3);
    int steps = static_cast<int>(g() % 5) - 2;
    for (int s = 0; s < std::abs(steps); ++s) x[axis] = std::nextafter(x[axis], steps > 0 ? 1e300 : -1e300);
    return {x, point(), point()};
  }
};

}  // namespace

TEST_CASE("edge x plane point: implicit predicate is exact where rounding fails", "[bsp][exact]") {
  for (double offset : {0.0, 4.5e5}) {
    Gen gen{std::mt19937_64(42), 1.0, offset};
    int trials = 0, rounding_wrong = 0, ours_wrong = 0;
    while (trials < 20000) {
      Vec3 a = gen.point(), b = gen.point();
      Plane3 p{gen.point(), gen.point(), gen.point()};
      int sa = esign(p, ep(a)), sb = esign(p, ep(b));
      if (sa * sb >= 0) continue;  // the edge must cross the plane strictly
      auto hit = CGAL::intersection(EK::Line_3(ep(a), ep(b)), eplane(p));
      const EK::Point_3* x = hit ? boost::get<EK::Point_3>(&*hit) : nullptr;
      REQUIRE(x != nullptr);
      Plane3 q = gen.plane_through(rounded(*x));
      int exact = esign(q, *x);
      int from_rounded = esign(q, ep(rounded(*x)));
      ++trials;
      rounding_wrong += exact != from_rounded;
      ours_wrong += hulk::bsp_detail::side_of_edge_plane_point(a, b, p, q) != exact;
    }
    INFO("offset " << offset << ": rounded point on the wrong side in " << rounding_wrong << " of " << trials);
    CHECK(ours_wrong == 0);
    CHECK(rounding_wrong > trials / 20);
  }
}

TEST_CASE("input point vs plane: the per-plane filter is exact near and in the plane", "[bsp][exact]") {
  // Points rounded from exact points of the plane, then nudged by a few ulps: the sign is
  // decided within the rounding error, the hard case of any floating-point filter.
  for (double offset : {0.0, 4.5e5, 5.2e6}) {
    Gen gen{std::mt19937_64(7), 1.0, offset};
    std::size_t fallbacks = 0, zero = 0, wrong = 0, wrong_plain = 0;
    const int trials = 20000;
    for (int i = 0; i < trials; ++i) {
      const Vec3 a = gen.point(), b = gen.point(), c = gen.point();
      // Every other point is an integer combination (exactly in the plane on these grids, so
      // zero before the nudge), the others random points of the plane rounded.
      std::uniform_real_distribution<double> uv(-0.5, 1.5);
      const double u = i % 2 ? std::round(2 * uv(gen.g)) : uv(gen.g), v = i % 2 ? std::round(2 * uv(gen.g)) : uv(gen.g);
      const EK::Point_3 on = ep(a) + EK::FT(u) * (ep(b) - ep(a)) + EK::FT(v) * (ep(c) - ep(a));
      Vec3 p = rounded(on);
      const int axis = i % 3, steps = (i / 2) % 5 - 2;
      for (int s = 0; s < std::abs(steps); ++s) p[axis] = std::nextafter(p[axis], steps > 0 ? 1e300 : -1e300);
      const int exact = static_cast<int>(CGAL::orientation(ep(a), ep(b), ep(c), ep(p)));
      zero += exact == 0;
      wrong += hulk::bsp_detail::orientation_per_plane(a, b, c, p, &fallbacks) != exact;
      // The same determinant rounded, sign taken as is: what the filter must not do.
      const Vec3 n = cross(b - a, c - a);
      const double d = dot(n, p - a);
      wrong_plain += (d > 0 ? 1 : d < 0 ? -1 : 0) != exact;
    }
    INFO("offset " << offset << ": " << fallbacks << " exact fallbacks, " << zero << " points exactly in the plane, "
                   << wrong_plain << " rounded signs wrong");
    CHECK(wrong == 0);
    CHECK(zero > trials / 20);        // points exactly in the plane: only exact arithmetic says 0
    CHECK(wrong_plain > 0);           // the cases really are beyond plain rounding
    CHECK(fallbacks >= wrong_plain);  // every one of those went to the exact evaluation
  }
}

TEST_CASE("three-plane point: implicit predicate is exact where rounding fails", "[bsp][exact]") {
  for (double offset : {0.0, 4.5e5}) {
    Gen gen{std::mt19937_64(7), 1.0, offset};
    int trials = 0, rounding_wrong = 0, ours_wrong = 0;
    while (trials < 10000) {
      Plane3 f{gen.point(), gen.point(), gen.point()}, p1{gen.point(), gen.point(), gen.point()},
          p2{gen.point(), gen.point(), gen.point()};
      auto hit = CGAL::intersection(eplane(f), eplane(p1), eplane(p2));
      const EK::Point_3* x = hit ? boost::get<EK::Point_3>(&*hit) : nullptr;
      if (!x) continue;
      Vec3 xr = rounded(*x);
      if (std::abs(xr.x - offset) > 4 || std::abs(xr.y - offset) > 4 || std::abs(xr.z) > 4) continue;
      Plane3 q = gen.plane_through(xr);
      int exact = esign(q, *x);
      ++trials;
      rounding_wrong += exact != esign(q, ep(xr));
      ours_wrong += hulk::bsp_detail::side_of_three_plane_point(f, p1, p2, q) != exact;
    }
    INFO("offset " << offset << ": rounded point on the wrong side in " << rounding_wrong << " of " << trials);
    CHECK(ours_wrong == 0);
    CHECK(rounding_wrong > trials / 20);
  }
}

TEST_CASE("near-degenerate solid: rounding would misplace cut vertices, the tree stays exact", "[bsp][exact]") {
  // A layer at UTM-like coordinates whose dome and trough rise by only 3e-5 over a few metres
  // (heights on a 2^-20 grid): neighbouring planes are nearly coplanar, their intersections
  // ill-conditioned.
  TriangleSoup s = make_layer(24, 10.0, 3e-5, {452000.0, 6210000.0, 0});
  Oracle oracle(s);
  // Within the solid itself: cut points of an input edge with another triangle's plane, checked
  // against a third triangle's plane. Rounding the cut point flips the side in some cases.
  std::mt19937_64 g(3);
  std::vector<std::size_t> dome;  // top triangles of the bump, where planes differ by ~1e-7
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tr = s.triangles[t];
    double lo = std::min({s.points[tr[0]].z, s.points[tr[1]].z, s.points[tr[2]].z});
    double hi = std::max({s.points[tr[0]].z, s.points[tr[1]].z, s.points[tr[2]].z});
    if (lo > 3 && (lo != 5.0 || hi != 5.0)) dome.push_back(t);
  }
  REQUIRE(dome.size() > 10);
  auto plane = [&](std::size_t t) {
    const auto& tr = s.triangles[t];
    return Plane3{s.points[tr[0]], s.points[tr[1]], s.points[tr[2]]};
  };
  int cuts = 0, rounding_wrong = 0, ours_wrong = 0;
  std::vector<Vec3> probes;
  for (int trial = 0; trial < 400000 && cuts < 40000; ++trial) {
    std::size_t t = dome[g() % dome.size()], u = dome[g() % dome.size()], w = dome[g() % dome.size()];
    if (t == u || u == w || t == w) continue;
    int k = static_cast<int>(g() % 3);
    Vec3 a = s.points[s.triangles[t][k]], b = s.points[s.triangles[t][(k + 1) % 3]];
    Plane3 p = plane(u), q = plane(w);
    if (esign(p, ep(a)) * esign(p, ep(b)) >= 0) continue;
    auto hit = CGAL::intersection(EK::Line_3(ep(a), ep(b)), eplane(p));
    const EK::Point_3* x = hit ? boost::get<EK::Point_3>(&*hit) : nullptr;
    REQUIRE(x != nullptr);
    ++cuts;
    int exact = esign(q, *x);
    rounding_wrong += exact != esign(q, ep(rounded(*x)));
    ours_wrong += hulk::bsp_detail::side_of_edge_plane_point(a, b, p, q) != exact;
    if (probes.size() < 20000) probes.push_back(rounded(*x));
  }
  INFO(cuts << " cut points, rounded one on the wrong side of a third plane in " << rounding_wrong);
  CHECK(cuts > 1000);
  CHECK(rounding_wrong > 0);
  CHECK(ours_wrong == 0);
  // The tree, every order, against the oracle: uniform points, surface points, the rounded cut
  // points (all within rounding distance of the surface) and points a few ulps off the surface.
  auto pts = random_points(bbox(s), 100000, 9);
  auto on = surface_points(s, 20000, 10, false);
  auto near = surface_points(s, 20000, 11, true);
  pts.insert(pts.end(), on.begin(), on.end());
  pts.insert(pts.end(), near.begin(), near.end());
  pts.insert(pts.end(), probes.begin(), probes.end());
  for (hulk::BspOrder order : {hulk::BspOrder::Hybrid, hulk::BspOrder::Random, hulk::BspOrder::Input}) {
    hulk::BspOptions opt;
    opt.order = order;
    hulk::BspTree tree = hulk::BspTree::build(s, opt);
    std::size_t bad = 0, boundary = 0;
    for (const Vec3& p : pts) {
      Side o = oracle(p);
      boundary += o == Side::OnBoundary;
      bad += tree.side(p) != o;
    }
    INFO(hulk::to_string(order) << ": " << tree.stats().split_vertices << " cut vertices, "
                                << tree.stats().exact_fallbacks << " exact fallbacks");
    CHECK(bad == 0);
    CHECK(boundary >= on.size());
    CHECK(tree.stats().split_vertices > 0);
    CHECK(tree.stats().exact_fallbacks > 0);
  }
}

TEST_CASE("box vs plane: a side the filter proves for a whole box holds at every corner and inside, exactly", "[bsp][exact]") {
  // Boxes near, touching and across planes at UTM-like offsets; some corners exactly in the plane.
  for (double offset : {0.0, 4.5e5, 5.2e6}) {
    Gen gen{std::mt19937_64(19), 1.0, offset};
    std::uniform_real_distribution<double> uv(-0.5, 1.5), w(0, 1);
    int proven = 0, open = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vec3 a = gen.point(), b = gen.point(), c = gen.point();
      const double u = i % 2 ? std::round(2 * uv(gen.g)) : uv(gen.g), v = i % 2 ? std::round(2 * uv(gen.g)) : uv(gen.g);
      Vec3 lo = rounded(ep(a) + EK::FT(u) * (ep(b) - ep(a)) + EK::FT(v) * (ep(c) - ep(a)));
      const double size = std::ldexp(1.0, -static_cast<int>(i % 40));  // 1 down to ~1e-12
      const int axis = i % 3;
      const int steps = (i / 3) % 7 - 3;  // the corner moved off the plane by a few ulps
      for (int s = 0; s < std::abs(steps); ++s) lo[axis] = std::nextafter(lo[axis], steps > 0 ? 1e300 : -1e300);
      if (i % 2) lo[(axis + 1) % 3] += (i % 4 == 1 ? 1.5 : -2.5) * size;  // off the plane, near it
      const hulk::Box3 box{lo, {lo.x + size * w(gen.g), lo.y + size * w(gen.g), lo.z + size * w(gen.g)}};
      const int s = hulk::detail::PlaneSideFilter(a, b, c).proven_side(box);
      if (s == 0) {
        ++open;
        continue;
      }
      ++proven;
      for (int k = 0; k < 8; ++k) {
        const Vec3 corner{(k & 1) ? box.hi.x : box.lo.x, (k & 2) ? box.hi.y : box.lo.y, (k & 4) ? box.hi.z : box.lo.z};
        REQUIRE(static_cast<int>(CGAL::orientation(ep(a), ep(b), ep(c), ep(corner))) == s);
      }
      const Vec3 mid{box.lo.x + (box.hi.x - box.lo.x) * w(gen.g), box.lo.y + (box.hi.y - box.lo.y) * w(gen.g),
                     box.lo.z + (box.hi.z - box.lo.z) * w(gen.g)};
      REQUIRE(static_cast<int>(CGAL::orientation(ep(a), ep(b), ep(c), ep(mid))) == s);
    }
    INFO("offset " << offset);
    CHECK(proven > 2000);  // both outcomes exercised
    CHECK(open > 2000);
  }
}
