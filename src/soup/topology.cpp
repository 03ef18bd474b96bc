// Edge uses, closedness and shells of an indexed triangle list.
#include "hulk/soup/topology.hpp"

#include <algorithm>
#include <tuple>

#include "common/disjoint_sets.hpp"

namespace hulk::soup {

std::vector<EdgeUse> edge_uses(const std::vector<Tri>& tris, const std::vector<std::uint8_t>& skip) {
  std::vector<EdgeUse> e;
  e.reserve(3 * tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t) {
    if (!skip.empty() && skip[t]) continue;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t u = tris[t][c], v = tris[t][(c + 1) % 3];
      if (u == v) continue;
      e.push_back({std::min(u, v), std::max(u, v), static_cast<std::uint32_t>(t), static_cast<std::uint8_t>(c), u < v});
    }
  }
  std::sort(e.begin(), e.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return std::tie(x.a, x.b, x.t, x.c) < std::tie(y.a, y.b, y.t, y.c);
  });
  return e;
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
