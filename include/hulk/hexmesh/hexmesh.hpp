// Hexahedral mesh from forest leaves: shared nodes (hanging nodes are ordinary nodes), hex8
// connectivity in VTK order, cell fields, boundary faces on the box and face connections.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hulk/forest/forest.hpp"
#include "hulk/common/geometry.hpp"

namespace hulk {

struct Material {
  std::int32_t id = 0;
  std::string name;
};
// Name of material `id` in a table sorted by id; empty when absent.
std::string material_name(std::span<const Material> table, std::int32_t id);

// Local corners of a hex in VTK order (VTK_HEXAHEDRON = 12): unit offsets along x, y, z.
inline constexpr int kHexCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                         {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
// Corners of local face f (0..5 = -x,+x,-y,+y,-z,+z), counter-clockwise seen from outside.
inline constexpr int kHexFace[6][4] = {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4},
                                       {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}};
// Box side names in face order (the Exodus node and side set names).
inline constexpr const char* kBoxSideName[6] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};

// A cell face on the domain box. The box side equals the local face index (a cell's -x face
// can only lie on xmin, and so on).
struct BoundaryFace {
  std::uint32_t cell = 0;
  std::uint8_t face = 0;  // local face = box side, 0..5
};

// Contact between two face-adjacent cells: the face of the finer (or, at equal level, either)
// cell. `low` lies on the low side along `axis`, `high` on the high side. A coarse face against
// four finer cells gives four connections.
struct FaceConnection {
  static constexpr std::uint32_t kNone = 0xffffffffu;  // the other side is a dropped cell
  std::uint32_t low = 0, high = 0;
  std::uint8_t axis = 0;
  double area = 0;
  Vec3 centre;
};

class HexMesh {
 public:
  static constexpr std::uint32_t kNoCell = 0xffffffffu;

  HexMesh() = default;
  // material: per leaf; keep: per leaf (empty = keep all), 0 drops the leaf (--drop-background).
  // materials: id -> name table carried to the writers (ids without a name are allowed).
  // threads: for the node numbering, which is the same for any count (first use in leaf order).
  HexMesh(const Forest& forest, std::span<const std::int32_t> material,
          std::span<const std::uint8_t> keep = {}, std::vector<Material> materials = {}, unsigned threads = 1);
  HexMesh(Forest&& forest, std::span<const std::int32_t> material,
          std::span<const std::uint8_t> keep = {}, std::vector<Material> materials = {}, unsigned threads = 1);

  std::size_t num_cells() const { return material_.size(); }
  std::size_t num_nodes() const { return nodes_.size(); }

  // Node coordinates (origin + i*h on the lattice) and their integer lattice coordinates.
  const std::vector<Vec3>& nodes() const { return nodes_; }
  const std::vector<std::array<std::uint32_t, 3>>& node_lattice() const { return node_lattice_; }
  // 8 node indices per cell, VTK hex order, cell c at [8c, 8c+8).
  const std::vector<std::uint32_t>& connectivity() const { return conn_; }
  std::span<const std::uint32_t, 8> hex(std::size_t c) const {
    return std::span<const std::uint32_t, 8>(conn_.data() + 8 * c, 8);
  }
  const std::vector<std::int32_t>& material() const { return material_; }
  const std::vector<std::uint8_t>& level() const { return level_; }
  // Forest leaf of each cell, and the cell of each leaf (kNoCell if dropped).
  const std::vector<std::uint32_t>& cell_leaf() const { return cell_leaf_; }
  const std::vector<std::uint32_t>& leaf_cell() const { return leaf_cell_; }
  // Material table sorted by id, names made unique and non-empty ("material_<id>").
  const std::vector<Material>& materials() const { return materials_; }
  std::string material_name(std::int32_t id) const;
  // Faces on the six box faces, ordered by cell then face.
  const std::vector<BoundaryFace>& boundary() const { return boundary_; }
  const Forest& forest() const { return forest_; }

  Box3 cell_box(std::size_t c) const { return forest_.cell_box(cell_leaf_[c]); }
  Vec3 cell_centre(std::size_t c) const { return forest_.centre(cell_leaf_[c]); }
  double cell_volume(std::size_t c) const { return forest_.volume(cell_leaf_[c]); }
  double face_area(std::size_t c, int face) const;

  // Every contact between kept face-adjacent cells once, ordered by the finer cell's leaf then
  // face. With include_dropped, contacts between a kept cell and a dropped leaf are reported
  // too, the dropped side being FaceConnection::kNone.
  template <class F>
  void for_each_face_connection(F&& fn, bool include_dropped = false) const;
  std::vector<FaceConnection> face_connections(bool include_dropped = false) const;

 private:
  void build(std::span<const std::int32_t> material, std::span<const std::uint8_t> keep,
             std::vector<Material> materials, unsigned threads);
  void number_nodes(unsigned threads);
  FaceConnection connection(std::size_t fine_leaf, int face, std::size_t other_leaf) const;

  Forest forest_;
  std::vector<Vec3> nodes_;
  std::vector<std::array<std::uint32_t, 3>> node_lattice_;
  std::vector<std::uint32_t> conn_;
  std::vector<std::int32_t> material_;
  std::vector<std::uint8_t> level_;
  std::vector<std::uint32_t> cell_leaf_, leaf_cell_;
  std::vector<Material> materials_;
  std::vector<BoundaryFace> boundary_;
};

template <class F>
void HexMesh::for_each_face_connection(F&& fn, bool include_dropped) const {
  forest_.for_each_face_connection([&](std::size_t fine, int face, std::size_t other) {
    const bool kf = leaf_cell_[fine] != kNoCell, ko = leaf_cell_[other] != kNoCell;
    if ((kf && ko) || (include_dropped && (kf || ko))) fn(connection(fine, face, other));
  });
}

}  // namespace hulk
