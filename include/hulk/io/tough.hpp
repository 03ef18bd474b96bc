// TOUGH MESH file (TOUGH2/TOUGH3/iTOUGH2 fixed-format ELEME and CONNE blocks).
//
// ELEME, one 80-column record per cell:  cols 1-5 name, 16-20 material (MA1+MA2), 21-30 VOLX,
//   51-60/61-70/71-80 X Y Z of the centre (AHTX, PMX blank).
// CONNE, one record per pair of face-adjacent cells (four for a coarse face against four finer
//   ones): cols 1-5 and 6-10 the two names (low side first along the axis), 26-30 ISOT (1, 2, 3 =
//   x, y, z permeability direction), 31-40 D1, 41-50 D2 (distances of the two centres to the
//   interface along the axis), 51-60 AREAX, 61-70 BETAX (cos of the angle between gravity, -z,
//   and the line from element 1 to 2: -1 for z connections, 0 otherwise).
// Each block ends with a blank record.
// Names: 5 characters, [A-Z][0-9A-Z][0-9A-Z] + two digits, cell c -> name in cell order (so at
//   most 26*36*36*100 = 3,369,600 cells; more throws ModelError).
// Material: the material name when every material name has 1..5 characters without blanks and
//   they are unique, else the ROCKS sequence number "   NN" = the material id (ids < 1, the
//   background 0, take the numbers after the largest id, see material_numbering.hpp; <= 99), so
//   ROCKS entry k must be the rock of material k. The ELEME keyword record says which (TOUGH
//   reads its first five columns only), e.g. "ELEME -- MAT = material id (ROCKS number)".
// Reals are the most precise text that fits 10 columns and always carry a decimal point (an E10.4
//   field without one would be scaled by 1e-4), so about 7 significant digits.
#pragma once
#include <string>

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_tough(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {});
// The 5-character TOUGH element name of cell c.
std::string tough_name(std::size_t c);

}  // namespace hulk::io
