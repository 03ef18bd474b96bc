// VTK XML UnstructuredGrid (.vtu): raw appended binary data with UInt64 headers, optional zlib.
//
// Cell data: MaterialIDs (Int32, the OpenGeoSys name) and level (Int32). Material names go into
// FieldData as one Int32 array per material, named by the material and holding its id
// (meshio: mesh.field_data[name] == [id]). String arrays are not used: meshio 5 rejects
// type="String" DataArrays.
#pragma once
#include <string>

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_vtu(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {});
// Mixed HEX8/PYRAMID5/TET4 cells (VTK types 12, 14, 10), same arrays.
void write_vtu(const std::string& path, const ConformingMesh& mesh, const WriteOptions& opts = {});

}  // namespace hulk::io
