#include "hulk/io/gmsh.hpp"

#include <stdexcept>

namespace hulk::io {

void write_gmsh(const std::string& path, const HexMesh&, const WriteOptions&, bool) {
  throw std::runtime_error("gmsh writer not implemented yet: " + path);
}

}  // namespace hulk::io
