// HexMesh construction: node deduplication on exact lattice coordinates, first-use numbering.
#include "hulk/hexmesh/hexmesh.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

namespace hulk {

HexMesh::HexMesh(const Forest& forest, std::span<const std::int32_t> material,
                 std::span<const std::uint8_t> keep, std::vector<Material> materials, unsigned threads)
    : forest_(forest) {
  build(material, keep, std::move(materials), threads);
}

HexMesh::HexMesh(Forest&& forest, std::span<const std::int32_t> material,
                 std::span<const std::uint8_t> keep, std::vector<Material> materials, unsigned threads)
    : forest_(std::move(forest)) {
  build(material, keep, std::move(materials), threads);
}

void HexMesh::build(std::span<const std::int32_t> material, std::span<const std::uint8_t> keep,
                    std::vector<Material> materials, unsigned threads) {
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
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t c = leaf_cell_[i];
    if (c == kNoCell) continue;
    cell_leaf_[c] = std::uint32_t(i);
    material_[c] = material[i];
    level_[c] = f[i].level;
  }
  number_nodes(threads);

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
