// Exodus II (.exo/.e), written through the Exodus II C library (netCDF underneath).
//
// Layout, for MOOSE/libMesh, Cubit, ParaView, meshio and friends:
// - one HEX8 element block per material that has cells: block id = material id (ids must be
//   >= 0), block name = material name; elements are numbered block by block (material order,
//   then cell order), and the element id map gives each element its HexMesh cell index + 1, so
//   ids agree with the other formats; the node id map is node index + 1 (identity);
// - element variables `material` (the id) and `level`, one time step at t = 0 (meshio reads
//   variables, not block names or attributes);
// - node sets and side sets 1..6 named xmin xmax ymin ymax zmin zmax (the box faces); side set 7
//   `dropped_boundary` when cells were dropped (faces of kept cells against dropped ones); with
//   WriteOptions::material_sidesets, one side set per touching material pair A < B (by id) named
//   `A_to_B`, holding the faces of A's cells against B (each face once);
// - QA record (hulk-robust, version, date, time; the date is SOURCE_DATE_EPOCH when set, so
//   builds can be reproducible) and info records (program version, command line, and a note on
//   hanging nodes).
//
// Hanging nodes: Exodus has no notion of them. The file holds the mesh as it is: at a level jump
// the coarse cell's face meets four finer faces, whose extra nodes are not connected to the
// coarse cell, so the mesh is non-conforming there. Exodus/MOOSE take it as given (finite-volume
// style use is fine; continuous finite elements need constraints the file cannot express). The
// info records give the number of hanging nodes.
//
// The file is written under a temporary name in the same directory and renamed into place.
#pragma once
#include <cstdint>
#include <span>
#include <string>

#include "hulk/hexmesh/hexmesh.hpp"

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_exodus(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {});
// Conforming mixed mesh: one block per (element type, material), types in the order HEX8,
// PYRAMID, TETRA and materials by id within a type. Block id = material id + t * K with t = 0
// (HEX8), 1 (PYRAMID), 2 (TETRA) and K = exodus_block_stride (the smallest power of ten above
// the largest material id, at least 10; materials 1..5 give HEX8 1..5, PYRAMID 11..15,
// TETRA 21..25); block names `<material>`, `<material>_pyramid5`, `<material>_tet4`. The
// `material` variable holds the material id in every block. Side sets as above, on quads and
// triangles (Exodus side numbers of each element type); element ids = element index + 1.
void write_exodus(const std::string& path, const ConformingMesh& mesh, const WriteOptions& opts = {});
std::int64_t exodus_block_stride(std::span<const Material> materials);

// Exodus HEX8 side number (1..6) of a local face 0..5 (-x,+x,-y,+y,-z,+z).
inline constexpr int kExodusHexSide[6] = {4, 2, 1, 3, 5, 6};

}  // namespace hulk::io
