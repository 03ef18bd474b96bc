// Mesh comparison by cell geometry, independent of node numbering, corner order and cell order.
//
// Every hexahedron is reduced to its axis-aligned box. Cells are then put on a common integer
// lattice recovered from the coordinates (origin = the union box, spacing = the smallest cell
// size), when all coordinates round to it within a tolerance; otherwise they are matched by the
// exact doubles of their corners. On a lattice of power-of-two cubes (every octree mesh) each
// cell is an interval of the Morton curve, and one merge of the two sorted lists finds equal
// cells, cells of one mesh covering several of the other, and regions only one mesh covers.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "hulk/common/geometry.hpp"

namespace hulk {

class HexMesh;
namespace io {
struct ReadMesh;
}

// Cells as boxes with a material: what comparison and digests work on.
struct CellBoxes {
  std::string source;           // file name or a label
  std::vector<Box3> box;
  std::vector<std::int32_t> material;
  std::string material_array;   // name of the material array read ("" = none)
  bool float32_points = false;
  std::size_t skipped_cells = 0;  // non-hexahedral cells ignored by the reader
  std::size_t size() const { return box.size(); }
};

// Straight from the mesh (the boxes equal the written node coordinates bit for bit).
CellBoxes cell_boxes(const HexMesh& mesh, std::string source = "mesh");
// From a file read by io::read_mesh. Throws InputError when a hexahedron is not an axis-aligned
// box (its 8 corners must take both extreme values on every axis) or is degenerate.
CellBoxes cell_boxes(const io::ReadMesh& mesh);
// Reads a mesh file (io::read_mesh) and converts it.
CellBoxes read_cell_boxes(const std::string& path, const std::string& material_array = "");

// An integer lattice the cells' corners sit on: corner coordinate along axis a is
// origin[a] + i * extent[a] / n[a] for an integer 0 <= i <= n[a].
struct Lattice {
  bool ok = false;
  Box3 box;                        // union box of the cells (origin = box.lo)
  std::array<std::uint64_t, 3> n{};  // lattice intervals per axis
  double max_deviation = 0;        // largest |index - rounded index| seen, in lattice units
  std::string why_not;             // when !ok: why the cells are not on a lattice
  Vec3 spacing() const;
};

// The finest lattice (spacing = smallest cell size per axis) fitting every cell of `sets` with
// rounding deviation <= tolerance (in lattice units); ok = false if there is none.
Lattice find_lattice(const std::vector<const CellBoxes*>& sets, double tolerance);

struct CompareOptions {
  double tolerance = 0.1;   // lattice rounding tolerance, in units of the smallest cell
  bool exact = false;       // match by exact corner doubles only (no lattice)
  std::size_t examples = 10;  // differences listed individually, per kind
  unsigned threads = 2;     // sorting
};

struct VolumeCount {
  std::size_t cells = 0;
  double volume = 0;
};

struct Difference {
  std::string kind;  // "material", "size", "only_a", "only_b"
  Box3 box;          // the region (for "size": the coarser cell)
  std::int32_t a_material = 0, b_material = 0;
  std::uint64_t a_edge = 0, b_edge = 0;  // cell edges in lattice units (0: no cell there)
};

struct CompareResult {
  bool identical = false;
  // "lattice" (corners on the lattice to 1e-6 of the smallest cell), "lattice-tolerant" (within
  // the tolerance, e.g. single-precision points) or "exact" (corner doubles, no lattice).
  std::string mode;
  // "full": covering analysis (Morton merge); "identical-cells-only": cells are matched only
  // when equal (no lattice, or cells that are not power-of-two cubes on it).
  std::string coverage;
  std::string note;  // why coverage is not full
  Lattice lattice;
  double tolerance = 0;
  std::size_t cells_a = 0, cells_b = 0;
  std::size_t matched = 0;              // cells equal in both (any material)
  VolumeCount material_changed;         // matched cells whose material differs
  VolumeCount only_a, only_b;           // cells with no equal cell in the other mesh
  // Split of only_a/only_b (full coverage only): refined = covered by several finer cells of
  // the other mesh, coarsened = inside a coarser cell of the other mesh, uncovered = no cell of
  // the other mesh overlaps it at all.
  VolumeCount a_refined_in_b, a_coarsened_in_b, a_uncovered;
  VolumeCount b_refined_in_a, b_coarsened_in_a, b_uncovered;
  double a_volume_not_in_b = 0, b_volume_not_in_a = 0;  // volume one mesh covers, the other not
  // Volume where the materials differ, per (A material, B material), over overlapping cells.
  std::map<std::pair<std::int32_t, std::int32_t>, double> material_pairs;
  double material_volume = 0;  // sum of material_pairs
  int max_level_difference = 0;
  double size_volume = 0;      // volume covered by cells of different size in A and B
  Box3 size_box;               // where (empty if none)
  Box3 difference_box;         // every difference (empty if identical)
  std::vector<Difference> examples;
  double seconds = 0;          // matching time (not reading)
};

CompareResult compare_cells(const CellBoxes& a, const CellBoxes& b, const CompareOptions& opts = {});

nlohmann::json to_json(const CompareResult& r, const CellBoxes& a, const CellBoxes& b);
std::string format_compare(const CompareResult& r, const CellBoxes& a, const CellBoxes& b);

}  // namespace hulk
