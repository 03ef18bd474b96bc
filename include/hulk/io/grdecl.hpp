// Eclipse GRDECL corner-point grid (.grdecl) for reservoir simulators (Eclipse, OPM Flow,
// tNavigator, ResInsight, pyvista.read_grdecl): SPECGRID, COORD, ZCORN, ACTNUM and the material
// id as an integer keyword (WriteOptions::grdecl_keyword, default SATNUM; 1-8 characters
// [A-Z0-9_], starting with a letter), holding the material id (region numbers are >= 1: ids < 1,
// the background 0, take the numbers after the largest id; comment lines list them all).
//
// Only for a plain structured grid: every root cell refined to the same level, no cell dropped
// (--strategy uniform with zero cycles, or --max-level 0); anything else throws ModelError.
// Eclipse's vertical axis points down: ZCORN holds depths = -z, layer k = 1 is the top layer, and
// cells run i (x) fastest, then j (y), then k (downward). All cells are active (ACTNUM 1).
#pragma once
#include <string>

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_grdecl(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {});

}  // namespace hulk::io
