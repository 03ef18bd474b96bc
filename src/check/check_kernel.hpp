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
  return CGAL::do_intersect(K::Triangle_3(a.p[0], a.p[1], a.p[2]),
                            K::Triangle_3(b.p[0], b.p[1], b.p[2]));
}

}  // namespace hulk::detail
