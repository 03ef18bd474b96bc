// libFuzzer target: the ply reader (see fuzz_targets.hpp).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hulk::fuzz::run_target("ply", data, size);
  return 0;
}
