// Floating-point evaluation with a running error bound: the filter stage of exact predicates
// (bsp_predicates.cpp, distance.cpp). A polynomial in input doubles evaluated with FD gives a
// double and a rigorous bound on its distance to the exact value; sign_of() answers only when
// the bound decides the sign, and callers fall back to exact arithmetic otherwise.
#pragma once
#include <cmath>

namespace hulk::detail {

// Every operation adds its own rounding error (2^-52 relative, twice the unit roundoff) plus a
// tiny absolute term that keeps the bound valid through underflow.
struct FD {
  double v = 0, e = 0;
  FD() = default;
  explicit FD(double d) : v(d), e(0) {}
  FD(double v_, double e_) : v(v_), e(e_) {}
};
constexpr double kFdU = 0x1p-52;
constexpr double kFdTiny = 0x1p-1000;
inline FD operator+(FD x, FD y) {
  double v = x.v + y.v;
  return {v, x.e + y.e + kFdU * std::fabs(v) + kFdTiny};
}
inline FD operator-(FD x, FD y) {
  double v = x.v - y.v;
  return {v, x.e + y.e + kFdU * std::fabs(v) + kFdTiny};
}
inline FD operator*(FD x, FD y) {
  double v = x.v * y.v;
  return {v, std::fabs(x.v) * y.e + std::fabs(y.v) * x.e + x.e * y.e + kFdU * std::fabs(v) + kFdTiny};
}
// +1 / -1, or 2 = undecided (an exact zero is always undecided). The bound itself was computed
// with rounding: inflate it slightly. NaN and infinities compare false and so are undecided.
inline int sign_of(const FD& x) {
  double e = x.e * (1.0 + 1e-10);
  if (x.v > e) return 1;
  if (-x.v > e) return -1;
  return 2;
}

}  // namespace hulk::detail
