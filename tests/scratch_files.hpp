// Scratch files of a test executable: one folder per test under the build tree, written as raw
// bytes (reader tests feed hand-made and hostile files).
#pragma once
#include <filesystem>
#include <fstream>
#include <string>

namespace hulk::test {

inline std::filesystem::path scratch_dir(const std::string& test) {
  std::filesystem::path d = std::filesystem::path(HULK_BINARY_DIR) / test;
  std::filesystem::create_directories(d);
  return d;
}

inline std::string write_scratch(const std::string& test, const std::string& name, const std::string& bytes) {
  std::filesystem::path p = scratch_dir(test) / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p.string();
}

}  // namespace hulk::test
