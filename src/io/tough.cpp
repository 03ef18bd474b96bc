#include "hulk/io/tough.hpp"

#include <stdexcept>

namespace hulk::io {

void write_tough(const std::string& path, const HexMesh&, const WriteOptions&) {
  throw std::runtime_error("tough writer not implemented yet: " + path);
}

}  // namespace hulk::io
