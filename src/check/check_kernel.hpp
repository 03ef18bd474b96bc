// Exact triangle-pair predicates of the check module (Epick: filtered exact predicates on the
// input doubles). Internal to src/check_*.cpp.
#pragma once
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <array>
#include <cstdint>

#include "hulk/common/geometry.hpp"

namespace hulk::detail {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P3 = K::Point_3;

inline P3 to_p3(const Vec3& v) { return P3(v.x, v.y, v.z); }

// CGAL::orientation, with the exact zero of four points in one axis-parallel plane decided first:
// box sides and flat layers make many of them, and each costs CGAL an exact evaluation.
inline CGAL::Orientation orientation(const P3& p, const P3& q, const P3& r, const P3& s) {
  for (int d = 0; d < 3; ++d)
    if (p[d] == q[d] && p[d] == r[d] && p[d] == s[d]) return CGAL::COPLANAR;
  return CGAL::orientation(p, q, r, s);
}

// CGAL::coplanar_orientation (p, q, r not collinear; all four coplanar) by two 2D orientations
// in a projection along an axis where p, q, r stay a triangle: restricted to the plane that
// projection is an affine bijection, so "r and s on the same side of pq" is kept, and the 2D
// predicate has CGAL's static filter (the 3D one goes to interval arithmetic every time, which
// made it the largest cost of the self-intersection pass on flat faults and box sides).
inline CGAL::Orientation coplanar_orientation(const P3& p, const P3& q, const P3& r, const P3& s) {
  using P2 = K::Point_2;
  for (int d = 0; d < 3; ++d) {
    const int i = (d + 1) % 3, j = (d + 2) % 3;
    const P2 p2(p[i], p[j]), q2(q[i], q[j]);
    const CGAL::Orientation o_r = CGAL::orientation(p2, q2, P2(r[i], r[j]));
    if (o_r == CGAL::COLLINEAR) continue;
    const CGAL::Orientation o_s = CGAL::orientation(p2, q2, P2(s[i], s[j]));
    if (o_s == CGAL::COLLINEAR) return CGAL::COLLINEAR;
    return o_s == o_r ? CGAL::POSITIVE : CGAL::NEGATIVE;
  }
  return CGAL::coplanar_orientation(p, q, r, s);  // p, q, r collinear: outside the precondition
}

// A non-degenerate triangle with the identities of its corners (equal id <=> equal point).
struct IdTri {
  std::array<P3, 3> p;
  std::array<std::uint32_t, 3> id;
};

// Number of shared corners; ia[n], ib[n] give the matching corner positions.
inline int shared_corners(const IdTri& a, const IdTri& b, int ia[3], int ib[3]) {
  int n = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a.id[i] == b.id[j]) {
        ia[n] = i;
        ib[n] = j;
        ++n;
      }
  return n;
}

// Two non-degenerate coplanar triangles pqr and pst that share only p: do they meet beyond p?
// Near p they are their angles at p (each below 180 degrees), so they do exactly when a ray of
// one angle (towards q, r, s or t) lies in the other closed angle. Decided by 2D orientations in
// a projection along an axis that keeps the plane's triangles triangles (an affine bijection of
// the plane), with CGAL's static filter; CGAL's coplanar segment-triangle tests go to interval
// arithmetic every time, the largest cost of the self-intersection pass on flat faults.
inline bool coplanar_meet_beyond_vertex(const P3& p, const P3& q, const P3& r, const P3& s, const P3& t) {
  using P2 = K::Point_2;
  for (int d = 0; d < 3; ++d) {
    const int i = (d + 1) % 3, j = (d + 2) % 3;
    const P2 P(p[i], p[j]), Q(q[i], q[j]), R(r[i], r[j]), S(s[i], s[j]), T(t[i], t[j]);
    const int sa = CGAL::orientation(P, Q, R);
    if (sa == 0) continue;
    const int sb = CGAL::orientation(P, S, T);  // non-zero: b is a triangle of the same plane
    auto in_angle = [&](const P2& u, const P2& v, int sg, const P2& x) {
      return sg * CGAL::orientation(P, u, x) >= 0 && sg * CGAL::orientation(P, x, v) >= 0;
    };
    return in_angle(Q, R, sa, S) || in_angle(Q, R, sa, T) || in_angle(S, T, sb, Q) || in_angle(S, T, sb, R);
  }
  return CGAL::do_intersect(K::Segment_3(q, r), K::Triangle_3(p, s, t)) ||
         CGAL::do_intersect(K::Segment_3(s, t), K::Triangle_3(p, q, r));
}

// CGAL::do_intersect of two non-degenerate closed triangles, with the coplanar case decided in
// 2D (static filters, as above): coplanar triangles meet unless an edge line of one has the
// other strictly outside (the separating-axis theorem for convex polygons). The plane side of
// b's corners is computed once here and again inside CGAL for non-coplanar pairs.
inline bool triangles_meet(const std::array<P3, 3>& a, const std::array<P3, 3>& b) {
  const auto o0 = orientation(a[0], a[1], a[2], b[0]), o1 = orientation(a[0], a[1], a[2], b[1]),
             o2 = orientation(a[0], a[1], a[2], b[2]);
  if (o0 == o1 && o1 == o2 && o0 != CGAL::COPLANAR) return false;  // b strictly on one side
  if (o0 == CGAL::COPLANAR && o1 == CGAL::COPLANAR && o2 == CGAL::COPLANAR) {
    using P2 = K::Point_2;
    for (int d = 0; d < 3; ++d) {
      const int i = (d + 1) % 3, j = (d + 2) % 3;
      std::array<P2, 3> A, B;
      for (int k = 0; k < 3; ++k) {
        A[k] = P2(a[k][i], a[k][j]);
        B[k] = P2(b[k][i], b[k][j]);
      }
      const CGAL::Orientation sa = CGAL::orientation(A[0], A[1], A[2]);
      if (sa == CGAL::COLLINEAR) continue;
      if (sa == CGAL::CLOCKWISE) std::swap(A[1], A[2]);
      if (CGAL::orientation(B[0], B[1], B[2]) == CGAL::CLOCKWISE) std::swap(B[1], B[2]);
      auto outside = [](const std::array<P2, 3>& x, const std::array<P2, 3>& y) {
        for (int e = 0; e < 3; ++e) {
          bool all = true;
          for (int k = 0; k < 3 && all; ++k) all = CGAL::orientation(x[e], x[(e + 1) % 3], y[k]) == CGAL::RIGHT_TURN;
          if (all) return true;
        }
        return false;
      };
      return !outside(A, B) && !outside(B, A);
    }
  }
  return CGAL::do_intersect(K::Triangle_3(a[0], a[1], a[2]), K::Triangle_3(b[0], b[1], b[2]));
}

// True when two non-degenerate triangles meet in more than the corners and edge they share
// (sharing all three corners counts as no intersection: duplicates are reported apart).
inline bool intersect_beyond_shared(const IdTri& a, const IdTri& b) {
  int ia[3], ib[3];
  const int n = shared_corners(a, b, ia, ib);
  if (n == 3) return false;
  if (n == 2) {
    // Sharing edge pq, the rest is r (in a) and s (in b): they overlap only when coplanar with
    // r and s on the same side of pq.
    const P3& p = a.p[ia[0]];
    const P3& q = a.p[ia[1]];
    const P3& r = a.p[3 - ia[0] - ia[1]];
    const P3& s = b.p[3 - ib[0] - ib[1]];
    if (orientation(p, q, r, s) != CGAL::COPLANAR) return false;
    return coplanar_orientation(p, q, r, s) == CGAL::POSITIVE;
  }
  if (n == 1) {
    // Sharing vertex p: the convex set a∩b reaches beyond p exactly when the edge of a opposite
    // p meets b, or the edge of b opposite p meets a.
    const P3& p = a.p[ia[0]];
    const P3& q = a.p[(ia[0] + 1) % 3];
    const P3& r = a.p[(ia[0] + 2) % 3];
    const P3& s = b.p[(ib[0] + 1) % 3];
    const P3& t = b.p[(ib[0] + 2) % 3];
    const auto o1 = orientation(p, q, r, s), o2 = orientation(p, q, r, t);
    if (o1 == o2 && o1 != CGAL::COPLANAR) return false;  // b touches a's plane only at p
    if (o1 == CGAL::COPLANAR && o2 == CGAL::COPLANAR) return coplanar_meet_beyond_vertex(p, q, r, s, t);
    const auto o3 = orientation(p, s, t, q), o4 = orientation(p, s, t, r);
    if (o3 == o4 && o3 != CGAL::COPLANAR) return false;
    return CGAL::do_intersect(K::Segment_3(q, r), K::Triangle_3(p, s, t)) ||
           CGAL::do_intersect(K::Segment_3(s, t), K::Triangle_3(p, q, r));
  }
  return triangles_meet(a.p, b.p);
}

}  // namespace hulk::detail
