// Legacy VTK (.vtk, version 4.2, BINARY big-endian, DATASET UNSTRUCTURED_GRID).
//
// CELL_DATA holds SCALARS MaterialIDs and level (int). Material names: a dataset FIELD with one
// int array per material, named by the material (characters other than [A-Za-z0-9_.-] encoded
// as %XX as VTK does), holding its id. It is placed between CELL_TYPES and CELL_DATA, where both
// VTK's reader and meshio (field_data[name] == [id]) take it as dataset field data.
#pragma once
#include <string>

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_vtk(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {});

}  // namespace hulk::io
