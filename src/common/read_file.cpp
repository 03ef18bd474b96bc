#include "hulk/common/read_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "hulk/common/error.hpp"

namespace hulk {

std::string read_regular_file(const std::string& path, const std::string& what, std::size_t max_bytes) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; regular files ignore the flag.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(path + ": cannot open " + what + ": " + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st;
  if (::fstat(fd, &st) != 0) throw InputError(path + ": cannot stat " + what + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw InputError(path + ": " + what + " is not a regular file");
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size > max_bytes)
    throw InputError(path + ": " + what + " of " + std::to_string(size) + " bytes exceeds the limit of " +
                     std::to_string(max_bytes));
  std::string buf(size, '\0');
  std::size_t got = 0;
  while (got < size) {
    const ssize_t r = ::read(fd, buf.data() + got, size - got);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw InputError(path + ": read error in " + what + ": " + std::strerror(errno));
    if (r == 0) break;  // shrank while reading
    got += static_cast<std::size_t>(r);
  }
  buf.resize(got);
  return buf;
}

}  // namespace hulk
