// The per-cell step of the conforming conversion, run on disjoint ranges of cells in parallel:
// each range gives a part whose new nodes are numbered locally, merged in cell order after.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "hulk/hexmesh/conforming.hpp"
#include "node_table.hpp"

namespace hulk::detail {

using LatticePoint = std::array<std::uint32_t, 3>;

// What every range reads (shared, never written while the parts are built).
struct ConformingInput {
  const HexMesh& mesh;
  // Every leaf corner, dropped leaves' included, to its hex-mesh node (ids >= the hex mesh's
  // node count for corners that only dropped leaves have).
  const NodeTable& corners;
  const std::vector<std::uint8_t>& level;       // per corner: the finest level of the leaves at it
  const std::vector<std::uint8_t>& transition;  // per cell: has hanging nodes
  const std::vector<std::uint8_t>& contact;     // per cell: bit f, a leaf across face f is dropped or of another material
};

// The elements of a range of cells. Node ids below the hex mesh's node count are final; an id
// original + i stands for points[i], a new node of this part (in first-use order).
struct ConformingPart {
  std::vector<ElementType> type;
  std::vector<std::uint32_t> conn, source;
  std::array<std::vector<ElementSide>, 6> box;  // element = index in this part
  std::vector<ElementSide> dropped;
  std::vector<InterfaceSide> interfaces;
  std::vector<LatticePoint> points;
  std::vector<std::uint8_t> centre;  // per point: a cell centre (used by this cell alone)
  std::size_t transition_cells = 0;
};

// Cells [begin, end) of in.mesh, in order: hexes, or the split of a transition cell.
void convert_cells(const ConformingInput& in, std::size_t begin, std::size_t end, ConformingPart& part);

// Classification of cell c: whether it has hanging nodes, and its contact bits.
bool has_hanging_nodes(const ConformingInput& in, std::size_t c);
std::uint8_t contact_faces(const HexMesh& mesh, std::size_t c);

}  // namespace hulk::detail
