#pragma once
#include <string>

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_pflotran(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {});

}  // namespace hulk::io
