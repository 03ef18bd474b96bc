// AtomicFile and the interrupt cleanup. The cleanup registry is a fixed table of path buffers
// with atomic states, so the signal handler can walk it without locks or allocation.
#include "hulk/common/atomic_file.hpp"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include "hulk/common/error.hpp"

namespace hulk {

namespace {

constexpr std::size_t kBufferSize = std::size_t(4) << 20;

std::string sys_error(const std::string& what, const std::string& path, int err) {
  return what + " '" + path + "': " + std::strerror(err);
}

// Registry: 0 free, 1 being filled, 2 a path the handler removes.
constexpr int kSlots = 128;
struct Slot {
  std::atomic<int> state{0};
  char path[PATH_MAX];
};
Slot g_slots[kSlots];
const char* g_program = "hulk";
std::atomic<bool> g_installed{false};

int register_path(const std::string& p) {
  if (p.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_slots[i].path, p.c_str(), p.size() + 1);
      g_slots[i].state.store(2);
      return i;
    }
  }
  return -1;  // table full: the file is still removed on the normal error path
}

void unregister(int slot) {
  if (slot >= 0) g_slots[slot].state.store(0);
}

void write_stderr(const char* s) {
  const std::size_t n = std::strlen(s);
  [[maybe_unused]] ssize_t w = ::write(2, s, n);
}

extern "C" void on_interrupt(int sig) {
  int removed = 0;
  for (auto& s : g_slots)
    if (s.state.load() == 2 && ::unlink(s.path) == 0) ++removed;
  write_stderr(g_program);
  write_stderr(sig == SIGINT ? ": interrupted (SIGINT)" : ": terminated (SIGTERM)");
  write_stderr(removed ? "; partial and finished outputs of this run removed\n" : "; no output written\n");
  ::_exit(128 + sig);
}

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

void check_output_target(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return;
  if (S_ISREG(st.st_mode)) return;
  const char* kind = S_ISDIR(st.st_mode) ? "a directory" : S_ISFIFO(st.st_mode) ? "a FIFO"
                     : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device node"
                     : S_ISSOCK(st.st_mode) ? "a socket" : "not a regular file";
  throw OutputError("output '" + path + "' is " + kind + " (outputs are written only to regular files)");
}

AtomicFile::AtomicFile(const std::string& path, std::size_t fail_after_bytes)
    : path_(path), fail_after_(fail_after_bytes) {
  static std::atomic<unsigned> counter{0};
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (base.empty() || base == "." || base == "..")
    throw OutputError("output path '" + path + "' names a directory, not a file");
  check_output_target(path);
  int err = 0;
  for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
    temp_ = dir + "." + base + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    err = errno;
    if (fd_ < 0 && err != EEXIST) break;
  }
  if (fd_ < 0) throw OutputError(sys_error("cannot create a temporary file next to", path, err));
  slot_ = register_path(temp_);
  buf_.resize(kBufferSize);
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  unregister(slot_);
  slot_ = -1;
  if (!temp_.empty()) ::unlink(temp_.c_str());
}

void AtomicFile::raw_write(const char* p, std::size_t n) {
  while (n > 0) {
    ssize_t w = ::write(fd_, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw OutputError(sys_error("write failed for", path_, errno));
    }
    p += w;
    n -= std::size_t(w);
  }
}

void AtomicFile::flush() {
  if (used_) raw_write(buf_.data(), used_);
  used_ = 0;
}

void AtomicFile::write(const void* data, std::size_t n) {
  if (fd_ < 0 || committed_) throw std::logic_error("AtomicFile: write after commit or external_path");
  if (fail_after_ && total_ + n > fail_after_) {
    // Testing aid: get the partial data onto disk first, then fail like a full disk would.
    const std::size_t part = fail_after_ - total_;
    write(data, part);
    flush();
    throw OutputError("write failed for '" + path_ + "': simulated I/O error");
  }
  total_ += n;
  const char* p = static_cast<const char*>(data);
  if (used_ + n <= buf_.size()) {
    std::memcpy(buf_.data() + used_, p, n);
    used_ += n;
    return;
  }
  flush();
  if (n >= buf_.size()) {
    raw_write(p, n);
  } else {
    std::memcpy(buf_.data(), p, n);
    used_ = n;
  }
}

const std::string& AtomicFile::external_path() {
  if (fd_ >= 0) {
    flush();
    ::close(fd_);
    fd_ = -1;
  }
  external_ = true;
  return temp_;
}

void AtomicFile::commit() {
  if (committed_) return;
  if (external_) {
    fd_ = ::open(temp_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw OutputError(sys_error("cannot reopen the temporary file of", path_, errno));
  } else {
    flush();
  }
  if (::fsync(fd_) != 0) throw OutputError(sys_error("fsync failed for", path_, errno));
  const int rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0) throw OutputError(sys_error("closing failed for", path_, errno));
  check_output_target(path_);  // the target may have been replaced while we wrote
  if (::rename(temp_.c_str(), path_.c_str()) != 0)
    throw OutputError(sys_error("cannot rename the temporary file to", path_, errno));
  committed_ = true;
  // From here the finished file is this run's: an interrupt before the run ends removes it.
  unregister(slot_);
  slot_ = g_installed.load() ? register_path(path_) : -1;
  const int dfd = ::open(directory_of(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);  // best effort: some file systems refuse fsync on directories
    ::close(dfd);
  }
}

void write_file_atomically(const std::string& path, std::string_view text) {
  AtomicFile f(path);
  f.write(text);
  f.commit();
}

void install_interrupt_cleanup(const char* program) {
  g_program = program;
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::signal(SIGXFSZ, SIG_IGN);
  g_installed.store(true);
}

}  // namespace hulk
