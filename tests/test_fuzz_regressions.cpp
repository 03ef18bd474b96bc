// Replays every input in tests/fuzz/regressions/TARGET/ through the fuzz target's entry point
// (fuzz/fuzz_targets.hpp): inputs that crashed, over-read, overflowed or allocated without
// bound before their fix. Each must end in a clean InputError/ModelError or a successful read;
// a file named refuse_* must be refused. Under the sanitizer build (.ci/run) an over-read or
// undefined behaviour here halts the suite.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "fuzz/fuzz_targets.hpp"

namespace fs = std::filesystem;

TEST_CASE("fuzz regression inputs are refused cleanly") {
  const fs::path root = fs::path(HULK_SOURCE_DIR) / "tests/fuzz/regressions";
  std::size_t files = 0;
  for (const auto& dir : fs::directory_iterator(root)) {
    if (!dir.is_directory()) continue;
    const std::string target = dir.path().filename().string();
    for (const auto& f : fs::directory_iterator(dir.path())) {
      std::ifstream in(f.path(), std::ios::binary);
      const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      INFO(target << ": " << f.path().filename().string());
      bool read = false;
      REQUIRE_NOTHROW(read = hulk::fuzz::run_target(target, reinterpret_cast<const std::uint8_t*>(data.data()),
                                                    data.size()));
      if (f.path().filename().string().rfind("refuse_", 0) == 0) CHECK_FALSE(read);
      ++files;
    }
  }
  CHECK(files >= 20);
}

TEST_CASE("fuzz seeds in every encoding are read") {
  // The seed generator's meshes (make_seeds.py) must be accepted, or the fuzzers would start
  // from inputs the readers refuse and never reach the decoding paths.
  const fs::path seeds = fs::path(HULK_BINARY_DIR) / "fuzz-seeds";
  fs::remove_all(seeds);
  const std::string cmd = "/usr/bin/python3 " + (fs::path(HULK_SOURCE_DIR) / "tests/fuzz/make_seeds.py").string() +
                          " " + HULK_SOURCE_DIR + " " + seeds.string();
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::size_t n = 0;
  for (const char* target : {"stl", "vtu", "vtk", "manifest", "points", "off", "obj", "ply", "tsurf", "gocad"})
    for (const auto& f : fs::directory_iterator(seeds / target)) {
      if (f.path().filename().string().rfind("regression_", 0) == 0) continue;
      std::ifstream in(f.path(), std::ios::binary);
      const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      INFO(target << ": " << f.path().filename().string());
      CHECK(hulk::fuzz::run_target(target, reinterpret_cast<const std::uint8_t*>(data.data()), data.size()));
      if (std::string(target) == "vtu" || std::string(target) == "vtk") {
        // Two unit hexahedra side by side along x, materials 1 and 2, in every encoding.
        const hulk::io::ReadMesh m = hulk::io::read_mesh(f.path().string());
        REQUIRE(m.num_cells() == 2);
        CHECK(m.material == std::vector<std::int32_t>{1, 2});
        for (int c = 0; c < 2; ++c) {
          double lo = 1e9, hi = -1e9;
          for (int k = 0; k < 8; ++k) {
            lo = std::min(lo, m.points[m.hex[8 * c + k]].x);
            hi = std::max(hi, m.points[m.hex[8 * c + k]].x);
          }
          CHECK(lo == c);
          CHECK(hi == c + 1);
        }
      }
      ++n;
    }
  CHECK(n >= 38);
}
