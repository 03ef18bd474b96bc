// Reversed twins across the units of an overlap check (see check_internal.hpp): a bucket sort of
// the triangles by their smallest point id, then each short bucket sorted by point set.
#include <algorithm>

#include "check_internal.hpp"

namespace hulk::detail {

std::vector<std::vector<std::uint32_t>> reversed_twins(const std::vector<const std::vector<Tri>*>& tris,
                                                       const std::vector<const std::vector<std::uint8_t>*>& skip) {
  const std::size_t units = tris.size();
  std::vector<std::vector<std::uint32_t>> twin(units);
  std::vector<std::size_t> offset(units + 1, 0);
  std::size_t points = 0;
  for (std::size_t u = 0; u < units; ++u) {
    offset[u + 1] = offset[u] + tris[u]->size();
    twin[u].assign(tris[u]->size(), kNone);
    for (const Tri& g : *tris[u])
      for (std::uint32_t v : g) points = std::max<std::size_t>(points, std::size_t(v) + 1);
  }
  auto unit_of = [&](std::size_t f) {
    return static_cast<std::size_t>(std::upper_bound(offset.begin(), offset.end(), f) - offset.begin() - 1);
  };
  auto smallest = [](const Tri& g) { return std::min({g[0], g[1], g[2]}); };
  std::vector<std::size_t> start(points + 1, 0);
  for (std::size_t u = 0; u < units; ++u)
    for (std::size_t t = 0; t < tris[u]->size(); ++t)
      if (!(*skip[u])[t]) ++start[smallest((*tris[u])[t]) + 1];
  for (std::size_t v = 0; v < points; ++v) start[v + 1] += start[v];
  std::vector<std::size_t> order(start[points]);  // flat index offset[u] + t
  {
    std::vector<std::size_t> at(start.begin(), start.end() - 1);
    for (std::size_t u = 0; u < units; ++u)
      for (std::size_t t = 0; t < tris[u]->size(); ++t)
        if (!(*skip[u])[t]) order[at[smallest((*tris[u])[t])]++] = offset[u] + t;
  }
  // The cyclic order as a parity: with the smallest id first, is the second below the third?
  auto parity = [](const Tri& g) {
    const int m = g[0] < g[1] ? (g[0] < g[2] ? 0 : 2) : (g[1] < g[2] ? 1 : 2);
    return g[(m + 1) % 3] < g[(m + 2) % 3];
  };
  std::vector<std::pair<Tri, std::size_t>> run;
  for (std::size_t v = 0; v < points; ++v) {
    if (start[v + 1] - start[v] < 2) continue;
    run.clear();
    for (std::size_t i = start[v]; i < start[v + 1]; ++i) {
      const std::size_t u = unit_of(order[i]);
      Tri k = (*tris[u])[order[i] - offset[u]];
      std::sort(k.begin(), k.end());
      run.push_back({k, order[i]});
    }
    std::sort(run.begin(), run.end());
    for (std::size_t i = 0; i < run.size();) {
      std::size_t j = i + 1;
      while (j < run.size() && run[j].first == run[i].first) ++j;
      if (j - i == 2) {
        const std::size_t f0 = run[i].second, f1 = run[i + 1].second;
        const std::size_t u0 = unit_of(f0), u1 = unit_of(f1);
        const Tri& g0 = (*tris[u0])[f0 - offset[u0]];
        const Tri& g1 = (*tris[u1])[f1 - offset[u1]];
        if (u0 != u1 && parity(g0) != parity(g1)) {
          twin[u0][f0 - offset[u0]] = static_cast<std::uint32_t>(u1);
          twin[u1][f1 - offset[u1]] = static_cast<std::uint32_t>(u0);
        }
      }
      i = j;
    }
  }
  return twin;
}

}  // namespace hulk::detail
