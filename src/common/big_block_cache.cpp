#include "hulk/common/big_block_cache.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define HULK_BIG_BLOCKS_OFF 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define HULK_BIG_BLOCKS_OFF 1
#endif
#endif
#if !defined(__linux__) || !defined(__GLIBC__)
#define HULK_BIG_BLOCKS_OFF 1
#endif

#if !defined(HULK_BIG_BLOCKS_OFF)
#include <sys/mman.h>
#include <sys/sysinfo.h>

#include <cstring>
#endif

namespace hulk {
namespace {

constexpr std::size_t kSlots = 128;  // 512 GiB of addresses, none of it memory until written
constexpr std::size_t kPage = std::size_t(2) << 20;  // a huge page: slots and sizes align to it

struct Slot {
  bool taken = false;
  std::size_t mapped = 0;     // bytes from the slot's start that may hold pages
  std::uint64_t freed_at = 0;  // when it was last freed, for evicting the oldest first
};

struct Cache {
  std::mutex mutex;
  std::array<Slot, kSlots> slots{};
  std::size_t cap = 0;
  std::size_t largest = 0;  // blocks above: to malloc
  std::uint64_t clock = 0;
  BigBlockStats stats;
};

std::atomic<char*> g_base{nullptr};  // null: the cache is off
Cache* g_cache = nullptr;            // never destroyed: blocks may be freed during exit

[[maybe_unused]] std::size_t round_up(std::size_t n) { return (n + kPage - 1) & ~(kPage - 1); }

char* slot_start(std::size_t i) { return g_base.load(std::memory_order_relaxed) + i * kBigBlockMax; }

#if !defined(HULK_BIG_BLOCKS_OFF)
// Gives the pages back to the kernel; the addresses stay mapped, a later write faults in zeros.
void release(char* from, std::size_t bytes) {
  if (bytes) madvise(from, bytes, MADV_DONTNEED);
}

// Evicts the longest-free slots until the free slots' mapped bytes fit the cap. The caller holds
// the lock; the releases happen after it is dropped, on slots marked taken meanwhile.
template <class Out>
void evict_over_cap(Cache& c, Out& out) {
  while (c.stats.cached_bytes > c.cap) {
    std::size_t oldest = kSlots;
    for (std::size_t i = 0; i < kSlots; ++i)
      if (!c.slots[i].taken && c.slots[i].mapped &&
          (oldest == kSlots || c.slots[i].freed_at < c.slots[oldest].freed_at))
        oldest = i;
    if (oldest == kSlots) return;
    c.stats.cached_bytes -= c.slots[oldest].mapped;
    out.push(oldest, c.slots[oldest].mapped);
    c.slots[oldest].taken = true;
    c.slots[oldest].mapped = 0;
  }
}

struct Evictions {
  std::array<std::pair<std::size_t, std::size_t>, kSlots> list{};
  std::size_t n = 0;
  void push(std::size_t slot, std::size_t bytes) { list[n++] = {slot, bytes}; }
};

void finish_evictions(Cache& c, const Evictions& e) {
  for (std::size_t k = 0; k < e.n; ++k) release(slot_start(e.list[k].first), e.list[k].second);
  if (e.n == 0) return;
  std::lock_guard lock(c.mutex);
  for (std::size_t k = 0; k < e.n; ++k) c.slots[e.list[k].first].taken = false;
}

void* allocate(std::size_t n) {
  char* base = g_base.load(std::memory_order_relaxed);
  if (!base || n < kBigBlockMin) return nullptr;
  Cache& c = *g_cache;
  if (n > c.largest) {
    std::lock_guard lock(c.mutex);
    ++c.stats.fallbacks;
    return nullptr;
  }
  const std::size_t need = round_up(n);
  std::size_t pick = kSlots, tail = 0;
  {
    std::lock_guard lock(c.mutex);
    // The free slot whose mapped pages cover the block most closely; else the one with the most.
    for (std::size_t i = 0; i < kSlots; ++i) {
      const Slot& s = c.slots[i];
      if (s.taken) continue;
      if (pick == kSlots) {
        pick = i;
        continue;
      }
      const Slot& p = c.slots[pick];
      const bool covers = s.mapped >= need, p_covers = p.mapped >= need;
      if (covers != p_covers ? covers : (covers ? s.mapped < p.mapped : s.mapped > p.mapped)) pick = i;
    }
    if (pick == kSlots) {
      ++c.stats.fallbacks;
      return nullptr;
    }
    Slot& s = c.slots[pick];
    s.taken = true;
    c.stats.cached_bytes -= s.mapped;
    c.stats.reused_bytes += std::min(s.mapped, need);
    tail = s.mapped > need ? s.mapped - need : 0;
    s.mapped = need;
    ++c.stats.served;
    c.stats.live_bytes += need;
  }
  // Pages past the block would stay resident unused.
  release(slot_start(pick) + need, tail);
  return slot_start(pick);
}

bool deallocate(void* p) {
  char* base = g_base.load(std::memory_order_relaxed);
  char* q = static_cast<char*>(p);
  if (!base || q < base || q >= base + kSlots * kBigBlockMax) return false;
  Cache& c = *g_cache;
  Evictions e;
  {
    std::lock_guard lock(c.mutex);
    Slot& s = c.slots[static_cast<std::size_t>(q - base) / kBigBlockMax];
    s.taken = false;
    s.freed_at = ++c.clock;
    c.stats.live_bytes -= s.mapped;
    c.stats.cached_bytes += s.mapped;
    evict_over_cap(c, e);
  }
  finish_evictions(c, e);
  return true;
}
#else
void* allocate(std::size_t) { return nullptr; }
bool deallocate(void*) { return false; }
#endif

}  // namespace

bool enable_big_block_cache([[maybe_unused]] std::size_t cap, [[maybe_unused]] bool huge_pages) {
#if defined(HULK_BIG_BLOCKS_OFF)
  return false;
#else
  if (g_base.load()) return true;
  // Valgrind would see the range as one mapping, not as heap blocks.
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload && std::strstr(preload, "vgpreload")) return false;
  struct sysinfo si {};
  if (sysinfo(&si) != 0) return false;
  const std::size_t memory = (std::size_t(si.totalram) + si.totalswap) * si.mem_unit;
  const std::size_t span = kSlots * kBigBlockMax;
  // MAP_NORESERVE: the range is not charged against memory; written pages are.
  void* m = mmap(nullptr, span + kPage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (m == MAP_FAILED) return false;
  auto at = reinterpret_cast<std::uintptr_t>(m);
  const std::uintptr_t aligned = (at + kPage - 1) & ~std::uintptr_t(kPage - 1);
  char* base = reinterpret_cast<char*>(aligned);
  if (huge_pages) madvise(base, span, MADV_HUGEPAGE);
  g_cache = new Cache;
  g_cache->cap = cap;
  g_cache->largest = std::min(kBigBlockMax, memory);
  g_base.store(base);
  return true;
#endif
}

bool big_block_cache_enabled() { return g_base.load() != nullptr; }

BigBlockStats big_block_stats() {
  if (!g_cache) return {};
  std::lock_guard lock(g_cache->mutex);
  return g_cache->stats;
}

}  // namespace hulk

#if !defined(HULK_BIG_BLOCKS_OFF)
// The replaceable global allocation functions ([new.delete]): big blocks from the cache, the
// rest from malloc as libstdc++'s own would. The array and sized forms of libstdc++ forward to
// these; they are replaced too so that no form can bypass the slots' range check.
void* operator new(std::size_t n) {
  if (void* p = hulk::allocate(n)) return p;
  for (;;) {
    if (void* p = std::malloc(n ? n : 1)) return p;
    std::new_handler h = std::get_new_handler();
    if (!h) throw std::bad_alloc();
    h();
  }
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void operator delete(void* p) noexcept {
  if (!hulk::deallocate(p)) std::free(p);
}
void operator delete[](void* p) noexcept { ::operator delete(p); }
void operator delete(void* p, std::size_t) noexcept { ::operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { ::operator delete(p); }
#endif
