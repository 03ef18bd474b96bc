// PFLOTRAN explicit unstructured grid (GRID TYPE UNSTRUCTURED_EXPLICIT file.uge) plus a material
// file for STRATA.
//
// file.uge:   CELLS n            then n lines  id x y z volume          (ids 1-based = cell + 1)
//             CONNECTIONS m      then m lines  id1 id2 x y z area       (face centre and area)
// Every pair of face-adjacent kept cells is one connection; a coarse face against four finer
// cells gives four connections (the fine faces), so hanging nodes need nothing special.
// Materials: `<file without .uge>_materials.txt`, one line "cell_id material_id" per cell.
// PFLOTRAN reads a STRATA material FILE whose name lacks ".h5" as exactly this ASCII layout
// (SubsurfReadMaterialIDsFromFile); use it as  STRATA / FILE name_materials.txt / END.
// PFLOTRAN treats material id 0 as inactive; negative ids are rejected with ModelError.
// Numbers are shortest round-trip decimals. Both files are written atomically.
#pragma once
#include <string>

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_pflotran(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {});
// The material file written next to a .uge file.
std::string pflotran_material_path(const std::string& uge_path);

}  // namespace hulk::io
