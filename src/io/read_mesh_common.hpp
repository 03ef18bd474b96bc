// Shared pieces of the mesh readers: file loading, typed-value conversion (either byte order)
// and assembling the hexahedra and the material array from the parsed VTK cell lists.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "hulk/io/read_mesh.hpp"

namespace hulk::io::detail {

// Whole file in memory; throws InputError when it cannot be read.
std::string load_file(const std::string& path);

// Scalar types by their VTU names ("Int32", "Float64", ...). Legacy names map onto these.
enum class VType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };
// False when the name is unknown.
bool vtype_from_vtu(std::string_view name, VType& t);
bool vtype_from_legacy(std::string_view name, VType& t);
std::size_t vtype_size(VType t);
bool vtype_is_float(VType t);

// Binary values (n of them, byte-swapped when `swap`) converted to T. Integers converted to a
// float type are exact for the sizes that occur; floats converted to integers must be integral
// (else InputError with `what`).
void convert(const char* data, std::size_t n, VType t, bool swap, std::vector<double>& out);
void convert(const char* data, std::size_t n, VType t, bool swap, std::vector<std::int64_t>& out,
             const std::string& what);
// Whitespace-separated ASCII values; reads exactly n values (or all when n == npos), advancing
// `pos`. Throws InputError on a malformed or missing value.
constexpr std::size_t kAll = static_cast<std::size_t>(-1);
void parse_ascii(std::string_view text, std::size_t& pos, std::size_t n, bool integer,
                 std::vector<double>* reals, std::vector<std::int64_t>* ints, const std::string& what);

// Everything the readers extract, before hexahedra are selected.
struct CellLists {
  std::vector<Vec3> points;
  bool float32_points = false;
  std::vector<std::int64_t> offsets;  // end offset of each cell into conn (VTU convention)
  std::vector<std::int64_t> conn;
  std::vector<std::int64_t> types;
  std::vector<std::string> cell_arrays;  // names of the cell data arrays, in file order
  // Decodes one named cell array to integers (throws InputError on non-integral values or a
  // count that is not one value per cell).
  std::function<std::vector<std::int64_t>(const std::string& name)> decode_cell_array;
};

// Selects hexahedra/voxels, checks indices, picks the material array; fills `out`.
void assemble(CellLists& lists, const ReadMeshOptions& opts, ReadMesh& out);

}  // namespace hulk::io::detail
