// Mesh digest: a compact, canonical summary of a hexahedral mesh's cells, independent of node
// numbering, corner order and cell order, so two implementations' outputs can be checked
// against a stored reference without keeping the meshes.
//
//   {"hulk_digest": 1, "key": "lattice", "cells": 4096, "box": [xmin,ymin,zmin,xmax,ymax,zmax],
//    "lattice": [nx, ny, nz], "edges": {"1": 3584, "2": 512},
//    "materials": [{"material": 1, "cells": 2048, "volume": 1.5e9}, ...],
//    "hash": "fnv1a64:0123456789abcdef"}
//
// key "lattice": cells are put on the integer lattice of their union box and smallest cell size
// (find_lattice, tolerance 0.1 of that cell, so single-precision rounding of the points does not
// change the digest); the hash is 64-bit FNV-1a over "hulk-digest-1", nx, ny, nz (uint64 LE), then
// per cell in (low corner, size) lexicographic order: x, y, z, sx, sy, sz (uint32 LE) and the
// material (int32 LE). Volumes are exact lattice counts times the lattice cell volume. "edges":
// cells per edge length in lattice units (when all cells are cubes on the lattice).
// key "exact" (no lattice fits): the hash runs over the corner doubles (lo x,y,z, hi x,y,z as
// IEEE-754 bits, uint64 LE) and the material, cells sorted by those doubles.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hulk/compare/compare.hpp"

namespace hulk {

class HexMesh;

nlohmann::json cells_digest(const CellBoxes& cells, double tolerance = 0.1);
nlohmann::json mesh_digest(const HexMesh& mesh);
// Reads a mesh file (VTU, legacy VTK) and digests it.
nlohmann::json file_digest(const std::string& path, const std::string& material_array = "");

// Differences between two digests (empty when they agree): the hash, key, cell counts, lattice,
// per-material cell counts and edge counts exactly; box and volumes to `rel_tol` relative.
std::vector<std::string> digest_differences(const nlohmann::json& expected, const nlohmann::json& actual,
                                            double rel_tol = 1e-9);

// 64-bit FNV-1a, streaming.
struct Fnv1a64 {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void add(const void* data, std::size_t n) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  }
  std::string hex() const;
};

}  // namespace hulk
