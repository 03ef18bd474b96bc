// Gmsh MSH 4.1 (.msh), ASCII or binary (little endian, 8-byte size_t), as read by Gmsh, deal.II,
// MOOSE/libMesh, meshio, DUNE and others.
//
// - one volume entity per material (entity tags 1..k in id order) with one physical volume
//   group, named after the material in $PhysicalNames; physical tag = material id (tags are
//   positive: ids < 1, the background 0, get the numbers after the largest id, see
//   material_numbering.hpp; a $Comments section at the end says which);
// - six surface entities 1..6 with physical surface groups 1..6 named xmin xmax ymin ymax zmin
//   zmax holding the box faces as quads (outward, counter-clockwise); a seventh group
//   `dropped_boundary` when cells were dropped;
// - hexahedra (type 5, same corner order as VTK) with element tag = cell index + 1; quads follow;
// - all nodes in one node block of volume entity 1, node tag = node index + 1.
// Hanging nodes are ordinary nodes (the mesh is non-conforming at level jumps).
#pragma once
#include <cstdint>
#include <span>
#include <string>

#include "hulk/hexmesh/hexmesh.hpp"

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_gmsh(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {},
                bool binary = false);
// Mixed mesh: per material one volume entity holding a block per element type (hexahedra 5,
// pyramids 7, tetrahedra 4, VTK corner orders); boundary surfaces hold quads (3) and triangles
// (2). Element tag = element index + 1.
void write_gmsh(const std::string& path, const ConformingMesh& mesh, const WriteOptions& opts = {},
                bool binary = false);
// Physical tag used for a material id (see above).
int gmsh_physical_tag(const HexMesh& mesh, std::int32_t material_id);
int gmsh_physical_tag(std::span<const Material> materials, std::int32_t material_id);

}  // namespace hulk::io
