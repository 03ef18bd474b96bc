// One material numbering in every format. A cell's material id is written as itself wherever
// the format can hold it (VTU/VTK MaterialIDs, Exodus block id and `material`, PFLOTRAN, deal.II).
// Formats whose ids must be >= 1 (Gmsh physical tags, MFEM attributes, TOUGH ROCKS numbers,
// GRDECL region numbers) keep every id >= 1 unchanged and give the ids < 1 (the background, 0)
// the numbers after the largest id, in id order: materials 0 (background), 1..5 become tags
// 6, 1..5. Each such writer lists the ids it moved in its file's comments.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace hulk {
class HexMesh;
struct Material;
}

namespace hulk::io {

class PositiveMaterialIds {
 public:
  // Over the mesh's material table (every id a cell uses, plus the named ones).
  explicit PositiveMaterialIds(const HexMesh& mesh);
  // Over a material table sorted by id (HexMesh::materials(), ConformingMesh::materials()).
  explicit PositiveMaterialIds(std::span<const Material> materials);
  std::int64_t operator()(std::int32_t id) const;
  // (material id, number written) for the ids that are not written as themselves.
  const std::vector<std::pair<std::int32_t, std::int64_t>>& moved() const { return moved_; }
  // One line per moved id, "material 0 (background) -> 6", for file comments.
  std::vector<std::string> describe(const HexMesh& mesh) const;
  std::vector<std::string> describe(std::span<const Material> materials) const;

 private:
  std::vector<std::pair<std::int32_t, std::int64_t>> moved_;
};

}  // namespace hulk::io
