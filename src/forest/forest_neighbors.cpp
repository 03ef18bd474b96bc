// Bulk neighbour queries, parallel over index ranges (results written by index: deterministic).
#include <algorithm>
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
  parallel_for(n, static_cast<unsigned>(std::max(threads, 1)), [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const std::int32_t v = value[i];
      bool diff = false;
      for (int f = 0; f < 6 && !diff; ++f)
        for_each_face_neighbor(i, f, [&](std::size_t j) {
          if (value[j] != v) diff = true;
          return !diff;
        });
      out[i] = diff;
    }
  });
  return out;
}

}  // namespace hulk
