// STL reading and writing: binary and ASCII, detected from content, welded into an indexed soup.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "hulk/common/geometry.hpp"
#include "hulk/soup/soup.hpp"

namespace hulk {

enum class StlFormat { Binary, Ascii };

struct StlReadInfo {
  StlFormat format = StlFormat::Binary;
  std::uint64_t bytes = 0;
  std::uint64_t raw_triangles = 0;  // triangle records before welding
};

// Reads one STL file and welds its vertices. Throws InputError naming the file and the byte
// offset (binary) or line (ASCII) of the first defect: empty file, truncated record, count that
// disagrees with the size, non-numeric token, NaN/Inf coordinate, zero triangles.
TriangleSoup read_stl(const std::string& path, StlReadInfo* info = nullptr);


// Writes a soup; binary coordinates are float32, so callers that need exactness write floats.
// Writes to a temporary file and renames it into place.
void write_stl(const std::string& path, const TriangleSoup& soup, StlFormat format = StlFormat::Binary);

}  // namespace hulk
