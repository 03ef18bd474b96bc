#include "hulk/io/mfem.hpp"

#include <stdexcept>

namespace hulk::io {

void write_mfem(const std::string& path, const HexMesh&, const WriteOptions&) {
  throw std::runtime_error("mfem writer not implemented yet: " + path);
}

}  // namespace hulk::io
