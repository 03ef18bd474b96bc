// Scaled Jacobian of HEX8, PYRAMID5 and TET4 elements (the usual Verdict-style measures).
#include <algorithm>
#include <cmath>

#include "hulk/hexmesh/conforming.hpp"

namespace hulk {

namespace {

// Determinant of the unit vectors a-p, b-p, c-p (0 when one of them has zero length).
double unit_det(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 u = a - p, v = b - p, w = c - p;
  const double l = std::sqrt(dot(u, u) * dot(v, v) * dot(w, w));
  return l > 0 ? dot(u, cross(v, w)) / l : 0.0;
}

}  // namespace

double scaled_jacobian(ElementType type, std::span<const Vec3> x) {
  double q = 1e300;
  switch (type) {
    case ElementType::Hex8: {
      // At each corner: its three edge neighbours in right-handed order.
      static constexpr int nb[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
                                       {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
      for (int k = 0; k < 8; ++k) q = std::min(q, unit_det(x[k], x[nb[k][0]], x[nb[k][1]], x[nb[k][2]]));
      return q;
    }
    case ElementType::Pyramid5:
      // Base corners with their two base neighbours and the apex.
      for (int k = 0; k < 4; ++k) q = std::min(q, unit_det(x[k], x[(k + 1) % 4], x[(k + 3) % 4], x[4]));
      return std::min(1.0, q * std::sqrt(2.0));
    case ElementType::Tet4: {
      static constexpr int nb[4][3] = {{1, 2, 3}, {2, 0, 3}, {0, 1, 3}, {1, 0, 2}};
      for (int k = 0; k < 4; ++k) q = std::min(q, unit_det(x[k], x[nb[k][0]], x[nb[k][1]], x[nb[k][2]]));
      return std::min(1.0, q * std::sqrt(2.0));
    }
  }
  return q;
}

}  // namespace hulk
