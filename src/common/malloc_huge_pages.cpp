#include "hulk/common/malloc_huge_pages.hpp"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <unistd.h>
#define HULK_GLIBC_LINUX 1
#endif

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define HULK_SANITIZED_MALLOC 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define HULK_SANITIZED_MALLOC 1
#endif
#endif

namespace hulk {
namespace {

HugePages g_state = HugePages::unavailable;
constexpr const char* kTunable = "glibc.malloc.hugetlb";

// The kernel's mode, as "[madvise]" marks it in "always [madvise] never".
std::string thp_mode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(in, line);
  const auto a = line.find('['), b = line.find(']');
  return a != std::string::npos && b != std::string::npos && b > a ? line.substr(a + 1, b - a - 1) : "";
}

}  // namespace

void enable_malloc_huge_pages([[maybe_unused]] char** argv) {
  const char* opt = std::getenv("HULK_HUGE_PAGES");
  if (opt && std::strcmp(opt, "0") == 0) {
    g_state = HugePages::off_by_user;
    return;
  }
#if defined(HULK_GLIBC_LINUX) && !defined(HULK_SANITIZED_MALLOC)
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const std::string current = tunables ? tunables : "";
  const auto at = current.find(std::string(kTunable) + "=");
  if (at != std::string::npos) {
    // Set by us before the re-execution, or by the user: glibc has read it (1: advised
    // transparent huge pages, 2: hugetlbfs pages; 0 or an empty value: none).
    const std::size_t from = at + std::strlen(kTunable) + 1;
    const std::string value = current.substr(from, current.find(':', from) - from);  // to ':' or the end
    g_state = value.empty() || value == "0" ? HugePages::off_by_user : HugePages::on;
    return;
  }
  // Under valgrind the new image would run natively, out of the tool's sight.
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload && std::strstr(preload, "vgpreload")) {
    g_state = HugePages::unavailable;
    return;
  }
  if (thp_mode() != "madvise") {
    g_state = HugePages::not_needed;
    return;
  }
  const std::string with = (current.empty() ? "" : current + ":") + kTunable + "=1";
  if (setenv("GLIBC_TUNABLES", with.c_str(), 1) == 0) {
    execv("/proc/self/exe", argv);
    // Still here: no /proc, say. Run on without, and leave the environment as it was.
    if (tunables)
      setenv("GLIBC_TUNABLES", current.c_str(), 1);
    else
      unsetenv("GLIBC_TUNABLES");
  }
#endif
  g_state = HugePages::unavailable;
}

void keep_freed_memory() {
#if defined(HULK_GLIBC_LINUX) && !defined(HULK_SANITIZED_MALLOC)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // A worker thread's arena grows in heaps of 64 MiB, and glibc unmaps a heap beyond the first
  // as soon as all of it is free, whatever the trim threshold; the next allocation then faults
  // in a fresh one, on small pages (glibc advises huge pages only for what it maps itself).
  // A top pad of a whole heap keeps them (heap_trim keeps a heap the pad would not fit in).
  mallopt(M_TOP_PAD, 64 << 20);
#endif
}

HugePages malloc_huge_pages() { return g_state; }

const char* to_string(HugePages h) {
  switch (h) {
    case HugePages::on: return "on";
    case HugePages::off_by_user: return "off (HULK_HUGE_PAGES=0 or GLIBC_TUNABLES)";
    case HugePages::not_needed: return "not needed (kernel mode is not madvise)";
    case HugePages::unavailable: return "unavailable";
  }
  return "unavailable";
}

}  // namespace hulk
