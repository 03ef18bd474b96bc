// Internals shared by compare and digest: cells as integer lattice boxes, Morton keys, sorting.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "hulk/common/morton.hpp"
#include "hulk/common/parallel.hpp"
#include "hulk/compare/compare.hpp"

namespace hulk::detail {

struct LatticeCell {
  std::uint32_t x = 0, y = 0, z = 0;     // low corner in lattice units
  std::uint32_t sx = 0, sy = 0, sz = 0;  // size in lattice units
  std::int32_t material = 0;
  std::uint32_t index = 0;               // position in the source CellBoxes
};

// Lattice coordinates of every cell (L must fit the cells: find_lattice(...).ok).
std::vector<LatticeCell> lattice_cells(const CellBoxes& s, const Lattice& L, unsigned threads);

using u128 = unsigned __int128;

// Morton code of a lattice point: bit i of x, y, z at bits 3i, 3i+1, 3i+2 (z most significant,
// the forest's order).
inline u128 morton(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  const u128 lo = spread3(x) | spread3(y) << 1 | spread3(z) << 2;
  const u128 hi = spread3(x >> 21) | spread3(y >> 21) << 1 | spread3(z >> 21) << 2;
  return lo | hi << 63;
}

// Lexicographic order of (lo corner, size): the canonical cell order of digests.
inline bool corner_less(const LatticeCell& a, const LatticeCell& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  if (a.z != b.z) return a.z < b.z;
  if (a.sx != b.sx) return a.sx < b.sx;
  if (a.sy != b.sy) return a.sy < b.sy;
  return a.sz < b.sz;
}

}  // namespace hulk::detail
