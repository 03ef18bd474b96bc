// Shared by the BSP tests: test solids and the CGAL Side_of_triangle_mesh oracle.
#pragma once
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "hulk/bsp/bsp.hpp"
#include "hulk/surface_io/stl.hpp"

namespace bsptest {

using hulk::Side;
using hulk::TriangleSoup;
using hulk::Vec3;

// Coordinates snapped to multiples of 2^-20: float-exact for |x| < 16, and sums of a few of
// them are exact in double, so midpoints and dyadic barycentres lie exactly on the surface.
inline double fl(double x) { return std::ldexp(std::round(std::ldexp(x, 20)), -20); }
inline Vec3 flv(double x, double y, double z) { return {fl(x), fl(y), fl(z)}; }

inline std::uint32_t add_point(TriangleSoup& s, Vec3 p) {
  s.points.push_back(p);
  return static_cast<std::uint32_t>(s.points.size() - 1);
}
inline void add_tri(TriangleSoup& s, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  s.triangles.push_back({a, b, c});
}

// Axis-aligned box [lo, hi], 12 triangles, outward.
inline TriangleSoup make_cube(Vec3 lo, Vec3 hi) {
  TriangleSoup s;
  s.name = "cube";
  for (int i = 0; i < 8; ++i)
    add_point(s, {(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
  // Faces as quads (counterclockwise seen from outside).
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (auto& f : q) {
    add_tri(s, f[0], f[1], f[2]);
    add_tri(s, f[0], f[2], f[3]);
  }
  return s;
}

// UV sphere with float-rounded vertices.
inline TriangleSoup make_sphere(Vec3 c, double r, int nlat, int nlon) {
  TriangleSoup s;
  s.name = "sphere";
  std::uint32_t south = add_point(s, flv(c.x, c.y, c.z - r));
  std::vector<std::uint32_t> ring;
  for (int i = 1; i < nlat; ++i) {
    double th = M_PI * i / nlat - M_PI / 2;
    for (int j = 0; j < nlon; ++j) {
      double ph = 2 * M_PI * j / nlon;
      ring.push_back(add_point(s, flv(c.x + r * std::cos(th) * std::cos(ph), c.y + r * std::cos(th) * std::sin(ph),
                                      c.z + r * std::sin(th))));
    }
  }
  std::uint32_t north = add_point(s, flv(c.x, c.y, c.z + r));
  auto at = [&](int i, int j) { return ring[(i - 1) * nlon + (j % nlon)]; };
  for (int j = 0; j < nlon; ++j) add_tri(s, south, at(1, j + 1), at(1, j));
  for (int i = 1; i + 1 < nlat; ++i)
    for (int j = 0; j < nlon; ++j) {
      add_tri(s, at(i, j), at(i, j + 1), at(i + 1, j + 1));
      add_tri(s, at(i, j), at(i + 1, j + 1), at(i + 1, j));
    }
  for (int j = 0; j < nlon; ++j) add_tri(s, north, at(nlat - 1, j), at(nlat - 1, j + 1));
  return s;
}

// Concave dart: a 5-pointed star prism (z in [0,1]) with a pyramid roof (apex z=2.5).
inline TriangleSoup make_dart() {
  TriangleSoup s;
  s.name = "dart";
  const int n = 10;
  std::uint32_t cb = add_point(s, {0, 0, 0});
  std::uint32_t apex = add_point(s, {0, 0, 2.5});
  std::vector<std::uint32_t> bot, top;
  for (int i = 0; i < n; ++i) {
    double r = (i % 2 == 0) ? 2.0 : 0.75;
    double a = 2 * M_PI * i / n;
    double x = fl(r * std::cos(a)), y = fl(r * std::sin(a));
    bot.push_back(add_point(s, {x, y, 0}));
    top.push_back(add_point(s, {x, y, 1}));
  }
  for (int i = 0; i < n; ++i) {
    int j = (i + 1) % n;
    add_tri(s, cb, bot[j], bot[i]);  // bottom, normal -z
    add_tri(s, bot[i], bot[j], top[j]);
    add_tri(s, bot[i], top[j], top[i]);
    add_tri(s, apex, top[i], top[j]);  // roof
  }
  return s;
}

// Layered block over [0,w]^2 on an n x n grid: bottom and top are height fields with flat
// plateaus at round heights (zb = 1, zt = 5) and bumps, vertical walls on the box faces.
// `base` shifts x and y (large offsets make UTM-like coordinates).
inline TriangleSoup make_layer(int n, double w, double bump, Vec3 base = {}) {
  TriangleSoup s;
  s.name = "layer";
  auto h = [&](int i, int j, bool topside) {
    double x = double(i) / n, y = double(j) / n;
    double r2 = (x - 0.35) * (x - 0.35) + (y - 0.6) * (y - 0.6);
    double b = r2 < 0.04 ? bump * (0.04 - r2) / 0.04 : 0.0;  // a dome, flat elsewhere
    if (topside) return fl(5.0 + b * std::cos(7 * x));
    double r3 = (x - 0.7) * (x - 0.7) + (y - 0.3) * (y - 0.3);
    return fl(1.0 - (r3 < 0.03 ? bump * (0.03 - r3) / 0.03 : 0.0));
  };
  std::vector<std::uint32_t> B((n + 1) * (n + 1)), T((n + 1) * (n + 1));
  auto id = [&](int i, int j) { return i * (n + 1) + j; };
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      double x = base.x + fl(w * i / n), y = base.y + fl(w * j / n);
      B[id(i, j)] = add_point(s, {x, y, h(i, j, false)});
      T[id(i, j)] = add_point(s, {x, y, h(i, j, true)});
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      add_tri(s, T[id(i, j)], T[id(i + 1, j)], T[id(i + 1, j + 1)]);
      add_tri(s, T[id(i, j)], T[id(i + 1, j + 1)], T[id(i, j + 1)]);
      add_tri(s, B[id(i, j)], B[id(i + 1, j + 1)], B[id(i + 1, j)]);
      add_tri(s, B[id(i, j)], B[id(i, j + 1)], B[id(i + 1, j + 1)]);
    }
  // Boundary walk, counterclockwise seen from above.
  std::vector<std::pair<int, int>> walk;
  for (int i = 0; i < n; ++i) walk.push_back({i, 0});
  for (int j = 0; j < n; ++j) walk.push_back({n, j});
  for (int i = n; i > 0; --i) walk.push_back({i, n});
  for (int j = n; j > 0; --j) walk.push_back({0, j});
  for (std::size_t k = 0; k < walk.size(); ++k) {
    auto [pi, pj] = walk[k];
    auto [qi, qj] = walk[(k + 1) % walk.size()];
    add_tri(s, B[id(pi, pj)], B[id(qi, qj)], T[id(qi, qj)]);
    add_tri(s, B[id(pi, pj)], T[id(qi, qj)], T[id(pi, pj)]);
  }
  return s;
}

inline hulk::Box3 bbox(const TriangleSoup& s) {
  hulk::Box3 b;
  for (const auto& p : s.points) b.add(p);
  return b;
}

// CGAL's Side_of_triangle_mesh on an exact-predicates kernel: the independent oracle.
class Oracle {
 public:
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<K::Point_3>;
  explicit Oracle(const TriangleSoup& s) {
    std::vector<Mesh::Vertex_index> v;
    for (const auto& p : s.points) v.push_back(mesh_.add_vertex(K::Point_3(p.x, p.y, p.z)));
    for (const auto& t : s.triangles) {
      auto f = mesh_.add_face(v[t[0]], v[t[1]], v[t[2]]);
      if (f == Mesh::null_face()) throw std::runtime_error("oracle: non-manifold test solid");
    }
    side_ = std::make_unique<CGAL::Side_of_triangle_mesh<Mesh, K>>(mesh_);
  }
  Side operator()(Vec3 p) const {
    auto r = (*side_)(K::Point_3(p.x, p.y, p.z));
    return r == CGAL::ON_BOUNDED_SIDE ? Side::Inside : (r == CGAL::ON_BOUNDARY ? Side::OnBoundary : Side::Outside);
  }

 private:
  Mesh mesh_;
  std::unique_ptr<CGAL::Side_of_triangle_mesh<Mesh, K>> side_;
};

// Uniform points in the box grown by 10 %.
inline std::vector<Vec3> random_points(const hulk::Box3& b, std::size_t n, unsigned seed) {
  std::mt19937_64 g(seed);
  Vec3 e = b.extent();
  std::uniform_real_distribution<double> u(-0.1, 1.1);
  std::vector<Vec3> pts(n);
  for (auto& p : pts) p = {b.lo.x + u(g) * e.x, b.lo.y + u(g) * e.y, b.lo.z + u(g) * e.z};
  return pts;
}

// Points exactly on the surface (vertices, edge midpoints, interior face points with dyadic
// barycentric weights 1/4, 1/4, 1/2) and points a few ulps off it.
inline std::vector<Vec3> surface_points(const TriangleSoup& s, std::size_t n, unsigned seed, bool jitter) {
  std::mt19937_64 g(seed);
  std::vector<Vec3> pts;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& t = s.triangles[g() % s.triangles.size()];
    Vec3 a = s.points[t[0]], b = s.points[t[1]], c = s.points[t[2]];
    Vec3 p;
    switch (g() % 3) {
      case 0: p = a; break;
      case 1: p = 0.5 * (a + b); break;
      default: p = 0.5 * (0.5 * (a + b) + c); break;
    }
    if (jitter) {
      for (int k = 0; k < 3; ++k) {
        int steps = static_cast<int>(g() % 5) - 2;
        for (int q = 0; q < std::abs(steps); ++q) p[k] = std::nextafter(p[k], steps > 0 ? 1e300 : -1e300);
      }
    }
    pts.push_back(p);
  }
  return pts;
}

}  // namespace bsptest
