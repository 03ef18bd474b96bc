// The big-block cache replaces the global operator new: blocks of 32 MiB and more come from
// slots of one reserved range and are reused once freed. This test executable turns it on (cap
// 96 MiB) and checks reuse, the cap, the size limits, and that no two live blocks share memory.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <thread>
#include <vector>

#include "hulk/common/big_block_cache.hpp"

namespace {

constexpr std::size_t kMiB = std::size_t(1) << 20;
constexpr std::size_t kCap = 96 * kMiB;

bool cache_on() {
  static const bool on = hulk::enable_big_block_cache(kCap, false);
  return on;
}

}  // namespace

TEST_CASE("a freed big block is reused by the next one of its size") {
  if (!cache_on()) {
    WARN("no big-block cache in this build (sanitizer, valgrind, or not glibc on Linux)");
    return;
  }
  const hulk::BigBlockStats before = hulk::big_block_stats();
  auto* a = new std::uint8_t[40 * kMiB];
  std::memset(a, 1, 40 * kMiB);
  const hulk::BigBlockStats mid = hulk::big_block_stats();
  CHECK(mid.served == before.served + 1);
  CHECK(mid.live_bytes == before.live_bytes + 40 * kMiB);
  delete[] a;
  CHECK(hulk::big_block_stats().live_bytes == before.live_bytes);
  CHECK(hulk::big_block_stats().cached_bytes >= 40 * kMiB);
  // The same size again: the same slot, its pages still mapped.
  auto* b = new std::uint8_t[40 * kMiB];
  CHECK(b == a);
  const hulk::BigBlockStats after = hulk::big_block_stats();
  CHECK(after.reused_bytes >= mid.reused_bytes + 40 * kMiB);
  delete[] b;
}

TEST_CASE("small blocks and blocks above the slot size are left to malloc") {
  if (!cache_on()) return;
  const hulk::BigBlockStats before = hulk::big_block_stats();
  std::vector<char> small(hulk::kBigBlockMin - 1, 1);
  CHECK(hulk::big_block_stats().served == before.served);
  CHECK(small.back() == 1);
  void* huge = nullptr;
  try {
    huge = ::operator new(hulk::kBigBlockMax + kMiB);  // untouched: no memory unless written
  } catch (const std::bad_alloc&) {
  }
  const hulk::BigBlockStats after = hulk::big_block_stats();
  CHECK(after.served == before.served);
  CHECK(after.fallbacks == before.fallbacks + 1);
  ::operator delete(huge);
  std::vector<char> edge(hulk::kBigBlockMin, 2);  // the smallest the slots serve
  CHECK(hulk::big_block_stats().served == before.served + 1);
  CHECK(edge.back() == 2);
}

TEST_CASE("freed blocks kept mapped stay within the cap, oldest released first") {
  if (!cache_on()) return;
  std::vector<std::unique_ptr<std::uint8_t[]>> blocks;
  for (int i = 0; i < 4; ++i) {
    blocks.emplace_back(new std::uint8_t[40 * kMiB]);
    std::memset(blocks.back().get(), i, 40 * kMiB);
  }
  blocks.clear();  // frees 160 MiB: over the 96 MiB cap
  const hulk::BigBlockStats s = hulk::big_block_stats();
  CHECK(s.cached_bytes <= kCap);
  CHECK(s.cached_bytes >= 40 * kMiB);
  // The last freed is still mapped: a block of its size reuses it.
  const std::size_t reused = s.reused_bytes;
  std::vector<std::uint8_t> again(40 * kMiB, 9);  // written, so the allocation is not elided
  CHECK(hulk::big_block_stats().reused_bytes == reused + 40 * kMiB);
  CHECK(again[40 * kMiB - 1] == 9);
}

TEST_CASE("a smaller block reuses a bigger freed one and gives its tail back") {
  if (!cache_on()) return;
  {
    std::vector<std::uint8_t> big(80 * kMiB, 7);
  }
  const hulk::BigBlockStats before = hulk::big_block_stats();
  std::vector<std::uint8_t> small(34 * kMiB, 3);  // rounds up to 34 MiB (2 MiB pages)
  const hulk::BigBlockStats after = hulk::big_block_stats();
  CHECK(after.reused_bytes - before.reused_bytes == 34 * kMiB);
  // The slot taken, tail included, is no longer counted as cached.
  CHECK(after.cached_bytes + 34 * kMiB <= before.cached_bytes);
  CHECK(small[34 * kMiB - 1] == 3);
}

TEST_CASE("blocks taken and freed on several threads never overlap") {
  if (!cache_on()) return;
  constexpr int kThreads = 4, kRounds = 40;
  std::vector<int> bad(kThreads, 0);
  std::vector<std::thread> pool;
  for (int t = 0; t < kThreads; ++t)
    pool.emplace_back([t, &bad] {
      for (int r = 0; r < kRounds; ++r) {
        const std::size_t n = (33 + static_cast<std::size_t>((t * 7 + r * 5) % 24)) * kMiB;
        std::vector<std::uint8_t> v(n, static_cast<std::uint8_t>(t + 1));
        std::this_thread::yield();
        // Another thread writing into the same pages would show here.
        for (std::size_t i = 0; i < n; i += 4096)
          if (v[i] != t + 1) ++bad[t];
        if (v[n - 1] != t + 1) ++bad[t];
      }
    });
  for (auto& th : pool) th.join();
  for (int t = 0; t < kThreads; ++t) CHECK(bad[t] == 0);
  CHECK(hulk::big_block_stats().cached_bytes <= kCap);
}
