// Mesh readers for comparison: VTK XML UnstructuredGrid (.vtu: raw or base64 appended data,
// inline binary, ascii; UInt32/UInt64 headers; vtkZLibDataCompressor; either byte order) and
// legacy VTK (.vtk 2.0-5.1, ASCII or BINARY, CELLS with counts or OFFSETS/CONNECTIVITY).
// Written for files from this tool and from others (meshio, ParaView): only hexahedra (VTK type
// 12) and voxels (11) are taken, other cells are counted and skipped. Every failure throws
// InputError naming the file.
#pragma once
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "hulk/common/geometry.hpp"

namespace hulk {
class HexMesh;
}

namespace hulk::io {

struct ReadMeshOptions {
  // Cell array holding the material. Empty: "MaterialIDs", else the first present of
  // kMaterialFallbacks. A name given here that the file lacks is an error.
  std::string material_array;
};

// Names tried, in order, when no material array is named.
inline const char* const kMaterialFallbacks[] = {"MaterialIDs", "material", "materials",
                                                 "gmsh:physical", "CellEntityIds", "MaterialID",
                                                 "Material", "mat", "medit:ref"};

// The hexahedra of a file. Corner order is as stored (voxels are reordered to VTK hexahedron
// order); comparison does not depend on it.
struct ReadMesh {
  std::string path;
  std::string format;                  // "vtu" or "vtk"
  std::vector<Vec3> points;
  std::vector<std::uint64_t> hex;      // 8 point indices per hexahedron
  std::vector<std::int32_t> material;  // per hexahedron; 0 when no material array
  std::string material_array;          // name used, empty when none was found
  std::vector<std::string> cell_arrays;  // names of all cell arrays in the file
  bool float32_points = false;         // points were stored in single precision
  std::map<int, std::size_t> skipped;  // VTK cell type -> count of non-hex cells ignored
  // Material id -> name, from field data holding one integer per array, named after the
  // material (as this project's VTU/VTK writers store them); other field data is ignored.
  std::map<int, std::string> material_names;
  std::size_t num_cells() const { return material.size(); }
};

// Dispatch on the extension (.vtu, .vtk; case-insensitive), else on the first bytes.
ReadMesh read_mesh(const std::string& path, const ReadMeshOptions& opts = {});
ReadMesh read_vtu(const std::string& path, const ReadMeshOptions& opts = {});
ReadMesh read_vtk_legacy(const std::string& path, const ReadMeshOptions& opts = {});

// The same view of a mesh in memory (what a VTU of it would read back as), named `path`.
ReadMesh read_mesh_view(const HexMesh& mesh, const std::string& path);

}  // namespace hulk::io
