// Reuse of freed blocks of 32 MiB and more. glibc maps every block of that size afresh and
// unmaps it when freed (32 MiB is the largest mmap threshold it accepts), so each solid of a
// 12M-triangle model faulted in, and the kernel zeroed, about 1.2 GB of transient arrays (the
// file buffer, the weld table, the edge uses, the self-intersection boxes, the BSP builder's
// split vertices), and the trees built after them faulted in more: page faults took 11% of that
// run's CPU time. With the cache on, `operator new` serves such blocks from slots of one
// reserved address range, and a freed block stays mapped (up to a cap) for the next one.
#pragma once

#include <cstddef>

namespace hulk {

struct BigBlockStats {
  std::size_t served = 0;        // blocks handed out from the slots
  std::size_t reused_bytes = 0;  // bytes of those that were still mapped from a freed block
  std::size_t fallbacks = 0;     // blocks left to malloc: every slot taken, or above the slot size
  std::size_t cached_bytes = 0;  // now: mapped bytes of free slots (at most the cap)
  std::size_t live_bytes = 0;    // now: bytes of blocks handed out and not yet freed
};

// The smallest block served from the slots, and the largest (bigger ones go to malloc).
constexpr std::size_t kBigBlockMin = std::size_t(32) << 20;
constexpr std::size_t kBigBlockMax = std::size_t(4) << 30;
// keep_freed_memory's cap: 1, 2 and 4 GiB measured alike on the 12M model.
constexpr std::size_t kBigBlockCacheDefaultMiB = 1024;

// Reserves the address range (no memory: untouched pages cost nothing) and turns the cache on;
// `cap` bounds the freed bytes kept mapped, `huge_pages` advises transparent huge pages on the
// range. Returns false, and leaves every block to malloc, when the range cannot be reserved
// (an address-space limit, strict overcommit), under a sanitizer's allocator or valgrind, or
// outside glibc on Linux. A block larger than RAM and swap together is left to malloc, which
// refuses it (std::bad_alloc) as before. Call once, early in main, before any thread.
bool enable_big_block_cache(std::size_t cap, bool huge_pages);

bool big_block_cache_enabled();
BigBlockStats big_block_stats();

}  // namespace hulk
