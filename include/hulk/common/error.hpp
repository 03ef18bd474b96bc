// Error types: every message names the file, the solid and the defect.
#pragma once
#include <stdexcept>
#include <string>

namespace hulk {

// A file could not be read or parsed (CLI exit code 2).
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The input was read but is not usable for the requested job (CLI exit code 1).
struct ModelError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace hulk
