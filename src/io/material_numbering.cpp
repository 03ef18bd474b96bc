// Positive material numbers for formats that need them (see material_numbering.hpp).
#include "hulk/io/material_numbering.hpp"

#include <algorithm>

#include "hulk/hexmesh/hexmesh.hpp"

namespace hulk::io {

PositiveMaterialIds::PositiveMaterialIds(const HexMesh& mesh) {
  std::int64_t next = 0;
  for (const Material& m : mesh.materials()) next = std::max<std::int64_t>(next, m.id);
  for (const Material& m : mesh.materials())  // sorted by id
    if (m.id < 1) moved_.push_back({m.id, ++next});
}

std::int64_t PositiveMaterialIds::operator()(std::int32_t id) const {
  if (id >= 1) return id;
  for (const auto& [from, to] : moved_)
    if (from == id) return to;
  return id;  // not in the table: cannot happen for a mesh's own cells
}

std::vector<std::string> PositiveMaterialIds::describe(const HexMesh& mesh) const {
  std::vector<std::string> out;
  for (const auto& [from, to] : moved_)
    out.push_back("material " + std::to_string(from) + " (" + mesh.material_name(from) + ") -> " +
                  std::to_string(to));
  return out;
}

}  // namespace hulk::io
