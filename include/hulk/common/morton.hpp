// Bit interleaving for Morton (z-order) codes, shared by every module that sorts in z-order.
#pragma once
#include <cstdint>

namespace hulk {

// The low 21 bits of v, spread to every third bit of 63 (bit i to bit 3i).
inline std::uint64_t spread3(std::uint64_t v) {
  std::uint64_t x = v & 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

}  // namespace hulk
