// Edge uses, closedness and shells of an indexed triangle list.
#include "hulk/soup/topology.hpp"

#include <algorithm>
#include <tuple>

#include "common/disjoint_sets.hpp"

namespace hulk::soup {

std::vector<EdgeUse> edge_uses(const std::vector<Tri>& tris, const std::vector<std::uint8_t>& skip) {
  // A counting sort on a, then each vertex's short run sorted by b: both passes are stable and
  // the uses are generated in (t, c) order, so this is the (a, b, t, c) order in linear time
  // (a comparison sort of every use was a fifth of a mesher's pre-pass).
  auto used = [&](std::size_t t) { return skip.empty() || !skip[t]; };
  std::size_t vertices = 0;
  for (std::size_t t = 0; t < tris.size(); ++t)
    if (used(t))
      for (std::uint32_t v : tris[t]) vertices = std::max<std::size_t>(vertices, std::size_t(v) + 1);
  std::vector<std::size_t> start(vertices + 1, 0);
  for (std::size_t t = 0; t < tris.size(); ++t) {
    if (!used(t)) continue;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t u = tris[t][c], v = tris[t][(c + 1) % 3];
      if (u != v) ++start[std::min(u, v) + 1];
    }
  }
  for (std::size_t v = 0; v < vertices; ++v) start[v + 1] += start[v];
  std::vector<EdgeUse> e(start[vertices]);
  {
    std::vector<std::size_t> at(start.begin(), start.end() - 1);
    for (std::size_t t = 0; t < tris.size(); ++t) {
      if (!used(t)) continue;
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t u = tris[t][c], v = tris[t][(c + 1) % 3];
        if (u == v) continue;
        e[at[std::min(u, v)]++] = {std::min(u, v), std::max(u, v), static_cast<std::uint32_t>(t),
                                   static_cast<std::uint8_t>(c), u < v};
      }
    }
  }
  auto by_b = [](const EdgeUse& x, const EdgeUse& y) { return x.b < y.b; };
  for (std::size_t v = 0; v < vertices; ++v) {
    EdgeUse* first = e.data() + start[v];
    EdgeUse* last = e.data() + start[v + 1];
    if (last - first > 32) {
      std::stable_sort(first, last, by_b);
      continue;
    }
    for (EdgeUse* i = first + 1; i < last; ++i)  // insertion sort: stable, a vertex has few edges
      for (EdgeUse* k = i; k > first && by_b(*k, *(k - 1)); --k) std::swap(*k, *(k - 1));
  }
  return e;
}

bool are_manifold_edge_uses_of(const std::vector<EdgeUse>& uses, const std::vector<Tri>& tris) {
  // 3 uses per triangle, each what its corner says, strictly in (a, b, t, c) order: then they are
  // every corner's use once (the order makes (t, c) distinct), sorted as edge_uses sorts them.
  if (uses.size() != 3 * tris.size()) return false;
  for (std::size_t i = 0; i < uses.size(); ++i) {
    const EdgeUse& e = uses[i];
    if (e.t >= tris.size() || e.c > 2) return false;
    const std::uint32_t u = tris[e.t][e.c], v = tris[e.t][(e.c + 1) % 3];
    if (e.a != std::min(u, v) || e.b != std::max(u, v) || e.a == e.b || e.forward != (u < v)) return false;
    if (i > 0) {
      const EdgeUse& p = uses[i - 1];
      if (std::tie(p.a, p.b, p.t, p.c) >= std::tie(e.a, e.b, e.t, e.c)) return false;
    }
    // Runs of exactly two: the first of a pair differs from its predecessor's edge, the second
    // shares it, alternately.
    const bool second = i % 2 == 1;
    if (second != (i > 0 && uses[i - 1].same_edge(e))) return false;
  }
  return true;
}

std::vector<std::uint8_t> later_duplicates(const std::vector<Tri>& tris, const std::vector<std::uint8_t>& skip) {
  // Sorted corner triples, bucketed by their smallest vertex (stable, in triangle order), each
  // bucket sorted by the other two: equal triples end up adjacent, the earliest first.
  const std::size_t nt = tris.size();
  auto used = [&](std::size_t t) { return skip.empty() || !skip[t]; };
  std::vector<Tri> key(nt);
  std::size_t vertices = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    key[t] = tris[t];
    std::sort(key[t].begin(), key[t].end());
    if (used(t)) vertices = std::max<std::size_t>(vertices, std::size_t(key[t][0]) + 1);
  }
  std::vector<std::size_t> start(vertices + 1, 0);
  for (std::size_t t = 0; t < nt; ++t)
    if (used(t)) ++start[key[t][0] + 1];
  for (std::size_t v = 0; v < vertices; ++v) start[v + 1] += start[v];
  std::vector<std::uint32_t> order(start[vertices]);
  {
    std::vector<std::size_t> at(start.begin(), start.end() - 1);
    for (std::size_t t = 0; t < nt; ++t)
      if (used(t)) order[at[key[t][0]]++] = static_cast<std::uint32_t>(t);
  }
  auto less = [&](std::uint32_t x, std::uint32_t y) {
    return key[x][1] != key[y][1] ? key[x][1] < key[y][1] : key[x][2] < key[y][2];
  };
  std::vector<std::uint8_t> later(nt, 0);
  for (std::size_t v = 0; v < vertices; ++v) {
    std::uint32_t* first = order.data() + start[v];
    std::uint32_t* last = order.data() + start[v + 1];
    if (last - first > 32) {
      std::stable_sort(first, last, less);
    } else {
      for (std::uint32_t* i = first + 1; i < last; ++i)
        for (std::uint32_t* k = i; k > first && less(*k, *(k - 1)); --k) std::swap(*k, *(k - 1));
    }
    for (std::uint32_t* i = first + 1; i < last; ++i)
      if (key[*i] == key[*(i - 1)]) later[*i] = 1;
  }
  return later;
}

bool closed(const std::vector<Tri>& tris) {
  if (tris.empty()) return false;
  const std::vector<EdgeUse> uses = edge_uses(tris);
  bool ok = true;
  for_each_edge(uses, [&](std::size_t i, std::size_t j) { ok = ok && j - i != 1; });
  return ok;
}

Shells shells_of(std::size_t triangles, const std::vector<EdgeUse>& uses, const std::vector<std::uint8_t>& skip) {
  DisjointSets sets(triangles);
  for_each_edge(uses, [&](std::size_t i, std::size_t j) {
    for (std::size_t e = i + 1; e < j; ++e) sets.unite(uses[i].t, uses[e].t);
  });
  Shells s;
  s.of.assign(triangles, kNoShell);
  std::vector<std::uint32_t> id_of_root(triangles, kNoShell);
  for (std::size_t t = 0; t < triangles; ++t) {
    if (!skip.empty() && skip[t]) continue;
    const std::uint32_t r = sets.find(static_cast<std::uint32_t>(t));
    if (id_of_root[r] == kNoShell) id_of_root[r] = static_cast<std::uint32_t>(s.count++);
    s.of[t] = id_of_root[r];
  }
  return s;
}

}  // namespace hulk::soup
