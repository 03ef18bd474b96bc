// Index-range parallelism with std::thread. Callers write results by index, so the output does
// not depend on the thread count or on scheduling.
#pragma once
#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace hulk {

// Calls fn(begin, end) on disjoint ranges covering [0, n); rethrows the first exception.
template <class F>
void parallel_for(std::size_t n, unsigned threads, F&& fn, std::size_t min_chunk = 4096) {
  unsigned t = std::max(1u, threads);
  if (t == 1 || n < 2 * min_chunk) {
    if (n) fn(std::size_t(0), n);
    return;
  }
  t = static_cast<unsigned>(std::min<std::size_t>(t, n / min_chunk));
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(t);
  for (unsigned w = 0; w < t; ++w)
    pool.emplace_back([&, w] {
      try {
        fn(n * w / t, n * (w + 1) / t);
      } catch (...) {
        errors[w] = std::current_exception();
      }
    });
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// 0 means "all hardware threads".
inline unsigned resolve_threads(unsigned requested) {
  if (requested) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace hulk
