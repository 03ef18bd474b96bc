// SurfaceIndex::within (exact "some triangle within eps", closed ball) against a brute-force
// oracle: CGAL's squared_distance(Point_3, Triangle_3) in exact rationals on every triangle, and
// analytic answers for points at exactly eps from a face, an edge or a vertex.
#include <CGAL/Gmpq.h>
#include <CGAL/Simple_cartesian.h>

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>

#include "hulk/distance/distance.hpp"

using K = CGAL::Simple_cartesian<CGAL::Gmpq>;
using hulk::Tri;
using hulk::TriangleSoup;
using hulk::Vec3;

namespace {

bool brute_within(const TriangleSoup& s, Vec3 p, double r2) {
  K::Point_3 q(p.x, p.y, p.z);
  for (const Tri& t : s.triangles) {
    auto pt = [&](int k) {
      const Vec3& v = s.points[t[k]];
      return K::Point_3(v.x, v.y, v.z);
    };
    // Skip triangles whose bounding box is clearly farther (a generous margin keeps it safe).
    double box2 = 0;
    for (int a = 0; a < 3; ++a) {
      double lo = std::min({s.points[t[0]][a], s.points[t[1]][a], s.points[t[2]][a]});
      double hi = std::max({s.points[t[0]][a], s.points[t[1]][a], s.points[t[2]][a]});
      double d = p[a] < lo ? lo - p[a] : (p[a] > hi ? p[a] - hi : 0);
      box2 += d * d;
    }
    if (box2 > r2 * (1 + 1e-6) + 1e-300) continue;
    if (CGAL::squared_distance(q, K::Triangle_3(pt(0), pt(1), pt(2))) <= K::FT(r2)) return true;
  }
  return false;
}

void add(TriangleSoup& s, Vec3 a, Vec3 b, Vec3 c) {
  auto i = static_cast<std::uint32_t>(s.points.size());
  s.points.insert(s.points.end(), {a, b, c});
  s.triangles.push_back({i, i + 1, i + 2});
}

double below(double x) { return std::nextafter(x, -INFINITY); }
double above(double x) { return std::nextafter(x, INFINITY); }

}  // namespace

TEST_CASE("within: exactly eps from a face, an edge, a vertex is within; one ulp further is not") {
  TriangleSoup s;
  add(s, {0, 0, 0}, {4, 0, 0}, {0, 4, 0});           // horizontal
  add(s, {14, 8, 8}, {8, 14, 8}, {8, 8, 14});        // plane x + y + z = 30, tilted
  hulk::SurfaceIndex idx(std::make_shared<const TriangleSoup>(s));
  struct Case {
    Vec3 p;
    double r2;  // exact squared distance to the nearest triangle
    const char* what;
  };
  const Case cases[] = {
      {{1, 1, 0.75}, 0.5625, "above the horizontal face"},
      {{2, -0.375, 0}, 0.140625, "beside an edge, in the plane"},
      {{2, -0.5, -1.5}, 2.5, "off an edge, out of the plane"},
      {{-3, -4, 0}, 25, "off a vertex"},
      {{-0.25, -0.25, -0.25}, 0.1875, "off a vertex, diagonal"},
      {{11, 11, 11}, 3, "off the tilted face (distance sqrt 3)"},
      {{9, 9, 9}, 3, "off the tilted face, the other side"},
      {{16, 8, 8}, 4, "beyond a tilted corner"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    REQUIRE(brute_within(s, c.p, c.r2));  // the oracle agrees the tie is within
    CHECK(idx.within(c.p, c.r2));
    CHECK(idx.within(c.p, above(c.r2)));
    CHECK_FALSE(brute_within(s, c.p, below(c.r2)));
    CHECK_FALSE(idx.within(c.p, below(c.r2)));
  }
  // A triangle strictly inside the ball is within (its surface does not meet the sphere's).
  CHECK(idx.within({1, 1, 0.5}, 100));
  CHECK(idx.within({1, 1, 0}, 0));         // on the face, zero radius
  CHECK(idx.within({4, 0, 0}, 0));         // a vertex
  CHECK_FALSE(idx.within({1, 1, 1e-300}, 0));
}

TEST_CASE("within agrees with the brute-force exact predicate on random and degenerate queries") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-10, 10);
  auto lattice = [&](double step) { return std::round(u(rng) / step) * step; };
  TriangleSoup s;
  for (int i = 0; i < 60; ++i) {  // general triangles
    Vec3 a{u(rng), u(rng), u(rng)};
    Vec3 b{a.x + u(rng) / 4, a.y + u(rng) / 4, a.z + u(rng) / 4};
    Vec3 c{a.x + u(rng) / 4, a.y + u(rng) / 4, a.z};
    add(s, a, b, c);
  }
  for (int i = 0; i < 60; ++i) {  // lattice triangles: ties and coplanar queries abound
    Vec3 a{lattice(0.5), lattice(0.5), lattice(0.5)};
    Vec3 b = a, c = a;
    b.x += 1.5;
    c.y += 1;
    if (i % 3 == 1) c.z += 0.5;
    if (i % 3 == 2) b.z -= 1;
    add(s, a, b, c);
  }
  add(s, {1, 1, 1}, {2, 2, 2}, {3, 3, 3});  // degenerate: collinear
  add(s, {0, 0, 5}, {0, 0, 5}, {1, 0.5, 5});  // degenerate: a repeated corner
  add(s, {5e5 + 0.125, 5e6, -200}, {5e5 + 40, 5e6 + 3, -199.5}, {5e5 + 7, 5e6 + 50, -230});  // UTM
  hulk::SurfaceIndex idx(std::make_shared<const TriangleSoup>(s));
  int tested = 0, hits = 0;
  for (int i = 0; i < 20000; ++i) {
    Vec3 p;
    double r2;
    switch (i % 5) {
      case 0:  // anywhere
        p = {u(rng), u(rng), u(rng)};
        r2 = std::fabs(u(rng)) / 4;
        break;
      case 1:  // on the lattice, squared radius on the lattice: exact ties happen
        p = {lattice(0.25), lattice(0.25), lattice(0.25)};
        r2 = std::round(std::fabs(u(rng)) * 8) / 16;
        break;
      case 2: {  // near a triangle corner, tiny radii
        const Vec3& v = s.points[rng() % s.points.size()];
        p = {v.x + u(rng) * 1e-6, v.y + u(rng) * 1e-6, v.z};
        r2 = std::fabs(u(rng)) * 1e-12;
        break;
      }
      case 3: {  // near the degenerate triangles, radii near their distance
        double t = 1 + std::fabs(u(rng)) / 5;
        p = i % 8 == 3 ? Vec3{t + lattice(0.25) / 8, t, t + lattice(0.25) / 8}
                       : Vec3{t / 3 + lattice(0.5) / 8, t / 6, 5 + lattice(0.5) / 8};
        r2 = std::fabs(u(rng)) / 50;
        break;
      }
      default: {  // near the UTM triangle
        p = {5e5 + 10 + u(rng), 5e6 + 10 + u(rng), -205 + u(rng)};
        r2 = std::fabs(u(rng)) * 10;
        break;
      }
    }
    bool want = brute_within(s, p, r2);
    bool got = idx.within(p, r2);
    if (want != got) FAIL(std::setprecision(17) << "p = (" << p.x << ", " << p.y << ", " << p.z << "), r2 = " << r2 << ": want " << want);
    ++tested;
    hits += want;
  }
  CHECK(tested == 20000);
  CHECK(hits > 2000);  // both answers well represented
  CHECK(hits < 18000);
}

namespace {

bool brute_meets(const TriangleSoup& s, const hulk::Box3& b) {
  K::Iso_cuboid_3 q(K::Point_3(b.lo.x, b.lo.y, b.lo.z), K::Point_3(b.hi.x, b.hi.y, b.hi.z));
  for (const Tri& t : s.triangles) {
    auto pt = [&](int k) {
      const Vec3& v = s.points[t[k]];
      return K::Point_3(v.x, v.y, v.z);
    };
    if (CGAL::do_intersect(q, K::Triangle_3(pt(0), pt(1), pt(2)))) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("meets agrees with the brute-force exact box-triangle test, touching boxes included, also through a region's candidates") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-10, 10);
  auto lattice = [&](double step) { return std::round(u(rng) / step) * step; };
  TriangleSoup s;
  for (int i = 0; i < 80; ++i) {  // general triangles
    Vec3 a{u(rng), u(rng), u(rng)};
    add(s, a, {a.x + u(rng) / 4, a.y + u(rng) / 4, a.z + u(rng) / 4}, {a.x + u(rng) / 4, a.y + u(rng) / 4, a.z});
  }
  for (int i = 0; i < 80; ++i) {  // lattice triangles: boxes touch them at faces, edges, corners
    Vec3 a{lattice(0.5), lattice(0.5), lattice(0.5)};
    Vec3 b = a, c = a;
    b.x += 1.5;
    c.y += 1;
    if (i % 2) c.z += 0.5;
    add(s, a, b, c);
  }
  add(s, {5e5 + 0.125, 5e6, -200}, {5e5 + 40, 5e6 + 3, -199.5}, {5e5 + 7, 5e6 + 50, -230});  // UTM
  hulk::SurfaceIndex idx(std::make_shared<const TriangleSoup>(s));
  int hits = 0, misses = 0;
  for (int i = 0; i < 6000; ++i) {
    hulk::Box3 b;
    switch (i % 4) {
      case 0: {  // anywhere, any size
        Vec3 lo{u(rng), u(rng), u(rng)};
        b = {lo, {lo.x + std::fabs(u(rng)) / 8, lo.y + std::fabs(u(rng)) / 8, lo.z + std::fabs(u(rng)) / 8}};
        break;
      }
      case 1: {  // on the lattice: faces, edges and corners touch lattice triangles exactly
        Vec3 lo{lattice(0.25), lattice(0.25), lattice(0.25)};
        b = {lo, {lo.x + 0.25 * (1 + rng() % 3), lo.y + 0.25 * (1 + rng() % 3), lo.z + 0.25 * (rng() % 3)}};
        break;
      }
      case 2: {  // a point box at a vertex or one ulp off it
        Vec3 v = s.points[rng() % s.points.size()];
        if (i % 8 == 2) v.z = std::nextafter(v.z, INFINITY);
        b = {v, v};
        break;
      }
      default: {  // near the UTM triangle
        Vec3 lo{5e5 + 10 + u(rng), 5e6 + 10 + u(rng), -205 + u(rng)};
        b = {lo, {lo.x + std::fabs(u(rng)), lo.y + std::fabs(u(rng)), lo.z + std::fabs(u(rng)) / 4}};
      }
    }
    const bool want = brute_meets(s, b);
    INFO("box " << std::setprecision(17) << b.lo.x << " " << b.lo.y << " " << b.lo.z << " - " << b.hi.x << " "
                << b.hi.y << " " << b.hi.z);
    REQUIRE(idx.meets(b) == want);
    // Through the candidates of a region holding the box: the box itself (faces shared), or the
    // box grown by up to its own size on each side.
    hulk::Box3 region = b;
    if (i % 3) {
      const Vec3 e = b.extent();
      for (int a = 0; a < 3; ++a) {
        region.lo[a] -= e[a] * (rng() % 4) / 3.0;
        region.hi[a] += e[a] * (rng() % 4) / 3.0;
      }
    }
    std::vector<hulk::SurfaceIndex::Candidate> near;
    idx.candidates(region, near);
    for (const auto& c : near) REQUIRE(c.box.meets(region));
    REQUIRE(idx.meets(b, near) == want);
    if (want) REQUIRE(!near.empty());
    // With a limit: the same list when it fits, nothing (and false) when it does not.
    std::vector<hulk::SurfaceIndex::Candidate> capped;
    const std::size_t limit = i % 5;
    const bool fit = idx.candidates(region, capped, limit);
    REQUIRE(fit == (near.size() <= limit));
    REQUIRE(capped.size() == (fit ? near.size() : 0));
    (want ? hits : misses) += 1;
  }
  CHECK(hits > 500);  // both answers exercised
  CHECK(misses > 500);
}
