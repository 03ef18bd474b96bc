// Large vectors on transparent huge pages (Linux, where the kernel grants them on request):
// the first write to a 4 KiB page is a page fault, and on a virtual machine a costly one (the
// conforming conversion spent two thirds of its merge step faulting its output arrays in).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace hulk {

// Capacity for n elements, the whole 2 MiB pages inside it advised as huge pages before
// anything is written there. Contents and size unchanged; a no-op if the capacity suffices.
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  if (v.capacity() >= n) return;
  v.reserve(n);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t(1) << 21;
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  // Only pages past the current contents: those are still untouched.
  const std::uintptr_t lo = (begin + v.size() * sizeof(T) + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t hi = (begin + n * sizeof(T)) & ~(kHuge - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#endif
}

}  // namespace hulk
