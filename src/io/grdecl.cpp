#include "hulk/io/grdecl.hpp"

#include <stdexcept>

namespace hulk::io {

void write_grdecl(const std::string& path, const HexMesh&, const WriteOptions&) {
  throw std::runtime_error("grdecl writer not implemented yet: " + path);
}

}  // namespace hulk::io
