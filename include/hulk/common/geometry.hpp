// Plain geometric value types shared by every module. CGAL types stay inside src/.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>

namespace hulk {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  friend bool operator==(const Vec3&, const Vec3&) = default;
};

inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Axis-aligned box; an empty box has lo > hi.
struct Box3 {
  Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
  Vec3 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()};

  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  void add(Vec3 p) {  // per component by name: no index branches in hot loops
    lo.x = std::min(lo.x, p.x);
    lo.y = std::min(lo.y, p.y);
    lo.z = std::min(lo.z, p.z);
    hi.x = std::max(hi.x, p.x);
    hi.y = std::max(hi.y, p.y);
    hi.z = std::max(hi.z, p.z);
  }
  void add(const Box3& b) {
    if (b.empty()) return;
    add(b.lo);
    add(b.hi);
  }
  // Closed-box containment: points on the faces count as inside.
  bool contains(Vec3 p) const {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
  }
  // Closed boxes meet when they share a point (faces touching count); comparisons only, exact.
  bool meets(const Box3& b) const {
    return !(hi.x < b.lo.x || lo.x > b.hi.x || hi.y < b.lo.y || lo.y > b.hi.y || hi.z < b.lo.z || lo.z > b.hi.z);
  }
  // Squared distance from p to the closed box (0 inside), rounded. On each axis at most one of
  // lo - p and p - hi is positive (lo <= hi), so the gap is the larger of them and 0: the value
  // of choosing one, without the branches (without them the report's nearest-point searches
  // took about a fifth less time on dike-0.2M).
  double distance2(Vec3 p) const {
    const double dx = std::max(std::max(lo.x - p.x, p.x - hi.x), 0.0);
    const double dy = std::max(std::max(lo.y - p.y, p.y - hi.y), 0.0);
    const double dz = std::max(std::max(lo.z - p.z, p.z - hi.z), 0.0);
    return dx * dx + dy * dy + dz * dz;
  }
  Vec3 extent() const { return hi - lo; }
  double max_extent() const {
    Vec3 e = extent();
    return std::max({e.x, e.y, e.z});
  }
  double volume() const {
    Vec3 e = extent();
    return empty() ? 0.0 : e.x * e.y * e.z;
  }
  friend bool operator==(const Box3&, const Box3&) = default;
};

using Tri = std::array<std::uint32_t, 3>;

}  // namespace hulk
