// Bulk neighbour queries, parallel over index ranges (results written by index: deterministic).
#include <algorithm>
#include <stdexcept>
#include <thread>

#include "hulk/forest/forest.hpp"

namespace hulk {

namespace {
template <class F>
void parallel_ranges(std::size_t n, int threads, F&& fn) {
  const std::size_t min_chunk = 4096;
  std::size_t t = threads <= 1 ? 1 : std::size_t(threads);
  t = std::max<std::size_t>(1, std::min(t, n / min_chunk));
  if (t == 1) {
    fn(std::size_t(0), n);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(t - 1);
  const std::size_t chunk = (n + t - 1) / t;
  for (std::size_t k = 1; k < t; ++k) {
    const std::size_t b = std::min(n, k * chunk), e = std::min(n, (k + 1) * chunk);
    pool.emplace_back([&fn, b, e] { fn(b, e); });
  }
  fn(std::size_t(0), std::min(n, chunk));
  for (auto& th : pool) th.join();
}
}  // namespace

std::vector<std::uint8_t> Forest::face_neighbor_differs(std::span<const std::int32_t> value,
                                                        int threads) const {
  const std::size_t n = leaves_.size();
  if (value.size() != n)
    throw std::invalid_argument("face_neighbor_differs: value count does not match the leaves");
  std::vector<std::uint8_t> out(n, 0);
  parallel_ranges(n, threads, [&](std::size_t b, std::size_t e) {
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
