// HexMesh construction: node deduplication on exact lattice coordinates, first-use numbering.
#include "hulk/hexmesh/hexmesh.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

#include "node_table.hpp"

namespace hulk {


HexMesh::HexMesh(const Forest& forest, std::span<const std::int32_t> material,
                 std::span<const std::uint8_t> keep, std::vector<Material> materials)
    : forest_(forest) {
  build(material, keep, std::move(materials));
}

HexMesh::HexMesh(Forest&& forest, std::span<const std::int32_t> material,
                 std::span<const std::uint8_t> keep, std::vector<Material> materials)
    : forest_(std::move(forest)) {
  build(material, keep, std::move(materials));
}

void HexMesh::build(std::span<const std::int32_t> material, std::span<const std::uint8_t> keep,
                    std::vector<Material> materials) {
  const Forest& f = forest_;
  const std::size_t n = f.size();
  if (material.size() != n) throw std::invalid_argument("HexMesh: one material per leaf needed");
  if (!keep.empty() && keep.size() != n)
    throw std::invalid_argument("HexMesh: keep mask size does not match the leaves");

  leaf_cell_.assign(n, kNoCell);
  std::size_t cells = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (keep.empty() || keep[i]) leaf_cell_[i] = std::uint32_t(cells++);
  cell_leaf_.resize(cells);
  material_.resize(cells);
  level_.resize(cells);
  conn_.resize(8 * cells);

  detail::NodeTable table(cells + cells / 4 + 64);
  nodes_.reserve(cells + cells / 4 + 64);
  node_lattice_.reserve(cells + cells / 4 + 64);
  // The table is far bigger than the caches: prefetch the slots of a leaf a few steps ahead.
  constexpr std::size_t kAhead = 6;
  auto prefetch_leaf = [&](std::size_t i) {
    const Octant& o = f[i];
    const std::uint32_t s = f.edge(o.level);
    for (int k = 0; k < 8; ++k)
      table.prefetch(o.x + kHexCorner[k][0] * s, o.y + kHexCorner[k][1] * s,
                     o.z + kHexCorner[k][2] * s);
  };
  for (std::size_t i = 0; i < std::min(n, kAhead); ++i) prefetch_leaf(i);
  for (std::size_t i = 0; i < n; ++i) {
    if (i + kAhead < n) prefetch_leaf(i + kAhead);
    const std::uint32_t c = leaf_cell_[i];
    if (c == kNoCell) continue;
    cell_leaf_[c] = std::uint32_t(i);
    material_[c] = material[i];
    const Octant& o = f[i];
    level_[c] = o.level;
    const std::uint32_t s = f.edge(o.level);
    for (int k = 0; k < 8; ++k) {
      const std::uint32_t x = o.x + kHexCorner[k][0] * s, y = o.y + kHexCorner[k][1] * s,
                          z = o.z + kHexCorner[k][2] * s;
      bool fresh;
      const std::uint32_t id = table.get(x, y, z, std::uint32_t(nodes_.size()), fresh);
      if (fresh) {
        nodes_.push_back(f.lattice_point(x, y, z));
        node_lattice_.push_back({x, y, z});
      }
      conn_[8 * std::size_t(c) + k] = id;
    }
    for (int face = 0; face < 6; ++face)
      if (f.on_boundary(i, face)) boundary_.push_back({c, std::uint8_t(face)});
  }

  // Material table: sorted by id, every id used by a cell present, names unique and non-empty.
  std::map<std::int32_t, std::string> names;
  for (auto& m : materials) names[m.id] = m.name;  // later entries win
  for (std::int32_t id : std::set<std::int32_t>(material_.begin(), material_.end()))
    names.emplace(id, std::string());
  std::set<std::string> used;
  for (auto& [id, name] : names) {
    std::string nm = name.empty() ? "material_" + std::to_string(id) : name;
    if (used.count(nm)) nm += "_" + std::to_string(id);
    used.insert(nm);
    materials_.push_back({id, nm});
  }
}

std::string material_name(std::span<const Material> table, std::int32_t id) {
  auto it = std::lower_bound(table.begin(), table.end(), id,
                             [](const Material& m, std::int32_t v) { return m.id < v; });
  return it != table.end() && it->id == id ? it->name : std::string();
}

std::string HexMesh::material_name(std::int32_t id) const { return hulk::material_name(materials_, id); }

double HexMesh::face_area(std::size_t c, int face) const {
  const Box3 b = cell_box(c);
  const int a = face / 2, u = (a + 1) % 3, v = (a + 2) % 3;
  return (b.hi[u] - b.lo[u]) * (b.hi[v] - b.lo[v]);
}

FaceConnection HexMesh::connection(std::size_t fine, int face, std::size_t other) const {
  const Box3 b = forest_.cell_box(fine);
  const int a = face / 2, u = (a + 1) % 3, v = (a + 2) % 3;
  FaceConnection fc;
  const std::uint32_t cf = leaf_cell_[fine], co = leaf_cell_[other];
  fc.axis = std::uint8_t(a);
  if (face & 1) {
    fc.low = cf, fc.high = co;
  } else {
    fc.low = co, fc.high = cf;
  }
  if (fc.low == kNoCell) fc.low = FaceConnection::kNone;
  if (fc.high == kNoCell) fc.high = FaceConnection::kNone;
  fc.area = (b.hi[u] - b.lo[u]) * (b.hi[v] - b.lo[v]);
  fc.centre[a] = (face & 1) ? b.hi[a] : b.lo[a];
  fc.centre[u] = 0.5 * (b.lo[u] + b.hi[u]);
  fc.centre[v] = 0.5 * (b.lo[v] + b.hi[v]);
  return fc;
}

std::vector<FaceConnection> HexMesh::face_connections(bool include_dropped) const {
  std::vector<FaceConnection> out;
  out.reserve(3 * num_cells());
  for_each_face_connection([&](const FaceConnection& c) { out.push_back(c); }, include_dropped);
  return out;
}

}  // namespace hulk
