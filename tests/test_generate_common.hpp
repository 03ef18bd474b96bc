// Checks shared by the generator tests: CGAL closedness, orientation, self-intersection and
// volume, exact rational volumes, shared interfaces, tiling by Side_of_triangle_mesh.
#pragma once
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/Gmpq.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <random>
#include <set>

#include "hulk/generate/generate.hpp"

namespace PMP = CGAL::Polygon_mesh_processing;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using Q = CGAL::Gmpq;  // exact rationals

namespace gentest {

inline Mesh to_mesh(const hulk::TriangleSoup& soup) {
  Mesh m;
  std::vector<Mesh::Vertex_index> v;
  for (const auto& p : soup.points) v.push_back(m.add_vertex(K::Point_3(p.x, p.y, p.z)));
  for (const auto& t : soup.triangles) {
    auto f = m.add_face(v[t[0]], v[t[1]], v[t[2]]);
    REQUIRE(f != Mesh::null_face());  // add_face refuses non-manifold / inconsistent input
  }
  return m;
}

// Exact divergence-theorem volume over the soup's doubles, independent of the generator's
// integer arithmetic.
inline Q exact_volume(const hulk::TriangleSoup& soup) {
  Q sum = 0;
  for (const auto& t : soup.triangles) {
    Q a[3], b[3], c[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = soup.points[t[0]][k];
      b[k] = soup.points[t[1]][k];
      c[k] = soup.points[t[2]][k];
    }
    sum += a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return sum / 6;
}

// True when d is the double nearest to q (ties either way).
inline bool nearest_double(double d, const Q& q) {
  Q err = CGAL::abs(Q(d) - q);
  return err <= CGAL::abs(Q(std::nextafter(d, HUGE_VAL)) - q) &&
         err <= CGAL::abs(Q(std::nextafter(d, -HUGE_VAL)) - q);
}

// Every check on one closed part that CGAL can make.
// PMP::volume sums tetrahedra in double: 1e-12 relative holds for the small models; large ones
// (100k+ triangles) accumulate more rounding, the exact rational check stays exact.
inline void check_part(const hulk::GeneratedPart& part, double stored_volume, const hulk::Box3& box,
                double pmp_tolerance) {
  INFO(part.file);
  const auto& soup = part.soup;
  for (const auto& p : soup.points)
    for (int c = 0; c < 3; ++c) REQUIRE(static_cast<double>(static_cast<float>(p[c])) == p[c]);
  for (const auto& p : soup.points) REQUIRE(box.contains(p));
  Mesh m = to_mesh(soup);
  REQUIRE(CGAL::is_closed(m));
  REQUIRE(CGAL::is_triangle_mesh(m));
  REQUIRE(PMP::is_outward_oriented(m));
  REQUIRE_FALSE(PMP::does_self_intersect(m));
  for (auto f : faces(m)) REQUIRE_FALSE(PMP::is_degenerate_triangle_face(f, m));
  double v = PMP::volume(m);
  REQUIRE(v > 0);
  REQUIRE(std::abs(v - stored_volume) <= pmp_tolerance * std::abs(stored_volume));
  REQUIRE(nearest_double(stored_volume, exact_volume(soup)));
}

inline void check_model(const hulk::GeneratedModel& model, double pmp_tolerance = 1e-12) {
  for (const auto& s : model.solids) {
    REQUIRE(s.parts.size() == s.part_volumes.size());
    Q total = 0;
    for (std::size_t i = 0; i < s.parts.size(); ++i) {
      check_part(s.parts[i], s.part_volumes[i], model.box, pmp_tolerance);
      total += exact_volume(s.parts[i].soup);
    }
    REQUIRE(nearest_double(s.volume, total));
  }
}

inline Q box_volume(const hulk::Box3& b) {
  return (Q(b.hi.x) - b.lo.x) * (Q(b.hi.y) - b.lo.y) * (Q(b.hi.z) - b.lo.z);
}

using Key = std::array<double, 9>;
// A triangle as its sorted corner coordinates (orientation-free).
inline Key key_of(const hulk::TriangleSoup& s, std::size_t t) {
  std::array<std::array<double, 3>, 3> c;
  for (int k = 0; k < 3; ++k) c[k] = {s.corner(t, k).x, s.corner(t, k).y, s.corner(t, k).z};
  std::sort(c.begin(), c.end());
  Key k;
  for (int i = 0; i < 9; ++i) k[i] = c[i / 3][i % 3];
  return k;
}
inline double normal_z(const hulk::TriangleSoup& s, std::size_t t) {
  return hulk::cross(s.corner(t, 1) - s.corner(t, 0), s.corner(t, 2) - s.corner(t, 0)).z;
}

// Layer k's upward faces (its roof) and layer k+1's downward faces (its floor) must be the same
// triangles: neighbours share the interface exactly. Box walls are vertical (normal z exactly 0);
// faces on the faulted model's fault plane x = 2000 + (z + 1000) / 2 are left out.
inline bool on_fault(const hulk::TriangleSoup& s, std::size_t t) {
  for (int k = 0; k < 3; ++k) {
    auto p = s.corner(t, k);
    if (p.x != 2000 + 0.5 * (p.z + 1000)) return false;
  }
  return true;
}
inline void check_shared_interface(const hulk::TriangleSoup& below, const hulk::TriangleSoup& above) {
  std::set<Key> roof, floor;
  for (std::size_t t = 0; t < below.size(); ++t)
    if (normal_z(below, t) > 0 && !on_fault(below, t)) roof.insert(key_of(below, t));
  for (std::size_t t = 0; t < above.size(); ++t)
    if (normal_z(above, t) < 0 && !on_fault(above, t)) floor.insert(key_of(above, t));
  REQUIRE(!roof.empty());
  REQUIRE(roof == floor);
}

// Random points in the box fall in exactly one part of all the solids (tiling), checked with
// CGAL's Side_of_triangle_mesh.
inline void check_tiling(const hulk::GeneratedModel& model, int samples) {
  std::vector<Mesh> meshes;
  for (const auto& s : model.solids)
    for (const auto& p : s.parts) meshes.push_back(to_mesh(p.soup));
  std::vector<std::unique_ptr<CGAL::Side_of_triangle_mesh<Mesh, K>>> sides;
  for (auto& m : meshes) sides.push_back(std::make_unique<CGAL::Side_of_triangle_mesh<Mesh, K>>(m));
  std::mt19937_64 rng(7);
  const auto& b = model.box;
  std::uniform_real_distribution<double> ux(b.lo.x, b.hi.x), uy(b.lo.y, b.hi.y), uz(b.lo.z, b.hi.z);
  for (int i = 0; i < samples; ++i) {
    K::Point_3 q(ux(rng), uy(rng), uz(rng));
    int inside = 0, boundary = 0;
    for (auto& side : sides) {
      auto r = (*side)(q);
      inside += r == CGAL::ON_BOUNDED_SIDE;
      boundary += r == CGAL::ON_BOUNDARY;
    }
    INFO(q);
    REQUIRE(boundary == 0);
    REQUIRE(inside == 1);
  }
}

}  // namespace gentest
