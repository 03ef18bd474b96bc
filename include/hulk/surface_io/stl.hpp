// STL reading and writing: binary and ASCII, detected from content, welded into an indexed soup.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "hulk/common/geometry.hpp"

namespace hulk {

// An indexed triangle soup: what one solid (one or more STL files) holds after exact welding.
struct TriangleSoup {
  std::string name;                        // solid name (user-given, or from the files)
  std::vector<std::string> files;          // files it was read from, in order
  std::vector<Vec3> points;                // unique points (welded on exact equality)
  std::vector<Tri> triangles;              // indices into points, in file order
  std::vector<std::uint32_t> patch;        // per triangle: index into patch_names
  std::vector<std::string> patch_names;    // ASCII "solid NAME" blocks, or the file name for binary
  std::vector<std::uint32_t> file_of_patch;  // per patch: index into files

  std::size_t size() const { return triangles.size(); }
  Vec3 corner(std::size_t t, int k) const { return points[triangles[t][k]]; }
  Box3 bbox() const;
};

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

// Appends `part` to `into`, welding points that are exactly equal.
void append_soup(TriangleSoup& into, const TriangleSoup& part);

// Writes a soup; binary coordinates are float32, so callers that need exactness write floats.
// Writes to a temporary file and renames it into place.
void write_stl(const std::string& path, const TriangleSoup& soup, StlFormat format = StlFormat::Binary);

// Splits a soup read from several files into one soup per file (points renumbered, patches
// kept); `triangle_of` (optional) receives, per part, the original index of each triangle.
std::vector<TriangleSoup> split_by_file(const TriangleSoup& soup,
                                        std::vector<std::vector<std::uint32_t>>* triangle_of = nullptr);

// Welds an unindexed list of corner points (3 per triangle) on exact equality.
void weld_into(TriangleSoup& soup, const std::vector<Vec3>& corners);

}  // namespace hulk
