// Whole-file input for the readers: only regular files (a FIFO without a writer would block
// open(), a directory or device has no meaningful size), read in one go.
#pragma once
#include <cstddef>
#include <string>

namespace hulk {

// The bytes of `path`; throws InputError naming the file and `what` (e.g. "manifest") when it
// is missing, not a regular file, larger than `max_bytes`, or cannot be read.
std::string read_regular_file(const std::string& path, const std::string& what,
                              std::size_t max_bytes = std::size_t(1) << 40);

}  // namespace hulk
