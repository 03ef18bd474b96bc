// The one way every output file is written: data goes to a unique temporary file in the
// target's directory (same file system, so the rename is atomic), is fsync'ed, and is renamed
// into place by commit(); the directory is fsync'ed after the rename. Without commit() the
// temporary is removed. Every failure throws OutputError naming the final path.
#pragma once
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace hulk {

// An output file could not be created, written or renamed into place (CLI exit code 3). Beside
// InputError and ModelError (error.hpp) in meaning; declared with the one output primitive.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class AtomicFile {
 public:
  // Refuses a target that exists and is not a regular file (a device node, FIFO or directory
  // would be replaced by the rename). `fail_after_bytes` (testing aid) simulates an I/O error
  // once that many bytes have been written.
  explicit AtomicFile(const std::string& path, std::size_t fail_after_bytes = 0);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, std::size_t n);
  void write(std::string_view s) { write(s.data(), s.size()); }
  std::size_t bytes_written() const { return total_; }
  // For writers that go through a library opening files by name (Exodus): closes our
  // descriptor and returns the temporary's path, which the library may recreate; commit()
  // then syncs and renames whatever is there.
  const std::string& external_path();
  void commit();
  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_; }

 private:
  void flush();
  void raw_write(const char* p, std::size_t n);
  void discard() noexcept;

  std::string path_, temp_;
  int fd_ = -1;
  int slot_ = -1;  // interrupt-cleanup registration
  bool committed_ = false, external_ = false;
  std::size_t total_ = 0, fail_after_ = 0;
  std::vector<char> buf_;
  std::size_t used_ = 0;
};

// Writes `text` to `path` through an AtomicFile.
void write_file_atomically(const std::string& path, std::string_view text);

// Throws OutputError unless `path` is absent or a regular file (checked before any work).
void check_output_target(const std::string& path);

// Command-line programs call this once: SIGINT and SIGTERM then remove every temporary of an
// AtomicFile still open and every file committed since, print a message and exit 130 / 143;
// SIGXFSZ is ignored, so a file-size limit makes write() fail with EFBIG (an OutputError
// naming the file) instead of killing the process silently.
void install_interrupt_cleanup(const char* program);

}  // namespace hulk
