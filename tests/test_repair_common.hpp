// Test models and defect makers shared by tests/test_repair*.cpp (plain C++, no CGAL).
#pragma once
#include <algorithm>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "hulk/generate/generate.hpp"
#include "hulk/surface_io/stl.hpp"

namespace repair_test {

using namespace hulk;

// The dike body of the generator: closed, outward, float32-exact, curved everywhere.
inline TriangleSoup dike(int resolution = 16) {
  GeneratedModel m = make_dike(resolution);
  TriangleSoup s = m.solids.at(0).parts.at(0).soup;
  s.name = "dike";
  return s;
}

// Axis-aligned box [lo, lo + size]^3 with every face an n x n grid of split squares; outward
// unless `inward`. Integer coordinates (float-exact); many exactly coplanar/collinear points.
inline TriangleSoup grid_cube(int n, double size, Vec3 lo = {0, 0, 0}, bool inward = false) {
  TriangleSoup s;
  s.name = "cube";
  std::map<std::array<double, 3>, std::uint32_t> ids;
  auto id = [&](Vec3 p) {
    auto [it, fresh] = ids.emplace(std::array<double, 3>{p.x, p.y, p.z}, 0);
    if (fresh) {
      it->second = static_cast<std::uint32_t>(s.points.size());
      s.points.push_back(p);
    }
    return it->second;
  };
  const double h = size / n;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto P = [&](int a, int b) {
            Vec3 p = lo;
            p[axis] += side * size;
            p[u] += a * h;
            p[v] += b * h;
            return id(p);
          };
          std::uint32_t q00 = P(i, j), q10 = P(i + 1, j), q11 = P(i + 1, j + 1), q01 = P(i, j + 1);
          // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis.
          bool out = (side == 1) != inward;
          if (out) {
            s.triangles.push_back({q00, q10, q11});
            s.triangles.push_back({q00, q11, q01});
          } else {
            s.triangles.push_back({q00, q11, q10});
            s.triangles.push_back({q00, q01, q11});
          }
        }
    }
  s.patch.assign(s.triangles.size(), 0);
  s.patch_names = {"cube"};
  return s;
}

inline void flip(TriangleSoup& s, std::size_t t) { std::swap(s.triangles[t][1], s.triangles[t][2]); }

inline void flip_all(TriangleSoup& s) {
  for (std::size_t t = 0; t < s.size(); ++t) flip(s, t);
}

inline void remove_triangles(TriangleSoup& s, std::vector<std::size_t> which) {
  std::sort(which.rbegin(), which.rend());
  for (auto t : which) {
    s.triangles.erase(s.triangles.begin() + static_cast<std::ptrdiff_t>(t));
    if (s.patch.size() > t) s.patch.erase(s.patch.begin() + static_cast<std::ptrdiff_t>(t));
  }
}

inline void add_triangle(TriangleSoup& s, Tri t) {
  s.triangles.push_back(t);
  if (!s.patch.empty()) s.patch.push_back(0);
}

// One own copy of every corner, moved by up to `rel * size` per coordinate (an unwelded export
// with noise).
inline TriangleSoup unweld_perturbed(const TriangleSoup& s, double rel, unsigned seed) {
  std::mt19937_64 rng(seed);
  const double amp = rel * s.bbox().max_extent();
  std::uniform_real_distribution<double> d(-amp, amp);
  TriangleSoup o;
  o.name = s.name;
  for (const Tri& t : s.triangles) {
    Tri n;
    for (int k = 0; k < 3; ++k) {
      Vec3 p = s.points[t[k]];
      p = {p.x + d(rng), p.y + d(rng), p.z + d(rng)};
      n[k] = static_cast<std::uint32_t>(o.points.size());
      o.points.push_back(p);
    }
    o.triangles.push_back(n);
  }
  return o;
}

inline std::vector<std::size_t> random_subset(std::size_t n, std::size_t k, unsigned seed) {
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  std::mt19937 rng(seed);
  std::shuffle(all.begin(), all.end(), rng);
  all.resize(k);
  std::sort(all.begin(), all.end());
  return all;
}

// Triangles no two of which share a vertex (so each removed one leaves its own 3-edge hole).
inline std::vector<std::size_t> scattered_triangles(const TriangleSoup& s, std::size_t k, unsigned seed) {
  std::vector<std::uint8_t> used(s.points.size(), 0);
  std::vector<std::size_t> out;
  for (std::size_t t : random_subset(s.size(), s.size(), seed)) {
    const Tri& x = s.triangles[t];
    // Keep the neighbourhoods apart too: no vertex of a neighbour's removed triangle.
    if (used[x[0]] || used[x[1]] || used[x[2]]) continue;
    for (const Tri& y : s.triangles)
      if (std::find(y.begin(), y.end(), x[0]) != y.end() || std::find(y.begin(), y.end(), x[1]) != y.end() ||
          std::find(y.begin(), y.end(), x[2]) != y.end())
        for (auto v : y) used[v] = 1;
    out.push_back(t);
    if (out.size() == k) break;
  }
  std::sort(out.begin(), out.end());
  return out;
}

inline std::filesystem::path scratch(const std::string& sub) {
  std::filesystem::path d = std::filesystem::path(HULK_BINARY_DIR) / "test_repair" / sub;
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace repair_test
