// Legacy VTK (.vtk, version 4.2, BINARY big-endian, DATASET UNSTRUCTURED_GRID).
//
// CELL_DATA holds SCALARS MaterialIDs and level (int). Material names: a dataset FIELD with one
// int array per material, named by the material (characters other than [A-Za-z0-9_.-] encoded
// as %XX as VTK does), holding its id. It is placed between CELL_TYPES and CELL_DATA, where both
// VTK's reader and meshio (field_data[name] == [id]) take it as dataset field data.
//
// WriteOptions::vtk_ascii_3 (--vtk-legacy 3.0) writes the variant deal.II 9.4's GridIn::read_vtk
// reads instead: "# vtk DataFile Version 3.0", ASCII, CELL_DATA SCALARS MaterialID (deal.II's
// name, first), MaterialIDs and level, and no FIELD (deal.II reads FIELD arrays as per-cell data).
// deal.II reads it as a flat coarse mesh: hanging nodes are not connected, use .dealii for FE.
#pragma once
#include <string>

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_vtk(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {});
// Mixed HEX8/PYRAMID5/TET4 cells (VTK types 12, 14, 10), same data.
void write_vtk(const std::string& path, const ConformingMesh& mesh, const WriteOptions& opts = {});

}  // namespace hulk::io
