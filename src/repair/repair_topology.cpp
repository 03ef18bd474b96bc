// Repair steps 1-3 on the indexed soup: welding, degenerate/duplicate triangles, consistent
// orientation, boundary loops and zero-area slits. Only Epick predicates (exact, light).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>
#include <unordered_map>

#include "common/disjoint_sets.hpp"
#include "hulk/soup/nesting.hpp"
#include "hulk/soup/volume.hpp"
#include "repair_internal.hpp"

namespace hulk::repair_detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
K::Point_3 p3(const Vec3& v) { return {v.x, v.y, v.z}; }


void remap(Work& w, const std::vector<std::uint32_t>& to) {
  for (Tri& t : w.tris)
    for (auto& v : t) v = to[v];
}

struct CellHash {
  std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
    std::uint64_t h = 1469598103934665603ull;
    for (auto x : c) h = (h ^ static_cast<std::uint64_t>(x)) * 1099511628211ull;
    return h;
  }
};

}  // namespace

void Work::keep_only(const std::vector<std::uint8_t>& keep) {
  std::size_t o = 0;
  for (std::size_t t = 0; t < tris.size(); ++t) {
    if (!keep[t]) continue;
    tris[o] = tris[t];
    if (has_patch()) patch[o] = patch[t];
    ++o;
  }
  tris.resize(o);
  if (has_patch()) patch.resize(o);
}

void Work::compact() {
  std::vector<std::uint32_t> to(points.size(), 0xffffffffu);
  for (const Tri& t : tris)
    for (auto v : t) to[v] = 0;
  std::uint32_t n = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (to[i] == 0) {
      points[n] = points[i];
      to[i] = n++;
    }
  points.resize(n);
  remap(*this, to);
}

void weld_exact(Work& w, RepairReport& r) {
  // Every point maps to the first exactly equal one; the others stay unused until compact().
  const WeldMap weld = hulk::weld_exact(w.points);
  r.exact_welded = weld.merged();
  if (!r.exact_welded) return;
  std::vector<std::uint32_t> first(weld.points.size(), 0xffffffffu), to(w.points.size());
  for (std::uint32_t i = 0; i < w.points.size(); ++i) {
    std::uint32_t& f = first[weld.canon[i]];
    if (f == 0xffffffffu) f = i;
    to[i] = f;
  }
  remap(w, to);
}

double shortest_edge(const std::vector<Vec3>& points, const std::vector<Tri>& tris) {
  double best = std::numeric_limits<double>::infinity();
  for (const Tri& t : tris)
    for (int k = 0; k < 3; ++k) {
      std::uint32_t u = t[k], v = t[(k + 1) % 3];
      if (u == v) continue;
      Vec3 d = points[u] - points[v];
      double l = std::sqrt(dot(d, d));
      if (l > 0) best = std::min(best, l);
    }
  return std::isfinite(best) ? best : 0.0;
}

void weld_tolerance(Work& w, double tol, RepairReport& r) {
  // Bucket points in cubes of side tol; a pair within tol lies in neighbouring cubes.
  std::vector<std::uint8_t> used(w.points.size(), 0);
  for (const Tri& t : w.tris)
    for (auto v : t) used[v] = 1;
  std::unordered_map<std::array<std::int64_t, 3>, std::vector<std::uint32_t>, CellHash> grid;
  auto cell = [&](const Vec3& p) {
    return std::array<std::int64_t, 3>{static_cast<std::int64_t>(std::floor(p.x / tol)),
                                       static_cast<std::int64_t>(std::floor(p.y / tol)),
                                       static_cast<std::int64_t>(std::floor(p.z / tol))};
  };
  for (std::uint32_t i = 0; i < w.points.size(); ++i)
    if (used[i]) grid[cell(w.points[i])].push_back(i);
  DisjointSets dsu(w.points.size());
  const double tol2 = tol * tol;
  for (std::uint32_t i = 0; i < w.points.size(); ++i) {
    if (!used[i]) continue;
    auto c = cell(w.points[i]);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (std::uint32_t j : it->second) {
            if (j >= i) continue;
            Vec3 d = w.points[i] - w.points[j];
            if (dot(d, d) <= tol2) dsu.unite(i, j);
          }
        }
  }
  std::vector<std::uint32_t> to(w.points.size());
  for (std::uint32_t i = 0; i < w.points.size(); ++i) {
    to[i] = dsu.find(i);
    if (to[i] != i && used[i]) {
      ++r.tol_welded;
      Vec3 d = w.points[i] - w.points[to[i]];
      r.max_weld_move = std::max(r.max_weld_move, std::sqrt(dot(d, d)));
    }
  }
  if (r.tol_welded) remap(w, to);
}

void drop_degenerate_and_duplicates(Work& w, RepairReport& r) {
  std::vector<std::uint8_t> keep(w.tris.size(), 1);
  std::vector<std::uint8_t> dropped(w.tris.size(), 0);
  for (std::uint32_t t = 0; t < w.tris.size(); ++t) {
    const Tri& x = w.tris[t];
    if (x[0] == x[1] || x[1] == x[2] || x[0] == x[2]) {
      dropped[t] = 1;
      ++r.degenerate_dropped;
    } else if (CGAL::collinear(p3(w.points[x[0]]), p3(w.points[x[1]]), p3(w.points[x[2]]))) {
      dropped[t] = 1;
      ++r.collinear_dropped;
    }
  }
  const std::vector<std::uint8_t> later = soup::later_duplicates(w.tris, dropped);
  for (std::size_t t = 0; t < w.tris.size(); ++t) {
    keep[t] = !dropped[t] && !later[t];
    r.duplicates_dropped += later[t];
  }
  w.keep_only(keep);
}

void orient_consistently(Work& w, RepairReport& r) {
  const std::size_t nt = w.tris.size();
  auto uses = edge_uses(w);
  // Adjacency across manifold edges (at most one per triangle edge): neighbour, and whether it
  // must flip relative to me.
  constexpr std::uint32_t none = 0xffffffffu;
  struct Adj {
    std::uint32_t n[3] = {none, none, none};
    bool same[3] = {false, false, false};
    void add(std::uint32_t t, bool s) {
      for (int k = 0; k < 3; ++k)
        if (n[k] == none) {
          n[k] = t;
          same[k] = s;
          return;
        }
    }
  };
  std::vector<Adj> adj(nt);
  soup::for_each_edge(uses, [&](std::size_t i, std::size_t j) {
    if (j - i == 2 && uses[i].t != uses[i + 1].t) {
      bool same = uses[i].forward == uses[i + 1].forward;
      adj[uses[i].t].add(uses[i + 1].t, same);
      adj[uses[i + 1].t].add(uses[i].t, same);
    }
  });
  std::vector<std::int8_t> flip(nt, -1);
  std::vector<std::uint32_t> comp, queue;
  for (std::uint32_t s = 0; s < nt; ++s) {
    if (flip[s] >= 0) continue;
    comp.clear();
    queue.assign(1, s);
    flip[s] = 0;
    bool conflict = false;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      std::uint32_t t = queue[q];
      comp.push_back(t);
      for (int k = 0; k < 3 && adj[t].n[k] != none; ++k) {
        const std::uint32_t n = adj[t].n[k];
        const bool same = adj[t].same[k];
        std::int8_t want = static_cast<std::int8_t>(flip[t] ^ (same ? 1 : 0));
        if (flip[n] < 0) {
          flip[n] = want;
          queue.push_back(n);
        } else if (flip[n] != want) {
          conflict = true;
        }
      }
    }
    if (conflict) ++r.non_orientable;
    std::size_t flips = 0;
    for (auto t : comp) flips += flip[t];
    bool invert = 2 * flips > comp.size();  // keep the majority's orientation
    for (auto t : comp) {
      if (flip[t] != (invert ? 0 : 1)) continue;
      std::swap(w.tris[t][1], w.tris[t][2]);
      ++r.triangles_flipped;
    }
  }
}

std::vector<Loop> boundary_loops(const Work& w) {
  auto uses = edge_uses(w);
  struct Half {
    std::uint32_t from, to, owner, third;
  };
  std::vector<Half> half;
  soup::for_each_edge(uses, [&](std::size_t i, std::size_t j) {
    if (j - i == 1) {
      const EdgeUse& e = uses[i];
      const Tri& t = w.tris[e.t];
      std::uint32_t from = e.forward ? e.a : e.b, to = e.forward ? e.b : e.a;
      std::uint32_t third = t[0] + t[1] + t[2] - from - to;
      half.push_back({from, to, e.t, third});
    }
  });
  std::sort(half.begin(), half.end(),
            [](const Half& x, const Half& y) { return std::tie(x.from, x.to) < std::tie(y.from, y.to); });
  std::vector<std::uint8_t> done(half.size(), 0);
  auto next_from = [&](std::uint32_t v) -> std::size_t {
    auto it = std::lower_bound(half.begin(), half.end(), v,
                               [](const Half& h, std::uint32_t x) { return h.from < x; });
    for (; it != half.end() && it->from == v; ++it)
      if (!done[it - half.begin()]) return static_cast<std::size_t>(it - half.begin());
    return half.size();
  };
  std::vector<Loop> loops;
  std::vector<std::size_t> path;  // half-edge indices
  std::unordered_map<std::uint32_t, std::size_t> at;  // vertex -> position in path
  for (std::size_t s = 0; s < half.size(); ++s) {
    if (done[s]) continue;
    path.assign(1, s);
    done[s] = 1;
    at.clear();
    at[half[s].from] = 0;
    while (!path.empty()) {
      const std::uint32_t v = half[path.back()].to;
      auto hit = at.find(v);
      if (hit != at.end()) {
        // Came back to a vertex of the path: its tail is one loop; keep walking from v.
        const std::size_t k = hit->second;
        Loop L;
        for (std::size_t q = k; q < path.size(); ++q) {
          const Half& h = half[path[q]];
          L.v.push_back(h.from);
          L.owner.push_back(h.owner);
          L.third.push_back(h.third);
          at.erase(h.from);
        }
        loops.push_back(std::move(L));
        path.resize(k);
        if (path.empty()) break;
        continue;  // the remaining path still ends at v

      }
      const std::size_t n = next_from(v);
      if (n == half.size()) break;  // an open chain (non-manifold boundary): left to the check
      done[n] = 1;
      at[v] = path.size();
      path.push_back(n);
    }
  }
  return loops;
}

bool collinear_loop(const Work& w, const Loop& loop) {
  const Vec3& a = w.points[loop.v[0]];
  std::size_t far = 1;
  for (std::size_t i = 1; i < loop.size(); ++i)
    if (!(w.points[loop.v[i]] == a)) far = i;
  const Vec3& b = w.points[loop.v[far]];
  for (std::size_t i = 1; i < loop.size(); ++i)
    if (!CGAL::collinear(p3(a), p3(b), p3(w.points[loop.v[i]]))) return false;
  return true;
}

std::size_t zip_collinear_loop(Work& w, const Loop& loop, std::vector<std::uint8_t>& touched) {
  std::size_t split = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    std::uint32_t u = loop.v[i], v = loop.v[(i + 1) % loop.size()], t = loop.owner[i];
    if (touched[t]) continue;
    const Vec3 pu = w.points[u], pv = w.points[v];
    int axis = 0;  // the axis along which the segment is longest orders points on it exactly
    Vec3 d = pv - pu;
    for (int k = 1; k < 3; ++k)
      if (std::abs(d[k]) > std::abs(d[axis])) axis = k;
    const double lo = std::min(pu[axis], pv[axis]), hi = std::max(pu[axis], pv[axis]);
    std::vector<std::pair<double, std::uint32_t>> inner;
    for (auto m : loop.v) {
      double c = w.points[m][axis];
      if (m != u && m != v && c > lo && c < hi) inner.push_back({c, m});
    }
    if (inner.empty()) continue;
    std::sort(inner.begin(), inner.end());
    if (pu[axis] > pv[axis]) std::reverse(inner.begin(), inner.end());
    inner.erase(std::unique(inner.begin(), inner.end()), inner.end());
    // The owner runs u -> v -> third; fan it from the third vertex over u, m1..mk, v.
    const std::uint32_t c = loop.third[i], patch = w.patch_of(t);
    std::uint32_t prev = u;
    bool first = true;
    for (auto& [coord, m] : inner) {
      if (first) {
        w.tris[t] = {prev, m, c};
        first = false;
      } else {
        w.add({prev, m, c}, patch);
      }
      prev = m;
    }
    w.add({prev, v, c}, patch);
    touched.resize(w.tris.size(), 1);
    touched[t] = 1;
    ++split;
  }
  return split;
}

void orient_outward(Work& w, RepairReport& r) {
  const std::vector<EdgeUse> uses = edge_uses(w);
  const soup::Shells shells = soup::shells_of(w.tris.size(), uses);
  const std::size_t ns = shells.count;
  r.shells = ns;
  // Only closed shells have an inside; open ones (holes left) keep their orientation.
  std::vector<std::uint8_t> open(ns, 0);
  soup::for_each_edge(uses, [&](std::size_t i, std::size_t j) {
    if (j - i == 1) open[shells.of[uses[i].t]] = 1;
  });
  const soup::ShellVolumes vol = soup::exact_volumes(w.points, w.tris, shells.of, ns);
  const soup::ShellNesting nesting = soup::shell_nesting(w.points, w.tris, shells.of, ns);
  std::vector<std::uint8_t> invert(ns, 0);
  for (std::size_t s = 0; s < ns; ++s) {
    const int want = nesting.depth[s] % 2 == 0 ? 1 : -1;
    if (!open[s] && vol.shell_sign[s] != 0 && vol.shell_sign[s] != want) {
      invert[s] = 1;
      ++r.shells_inverted;
    }
  }
  for (std::size_t t = 0; t < w.tris.size(); ++t)
    if (invert[shells.of[t]]) std::swap(w.tris[t][1], w.tris[t][2]);
}

}  // namespace hulk::repair_detail
