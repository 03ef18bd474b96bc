#pragma once
#include <string>

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_mfem(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {});

}  // namespace hulk::io
