#pragma once
#include <string>

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_gmsh(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {},
                bool binary = false);

}  // namespace hulk::io
