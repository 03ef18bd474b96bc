// The static filter of orient3d: the sign of a point against the plane through three input
// points, when Shewchuk's error bound proves it. Shared by the BSP's queries and the exact
// box-triangle test, which fall back to exact arithmetic where it leaves the sign open.
#pragma once
#include <cmath>

#include "hulk/common/geometry.hpp"

namespace hulk::detail {

// Shewchuk's static orient3d bound on a determinant expanded from rounded differences of input
// doubles, with its permanent: the determinant's sign when the bound proves it, else 0.
inline int orient3d_bound_sign(double det, double perm) {
  constexpr double eps = 0x1p-53;
  constexpr double bound = (7.0 + 56.0 * eps) * eps;
  if (!(perm > 1e-250)) return 0;  // below that, underflow could void the bound
  const double err = bound * perm;
  return det > err ? 1 : (-det > err ? -1 : 0);
}

// The plane (a, b, c) set up once for many points: its edge vectors, their 2x2 minors and those
// minors' magnitudes. The expansion along p - a has the shape Shewchuk's bound covers (each term
// a rounded difference times a difference of two rounded products, differences of input doubles
// first), so orient3d_bound_sign holds. +1: the side (b - a) x (c - a) points to.
struct PlaneSideFilter {
  Vec3 a, b, c;
  double nx = 0, ny = 0, nz = 0;  // rounded (b - a) x (c - a)
  double mx = 0, my = 0, mz = 0;  // |products| summed per component, for the permanent
  PlaneSideFilter() = default;
  PlaneSideFilter(Vec3 pa, Vec3 pb, Vec3 pc) : a(pa), b(pb), c(pc) {
    const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
    const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
    const double yz = uy * vz, zy = uz * vy, zx = uz * vx, xz = ux * vz, xy = ux * vy, yx = uy * vx;
    nx = yz - zy;
    ny = zx - xz;
    nz = xy - yx;
    mx = std::fabs(yz) + std::fabs(zy);
    my = std::fabs(zx) + std::fabs(xz);
    mz = std::fabs(xy) + std::fabs(yx);
  }
  // The sign when the bound proves it, else 0 (never a guess).
  int proven_side(Vec3 p) const {
    const double wx = p.x - a.x, wy = p.y - a.y, wz = p.z - a.z;
    const double det = wx * nx + wy * ny + wz * nz;
    const double perm = std::fabs(wx) * mx + std::fabs(wy) * my + std::fabs(wz) * mz;
    return orient3d_bound_sign(det, perm);
  }
  // The side the whole closed box lies strictly on, or 0 when that is not proven: all 8 corners
  // proven on one side (the plane's function is affine, so the box lies there too).
  int proven_side(const Box3& box) const {
    const int s = proven_side(box.lo);
    if (s == 0) return 0;
    for (int k = 1; k < 8; ++k) {
      const Vec3 corner{(k & 1) ? box.hi.x : box.lo.x, (k & 2) ? box.hi.y : box.lo.y, (k & 4) ? box.hi.z : box.lo.z};
      if (proven_side(corner) != s) return 0;
    }
    return s;
  }
};

}  // namespace hulk::detail
