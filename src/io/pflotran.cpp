#include "hulk/io/pflotran.hpp"

#include <stdexcept>

namespace hulk::io {

void write_pflotran(const std::string& path, const HexMesh&, const WriteOptions&) {
  throw std::runtime_error("pflotran writer not implemented yet: " + path);
}

}  // namespace hulk::io
