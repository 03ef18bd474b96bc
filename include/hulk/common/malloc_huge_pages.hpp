// glibc's malloc on transparent huge pages. A 12M-triangle run frees and re-allocates arrays of
// hundreds of MiB per solid; glibc hands each back to the kernel, and each first write to a
// fresh 4 KiB page is a page fault (3.3M of them, a quarter of that run's time on a virtual
// machine). glibc can advise huge pages itself (tunable glibc.malloc.hugetlb=1), but reads its
// tunables only at start-up, from the environment; hence a re-execution.
#pragma once

namespace hulk {

enum class HugePages {
  on,           // glibc.malloc.hugetlb=1 is in GLIBC_TUNABLES
  off_by_user,  // HULK_HUGE_PAGES=0
  not_needed,   // the kernel gives huge pages without being asked ("always"), or never
  unavailable,  // not glibc on Linux, a sanitizer's allocator, valgrind, or the re-execution failed
};

// Call first in main, before any thread or MPI_Init: when huge pages would be granted on
// request only and GLIBC_TUNABLES does not mention glibc.malloc.hugetlb, adds
// glibc.malloc.hugetlb=1 to it and executes /proc/self/exe again with the same arguments
// (does not return then). Otherwise returns, and records the state for malloc_huge_pages().
void enable_malloc_huge_pages(char** argv);

// glibc hands a freed block above its (dynamic) mmap threshold back to the kernel, so the next
// cycle's arrays of the same size fault in fresh, zeroed pages again (6% of a utm-1M run with the
// defaults). This keeps blocks below 32 MiB in the heap, trims the heap's top only above
// 1 GiB free, and keeps the worker threads' arena heaps once grown (a top pad of 64 MiB: the
// 12M pre-pass 22.5 -> 21.0 s, utm-1M 8.45 -> 8.0 s, peak memory +3% and +12%). Call early in
// main (after enable_malloc_huge_pages); a no-op outside glibc and under a sanitizer's allocator.
void keep_freed_memory();

// The state found by enable_malloc_huge_pages (unavailable if it was not called).
HugePages malloc_huge_pages();
const char* to_string(HugePages h);

}  // namespace hulk
