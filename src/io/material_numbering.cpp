// Positive material numbers for formats that need them (see material_numbering.hpp).
#include "hulk/io/material_numbering.hpp"

#include <algorithm>

#include "hulk/hexmesh/hexmesh.hpp"

namespace hulk::io {

PositiveMaterialIds::PositiveMaterialIds(const HexMesh& mesh) : PositiveMaterialIds(mesh.materials()) {}

PositiveMaterialIds::PositiveMaterialIds(std::span<const Material> materials) {
  std::int64_t next = 0;
  for (const Material& m : materials) next = std::max<std::int64_t>(next, m.id);
  for (const Material& m : materials)  // sorted by id
    if (m.id < 1) moved_.push_back({m.id, ++next});
}

std::int64_t PositiveMaterialIds::operator()(std::int32_t id) const {
  if (id >= 1) return id;
  for (const auto& [from, to] : moved_)
    if (from == id) return to;
  return id;  // not in the table: cannot happen for a mesh's own cells
}

std::vector<std::string> PositiveMaterialIds::describe(const HexMesh& mesh) const {
  return describe(mesh.materials());
}

std::vector<std::string> PositiveMaterialIds::describe(std::span<const Material> materials) const {
  std::vector<std::string> out;
  for (const auto& [from, to] : moved_)
    out.push_back("material " + std::to_string(from) + " (" + material_name(materials, from) + ") -> " +
                  std::to_string(to));
  return out;
}

}  // namespace hulk::io
