// Helpers shared by the writers: hanging-node detection, material-interface faces, number
// formatting.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "hulk/hexmesh/hexmesh.hpp"

namespace hulk::io::detail {

// A node that lies on the boundary of kept cell `cell` without being one of its corners (a
// hanging node at a level jump). `cell` is the coarsest such cell.
struct HangingNode {
  std::uint32_t node = 0;
  std::uint32_t cell = 0;
};
// Every hanging node once, ordered by node index.
std::vector<HangingNode> hanging_nodes(const HexMesh& mesh);

// Number of face contacts between kept cells of different levels.
std::size_t level_jumps(const HexMesh& mesh);

// A cell face (local face 0..5 = -x,+x,-y,+y,-z,+z) on the side of the lower material id of a
// contact between two different materials; `other` is the material across. Each face once,
// ordered by (material, other, cell, face). A coarse face against four finer cells is one entry
// on the coarse side, four on the fine side.
struct InterfaceFace {
  std::int32_t material = 0, other = 0;
  std::uint32_t cell = 0;
  std::uint8_t face = 0;
};
std::vector<InterfaceFace> material_interfaces(const HexMesh& mesh);

// Faces of kept cells against dropped leaves (the mesh boundary inside the box), each once,
// ordered by (cell, face).
std::vector<BoundaryFace> dropped_faces(const HexMesh& mesh);

// Shortest decimal text that reads back to the same double ("%.17g" when needed).
std::string fmt_double(double v);

}  // namespace hulk::io::detail
