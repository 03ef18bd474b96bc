// Needle slivers (opt-in): a triangle whose shortest edge is below ratio x its longest edge has
// that edge collapsed onto its endpoint that comes first in the input (no new coordinates),
// only where the collapse keeps the surface a closed 2-manifold and turns no triangle over.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>

#include "repair_internal.hpp"

namespace hulk::repair_detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
K::Point_3 p3(const Vec3& v) { return {v.x, v.y, v.z}; }

double len2(const Vec3& a, const Vec3& b) {
  Vec3 d = a - b;
  return dot(d, d);
}

struct Fans {
  std::vector<std::vector<std::uint32_t>> of;  // vertex -> live triangles using it
  explicit Fans(const Work& w) : of(w.points.size()) {
    for (std::uint32_t t = 0; t < w.tris.size(); ++t)
      for (auto v : w.tris[t]) of[v].push_back(t);
  }
};

// Neighbour vertices of v, each with the number of v's triangles that hold it.
std::vector<std::pair<std::uint32_t, int>> ring(const Work& w, const Fans& f, std::uint32_t v) {
  std::vector<std::pair<std::uint32_t, int>> r;
  for (auto t : f.of[v])
    for (auto x : w.tris[t])
      if (x != v) {
        auto it = std::find_if(r.begin(), r.end(), [&](auto& p) { return p.first == x; });
        if (it == r.end()) r.push_back({x, 1});
        else ++it->second;
      }
  return r;
}

// Every edge at v is used by exactly two triangles (v is inside a closed manifold fan).
bool closed_fan(const std::vector<std::pair<std::uint32_t, int>>& r) {
  return std::all_of(r.begin(), r.end(), [](auto& p) { return p.second == 2; });
}

}  // namespace

void collapse_needles(Work& w, double ratio, RepairReport& r) {
  // Candidates: (squared short edge, triangle), shortest first.
  std::vector<std::pair<double, std::uint32_t>> cand;
  for (std::uint32_t t = 0; t < w.tris.size(); ++t) {
    const Tri& x = w.tris[t];
    double l[3];
    for (int k = 0; k < 3; ++k) l[k] = len2(w.points[x[k]], w.points[x[(k + 1) % 3]]);
    const double lo = std::min({l[0], l[1], l[2]}), hi = std::max({l[0], l[1], l[2]});
    if (lo < ratio * ratio * hi) cand.push_back({lo, t});
  }
  if (cand.empty()) return;
  std::sort(cand.begin(), cand.end());
  Fans fans(w);
  std::vector<std::uint8_t> dead(w.tris.size(), 0);
  for (auto [l2, t] : cand) {
    if (dead[t]) continue;
    const Tri x = w.tris[t];
    int k = 0;  // the shortest edge (x[k], x[k+1]) as it is now
    double best = std::numeric_limits<double>::infinity();
    for (int e = 0; e < 3; ++e) {
      double d = len2(w.points[x[e]], w.points[x[(e + 1) % 3]]);
      if (d < best) best = d, k = e;
    }
    std::uint32_t u = x[k], v = x[(k + 1) % 3];
    if (u > v) std::swap(u, v);  // v goes, u (first in the input) stays
    auto ru = ring(w, fans, u), rv = ring(w, fans, v);
    if (!closed_fan(ru) || !closed_fan(rv)) continue;
    // The two triangles on edge uv and their far vertices.
    std::vector<std::uint32_t> on_edge, far;
    for (auto s : fans.of[v])
      if (std::find(w.tris[s].begin(), w.tris[s].end(), u) != w.tris[s].end()) {
        on_edge.push_back(s);
        far.push_back(w.tris[s][0] + w.tris[s][1] + w.tris[s][2] - u - v);
      }
    if (on_edge.size() != 2 || far[0] == far[1]) continue;
    // Link condition: u and v have no common neighbour besides the two far vertices.
    std::size_t common = 0;
    for (auto& [a, n] : ru)
      if (std::any_of(rv.begin(), rv.end(), [&](auto& p) { return p.first == a; })) ++common;
    if (common != 2) continue;
    // No triangle of v's fan may degenerate or turn over when v moves to u.
    bool ok = true;
    for (auto s : fans.of[v]) {
      if (s == on_edge[0] || s == on_edge[1]) continue;
      Tri y = w.tris[s];
      const Vec3 n0 = cross(w.points[y[1]] - w.points[y[0]], w.points[y[2]] - w.points[y[0]]);
      for (auto& c : y)
        if (c == v) c = u;
      if (CGAL::collinear(p3(w.points[y[0]]), p3(w.points[y[1]]), p3(w.points[y[2]]))) ok = false;
      const Vec3 n1 = cross(w.points[y[1]] - w.points[y[0]], w.points[y[2]] - w.points[y[0]]);
      if (!(dot(n0, n1) > 0)) ok = false;
      if (!ok) break;
    }
    if (!ok) continue;
    // Collapse.
    for (auto s : on_edge) {
      dead[s] = 1;
      for (auto c : w.tris[s]) {
        auto& f = fans.of[c];
        f.erase(std::remove(f.begin(), f.end(), s), f.end());
      }
    }
    for (auto s : fans.of[v]) {
      for (auto& c : w.tris[s])
        if (c == v) c = u;
      fans.of[u].push_back(s);
    }
    fans.of[v].clear();
    ++r.needles_collapsed;
    r.max_needle_move = std::max(r.max_needle_move, std::sqrt(len2(w.points[u], w.points[v])));
  }
  std::vector<std::uint8_t> keep(w.tris.size());
  for (std::size_t t = 0; t < keep.size(); ++t) keep[t] = !dead[t];
  w.keep_only(keep);
}

}  // namespace hulk::repair_detail
