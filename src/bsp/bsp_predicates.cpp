// Predicates of the BSP module, in two kernels chosen at compile time.
//
// Exact (default, hulk-robust): implicit points (edge x plane, three planes) are never
// constructed: their side of a plane is the sign of a polynomial in the input doubles, which is
// evaluated first in floating point with a running error bound and, only when the bound does not
// decide it, again with CGAL's exact Mpzf numbers.
//
// HULK_INEXACT (hulk-fast): the same entry points in plain doubles. A point's side is the sign
// of the rounded determinant (no filter, no fallback); implicit points are rounded to doubles and
// then classified like input points. Nothing else differs, so the builds differ by rounding only.
#ifndef HULK_INEXACT
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mpzf.h>
#endif

#include <algorithm>
#include <cmath>

#include "bsp_internal.hpp"
#include "hulk/bsp/bsp.hpp"
#include "common/running_error.hpp"

#ifndef HULK_INEXACT
namespace hulk::bspi {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

// Filter stage: doubles with a running error bound (running_error.hpp).
using detail::FD;
using detail::sign_of;
inline int sign_of(const CGAL::Mpzf& x) { return static_cast<int>(x.sign()); }

template <class T>
struct V {
  T x, y, z;
};
template <class T>
[[gnu::always_inline]] inline V<T> sub(Vec3 p, Vec3 q) {
  return {T(p.x) - T(q.x), T(p.y) - T(q.y), T(p.z) - T(q.z)};
}
template <class T>
[[gnu::always_inline]] inline V<T> cross(const V<T>& u, const V<T>& v) {
  return {u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
}
template <class T>
[[gnu::always_inline]] inline T dot(const V<T>& u, const V<T>& v) {
  return u.x * v.x + u.y * v.y + u.z * v.z;
}
template <class T>
[[gnu::always_inline]] inline void plane_of(const PlaneD& p, V<T>& n, Vec3& p0) {
  if (p.axis >= 0) {
    n = {T(0.0), T(0.0), T(0.0)};
    T s(static_cast<double>(p.sgn));
    (p.axis == 0 ? n.x : p.axis == 1 ? n.y : n.z) = s;
    p0 = {p.value, p.value, p.value};
  } else {
    n = cross(sub<T>(p.b, p.a), sub<T>(p.c, p.a));
    p0 = p.a;
  }
}

inline FD negate(const FD& x) { return {-x.v, x.e}; }
inline CGAL::Mpzf negate(const CGAL::Mpzf& x) { return -x; }

// The plane's function at an input point x: n . (x - p0), or for an axis-aligned plane the one
// difference sgn (x[axis] - value) (the free planes of the top levels, and flat layers), which
// spares the products with zero components and their error terms.
template <class T>
[[gnu::always_inline]] inline T plane_value(const PlaneD& p, const V<T>& n, Vec3 p0, Vec3 x) {
  if (p.axis >= 0) {
    T d = T(x[p.axis]) - T(p.value);
    return p.sgn > 0 ? d : negate(d);
  }
  return dot(n, sub<T>(x, p0));
}

template <class T>
int edge_sign(Vec3 a, Vec3 b, const PlaneD& P, const PlaneD& Q) {
  V<T> np, nq;
  Vec3 p0, q0;
  plane_of(P, np, p0);
  plane_of(Q, nq, q0);
  T sa = plane_value(P, np, p0, a);
  int s = sign_of(sa);
  if (s == 2 || s == 0) return 2;  // s == 0 cannot happen exactly (precondition)
  T sb = plane_value(P, np, p0, b);
  T oa = plane_value(Q, nq, q0, a);
  T ob = plane_value(Q, nq, q0, b);
  // X = (sa*b - sb*a) / (sa - sb); sign(sa - sb) = sign(sa) since sa, sb have opposite signs.
  int d = sign_of(sa * ob - sb * oa);
  return d == 2 ? 2 : d * s;
}

template <class T>
int three_sign(const PlaneD& f, const PlaneD& p1, const PlaneD& p2, const PlaneD& q) {
  V<T> n1, n2, n3, nq;
  Vec3 o1, o2, o3, q0;
  plane_of(f, n1, o1);
  plane_of(p1, n2, o2);
  plane_of(p2, n3, o3);
  plane_of(q, nq, q0);
  // Solve n_i . y = d_i for y = X - q0 by Cramer's rule; sign(nq . y) is wanted.
  V<T> n23 = cross(n2, n3), n31 = cross(n3, n1), n12 = cross(n1, n2);
  int sd = sign_of(dot(n1, n23));
  if (sd == 2 || sd == 0) return 2;
  T d1 = dot(n1, sub<T>(o1, q0)), d2 = dot(n2, sub<T>(o2, q0)), d3 = dot(n3, sub<T>(o3, q0));
  // nq . n for an axis-aligned q is one component of n, signed.
  auto along_q = [&](const V<T>& n) {
    if (q.axis < 0) return dot(nq, n);
    const T& c = q.axis == 0 ? n.x : q.axis == 1 ? n.y : n.z;
    return q.sgn > 0 ? c : negate(c);
  };
  T num = d1 * along_q(n23) + d2 * along_q(n31) + d3 * along_q(n12);
  int s = sign_of(num);
  return s == 2 ? 2 : s * sd;
}


}  // namespace

int orient3d_exact(Vec3 a, Vec3 b, Vec3 c, Vec3 p) {
  return static_cast<int>(CGAL::orientation(K::Point_3(a.x, a.y, a.z), K::Point_3(b.x, b.y, b.z),
                                            K::Point_3(c.x, c.y, c.z), K::Point_3(p.x, p.y, p.z)));
}

int orient2d_axis(Vec3 a, Vec3 b, Vec3 c, int axis) {
  int i = (axis + 1) % 3, j = (axis + 2) % 3;
  auto eval = [&](auto tag) {
    using T = decltype(tag);
    T ui = T(b[i]) - T(a[i]), uj = T(b[j]) - T(a[j]);
    T vi = T(c[i]) - T(a[i]), vj = T(c[j]) - T(a[j]);
    return sign_of(ui * vj - uj * vi);
  };
  int s = eval(FD());
  return s != 2 ? s : eval(CGAL::Mpzf(0));
}

int side_of_edge_point(Vec3 a, Vec3 b, const PlaneD& p, const PlaneD& q, std::size_t& fallbacks) {
  int s = edge_sign<FD>(a, b, p, q);
  if (s != 2) return s;
  ++fallbacks;
  return edge_sign<CGAL::Mpzf>(a, b, p, q);
}

int side_of_three_point(const PlaneD& f, const PlaneD& p1, const PlaneD& p2, const PlaneD& q,
                        std::size_t& fallbacks) {
  int s = three_sign<FD>(f, p1, p2, q);
  if (s != 2) return s;
  ++fallbacks;
  return three_sign<CGAL::Mpzf>(f, p1, p2, q);
}

}  // namespace hulk::bspi

#else  // HULK_INEXACT

namespace hulk::bspi {

int orient2d_axis(Vec3 a, Vec3 b, Vec3 c, int axis) {
  int i = (axis + 1) % 3, j = (axis + 2) % 3;
  double d = (b[i] - a[i]) * (c[j] - a[j]) - (b[j] - a[j]) * (c[i] - a[i]);
  return d > 0 ? 1 : (d < 0 ? -1 : 0);
}

int side_of_edge_point(Vec3 a, Vec3 b, const PlaneD& p, const PlaneD& q, std::size_t& fallbacks) {
  return side_of_point(q, edge_plane_point(a, b, p), fallbacks);
}

int side_of_three_point(const PlaneD& f, const PlaneD& p1, const PlaneD& p2, const PlaneD& q,
                        std::size_t& fallbacks) {
  return side_of_point(q, three_plane_point(f, p1, p2, f.a), fallbacks);
}

}  // namespace hulk::bspi

#endif  // HULK_INEXACT

namespace hulk::bspi {

PlaneD triangle_plane(Vec3 a, Vec3 b, Vec3 c) {
  PlaneD p;
  p.a = a;
  p.b = b;
  p.c = c;
  for (int k = 0; k < 3; ++k) {
    if (a[k] == b[k] && a[k] == c[k]) {
      p.axis = k;
      p.value = a[k];
      p.sgn = orient2d_axis(a, b, c, k);
      break;
    }
  }
  return p;
}

int side_of_point(const PlaneD& q, Vec3 p, std::size_t& fallbacks) {
  if (q.axis >= 0) return side_of_axis_point(q, p);
  return orient3d(q.a, q.b, q.c, p, fallbacks);
}

namespace {
// Plane as n . x = d in doubles.
void plane_nd(const PlaneD& p, Vec3& n, double& d) {
  if (p.axis >= 0) {
    n = Vec3{};
    n[p.axis] = p.sgn;
    d = p.sgn * p.value;
  } else {
    n = cross(p.b - p.a, p.c - p.a);
    d = dot(n, p.a);
  }
}
}  // namespace

Vec3 edge_plane_point(Vec3 a, Vec3 b, const PlaneD& p) {
  double da, db;
  if (p.axis >= 0) {
    da = p.sgn * (a[p.axis] - p.value);
    db = p.sgn * (b[p.axis] - p.value);
  } else {
    Vec3 n = cross(p.b - p.a, p.c - p.a);
    da = dot(n, a - p.a);
    db = dot(n, b - p.a);
  }
  double u = da - db != 0 ? da / (da - db) : 0.5;
  u = std::clamp(u, 0.0, 1.0);
  return a + u * (b - a);
}

Vec3 three_plane_point(const PlaneD& f, const PlaneD& p1, const PlaneD& p2, Vec3 fallback) {
  Vec3 n[3];
  double d[3];
  plane_nd(f, n[0], d[0]);
  plane_nd(p1, n[1], d[1]);
  plane_nd(p2, n[2], d[2]);
  Vec3 c12 = cross(n[1], n[2]), c20 = cross(n[2], n[0]), c01 = cross(n[0], n[1]);
  double det = dot(n[0], c12);
  if (det != 0 && std::isfinite(det)) {
    Vec3 q = (1.0 / det) * (d[0] * c12 + d[1] * c20 + d[2] * c01);
    if (std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z)) return q;
  }
  return fallback;
}

}  // namespace hulk::bspi

namespace hulk {
const char* kernel_name() { return bspi::kExactKernel ? "exact" : "inexact"; }
}  // namespace hulk

namespace hulk::bsp_detail {
namespace {
bspi::PlaneD general(const Plane3& p) {
  bspi::PlaneD d;
  d.a = p.a;
  d.b = p.b;
  d.c = p.c;
  return d;
}
}  // namespace

int side_of_edge_plane_point(Vec3 a, Vec3 b, const Plane3& p, const Plane3& q) {
  std::size_t fb = 0;
  return bspi::side_of_edge_point(a, b, general(p), general(q), fb);
}
int side_of_three_plane_point(const Plane3& f, const Plane3& p1, const Plane3& p2,
                              const Plane3& q) {
  std::size_t fb = 0;
  return bspi::side_of_three_point(general(f), general(p1), general(p2), general(q), fb);
}
int orientation(Vec3 a, Vec3 b, Vec3 c, Vec3 p) {
  std::size_t fb = 0;
  return bspi::orient3d(a, b, c, p, fb);
}
int orientation_per_plane(Vec3 a, Vec3 b, Vec3 c, Vec3 p, std::size_t* fallbacks) {
#ifdef HULK_INEXACT
  (void)fallbacks;
  return bspi::orient3d_double(a, b, c, p);
#else
  std::size_t fb = 0;
  const int s = bspi::PointSideFilter(a, b, c).side(p, fb);
  if (fallbacks) *fallbacks += fb;
  return s;
#endif
}
}  // namespace hulk::bsp_detail
