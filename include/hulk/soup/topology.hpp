// Combinatorics of an indexed triangle list: edge uses sorted by edge, closedness, shells.
#pragma once
#include <cstdint>
#include <vector>

#include "hulk/common/geometry.hpp"

namespace hulk::soup {

constexpr std::uint32_t kNoShell = 0xffffffffu;

// One use of the undirected edge {a < b} by corner c of triangle t (the edge runs from corner c
// to corner c+1); forward when t runs a -> b.
struct EdgeUse {
  std::uint32_t a, b, t;
  std::uint8_t c;
  bool forward;
  bool same_edge(const EdgeUse& o) const { return a == o.a && b == o.b; }
};
// Every edge use between distinct vertices, sorted by (a, b, t, c): the uses of one edge are
// adjacent. Triangles with skip[t] != 0 (when `skip` is not empty) are left out.
std::vector<EdgeUse> edge_uses(const std::vector<Tri>& tris, const std::vector<std::uint8_t>& skip = {});
// Whether `uses` is exactly edge_uses(tris) of a closed 2-manifold (every edge used twice): so a
// list handed over from elsewhere (the check's, for the BSP build) can be taken without trust.
bool are_manifold_edge_uses_of(const std::vector<EdgeUse>& uses, const std::vector<Tri>& tris);
// Calls fn(first, last) for each edge's run [first, last) of uses.
template <class F>
void for_each_edge(const std::vector<EdgeUse>& uses, F&& fn) {
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i + 1;
    while (j < uses.size() && uses[j].same_edge(uses[i])) ++j;
    fn(i, j);
    i = j;
  }
}
// 1 for every triangle whose vertex set (either orientation) is that of an earlier one; the first
// of each set is kept. Triangles with skip[t] != 0 are left out (never marked, never matched).
std::vector<std::uint8_t> later_duplicates(const std::vector<Tri>& tris, const std::vector<std::uint8_t>& skip = {});
// No edge is used exactly once (false for no triangles).
bool closed(const std::vector<Tri>& tris);

// Shells: classes of triangles joined through shared edges (whatever the edge's multiplicity),
// numbered in order of their first triangle; skipped triangles get kNoShell.
struct Shells {
  std::vector<std::uint32_t> of;  // per triangle
  std::size_t count = 0;
};
Shells shells_of(std::size_t triangles, const std::vector<EdgeUse>& uses, const std::vector<std::uint8_t>& skip = {});

}  // namespace hulk::soup
