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
    return CGAL::coplanar_orientation(p, q, r, s) == CGAL::POSITIVE;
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
    const auto o3 = orientation(p, s, t, q), o4 = orientation(p, s, t, r);
    if (o3 == o4 && o3 != CGAL::COPLANAR) return false;
    return CGAL::do_intersect(K::Segment_3(q, r), K::Triangle_3(p, s, t)) ||
           CGAL::do_intersect(K::Segment_3(s, t), K::Triangle_3(p, q, r));
  }
  return CGAL::do_intersect(K::Triangle_3(a.p[0], a.p[1], a.p[2]),
                            K::Triangle_3(b.p[0], b.p[1], b.p[2]));
}

}  // namespace hulk::detail
