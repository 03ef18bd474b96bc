// Conforming hex-dominant mesh from a balanced forest: cells without hanging nodes stay HEX8,
// cells with hanging nodes on their boundary become pyramids and tetrahedra around a new
// centre node, with face splits that depend on the face alone (see docs/CONFORMING.md).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hulk/common/geometry.hpp"
#include "hulk/hexmesh/hexmesh.hpp"

namespace hulk {

enum class ElementType : std::uint8_t { Hex8 = 0, Pyramid5 = 1, Tet4 = 2 };
inline constexpr int kElementTypes = 3;
inline constexpr int kElementNodes[kElementTypes] = {8, 5, 4};
inline constexpr const char* kElementTypeName[kElementTypes] = {"HEX8", "PYRAMID5", "TET4"};
// VTK cell types (VTK_HEXAHEDRON, VTK_PYRAMID, VTK_TETRA); Gmsh uses the same corner orders.
inline constexpr int kVtkCellType[kElementTypes] = {12, 14, 10};

// Local corner order, VTK's (positive volume):
// - HEX8 as kHexCorner;
// - PYRAMID5: base 0-1-2-3 counter-clockwise seen from the apex 4;
// - TET4: 0-1-2 counter-clockwise seen from 3.
// Local faces, outward, numbered as Exodus numbers sides minus one:
// - HEX8: kHexFace (Exodus side = kExodusHexSide);
// - PYRAMID5: 0..3 the triangles (0,1,4) (1,2,4) (2,3,4) (3,0,4), 4 the base (0,3,2,1);
// - TET4: (0,1,3) (1,2,3) (0,3,2) (0,2,1).
inline constexpr int kPyramidFace[5][4] = {{0, 1, 4, -1}, {1, 2, 4, -1}, {2, 3, 4, -1},
                                           {3, 0, 4, -1}, {0, 3, 2, 1}};
inline constexpr int kTetFace[4][3] = {{0, 1, 3}, {1, 2, 3}, {0, 3, 2}, {0, 2, 1}};
inline constexpr int kPyramidBase = 4;  // the face a transition pyramid has on its cell's face
inline constexpr int kTetBase = 3;      // likewise for a transition tetrahedron

// A face of an element on the mesh boundary or on a material interface.
struct ElementSide {
  std::uint32_t element = 0;
  std::uint8_t side = 0;  // local face (above)
};
// An element face on the lower-id side of a contact between materials `material` < `other`.
struct InterfaceSide {
  std::int32_t material = 0, other = 0;
  std::uint32_t element = 0;
  std::uint8_t side = 0;
};

struct ConformingStats {
  std::size_t transition_cells = 0;                // hexes split into pyramids and tets
  std::array<std::size_t, kElementTypes> count{};  // elements by type
  std::size_t added_nodes = 0;                     // cell centres and face centres
  // Scaled Jacobian (see scaled_jacobian) over the pyramids and tets; 1 and 1 when none.
  double min_scaled_jacobian = 1, max_scaled_jacobian = 1;
  double seconds = 0;      // wall time of the conversion
  double cpu_seconds = 0;  // CPU time of the process during it (all threads)
};

class ConformingMesh {
 public:
  std::size_t num_nodes() const { return nodes_.size(); }
  std::size_t num_cells() const { return type_.size(); }  // elements, all types
  const std::vector<Vec3>& nodes() const { return nodes_; }
  const std::vector<std::array<std::uint32_t, 3>>& node_lattice() const { return node_lattice_; }
  // Nodes [0, original_nodes()) are the hex mesh's, in its order; new nodes follow.
  std::size_t original_nodes() const { return original_nodes_; }

  ElementType type(std::size_t e) const { return type_[e]; }
  const std::vector<ElementType>& types() const { return type_; }
  std::span<const std::uint32_t> element(std::size_t e) const {
    return {conn_.data() + offset_[e], conn_.data() + offset_[e + 1]};
  }
  const std::vector<std::uint32_t>& connectivity() const { return conn_; }
  // offset_[e] = start of element e in connectivity(); size num_cells() + 1.
  const std::vector<std::uint64_t>& offsets() const { return offset_; }
  const std::vector<std::int32_t>& material() const { return material_; }
  const std::vector<std::uint8_t>& level() const { return level_; }
  // The hex-mesh cell each element came from.
  const std::vector<std::uint32_t>& source_cell() const { return source_; }
  const std::vector<Material>& materials() const { return materials_; }
  std::string material_name(std::int32_t id) const;
  const Box3& box() const { return box_; }
  std::array<std::uint32_t, 3> lattice_extent() const { return extent_; }

  // Element faces on box side s (0..5 = xmin..zmax), ordered by element.
  const std::vector<ElementSide>& box_sides(int s) const { return box_sides_[s]; }
  // Element faces against dropped leaves, ordered by element.
  const std::vector<ElementSide>& dropped_sides() const { return dropped_; }
  // Ordered by (material, other, element, side).
  const std::vector<InterfaceSide>& interface_sides() const { return interfaces_; }
  const ConformingStats& stats() const { return stats_; }

 private:
  friend class ConformingBuilder;
  friend ConformingMesh make_conforming(const HexMesh&, unsigned, std::size_t);
  std::vector<Vec3> nodes_;
  std::vector<std::array<std::uint32_t, 3>> node_lattice_;
  std::size_t original_nodes_ = 0;
  std::vector<ElementType> type_;
  std::vector<std::uint64_t> offset_{0};
  std::vector<std::uint32_t> conn_;
  std::vector<std::int32_t> material_;
  std::vector<std::uint8_t> level_;
  std::vector<std::uint32_t> source_;
  std::vector<Material> materials_;
  Box3 box_;
  std::array<std::uint32_t, 3> extent_{};
  std::array<std::vector<ElementSide>, 6> box_sides_;
  std::vector<ElementSide> dropped_;
  std::vector<InterfaceSide> interfaces_;
  ConformingStats stats_;
};

// The conforming mesh of `mesh` (whose forest must be 2:1 balanced, by faces or by vertices).
// Pure function of the hex mesh: node and element order depend neither on `threads` nor on
// `cells_per_range`, the size of the ranges of cells converted in parallel (0: chosen from the
// thread count; tests vary it).
ConformingMesh make_conforming(const HexMesh& mesh, unsigned threads = 1, std::size_t cells_per_range = 0);

// Scaled Jacobian of an element (corners in the order above): the minimum over its corners of
// the determinant of the unit edge vectors leaving that corner (for a pyramid's base corners
// and a tet's corners, times sqrt(2) so the regular tet and the pyramid with equilateral
// triangles score 1; capped at 1). 1 for a cube, <= 0 for inverted or degenerate elements.
double scaled_jacobian(ElementType type, std::span<const Vec3> corners);

// Six times the signed volume of a tetrahedron, exactly, on integer lattice points.
__int128 orient_lattice(const std::array<std::uint32_t, 3>& a, const std::array<std::uint32_t, 3>& b,
                        const std::array<std::uint32_t, 3>& c, const std::array<std::uint32_t, 3>& d);

}  // namespace hulk
