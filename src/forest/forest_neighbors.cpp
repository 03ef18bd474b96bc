// Bulk neighbour queries, parallel over index ranges (results written by index: deterministic).
#include <algorithm>
#include <atomic>
#include <stdexcept>

#include "hulk/common/parallel.hpp"
#include "hulk/forest/forest.hpp"

namespace hulk {


std::vector<std::uint8_t> Forest::face_neighbor_differs(std::span<const std::int32_t> value,
                                                        int threads) const {
  const std::size_t n = leaves_.size();
  if (value.size() != n)
    throw std::invalid_argument("face_neighbor_differs: value count does not match the leaves");
  std::vector<std::uint8_t> out(n, 0);
  // Face adjacency is symmetric: each leaf looks across its three + faces only and marks both
  // sides of a difference (marks only ever go 0 -> 1, so the result does not depend on order).
  parallel_for(n, static_cast<unsigned>(std::max(threads, 1)), [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const std::int32_t v = value[i];
      bool diff = false;
      for (int f = 1; f < 6; f += 2)
        for_each_face_neighbor(i, f, [&](std::size_t j) {
          if (value[j] != v) {
            diff = true;
            std::atomic_ref<std::uint8_t>(out[j]).store(1, std::memory_order_relaxed);
          }
          return true;
        });
      if (diff) std::atomic_ref<std::uint8_t>(out[i]).store(1, std::memory_order_relaxed);
    }
  });
  return out;
}

}  // namespace hulk
