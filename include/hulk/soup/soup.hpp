// The indexed triangle soup every module works on, and its primitives: exact welding, edge uses,
// shells, volumes (exact sign and rounded value), shell nesting, splitting by file. Each is
// written once here; stl, check, repair and model call these.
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

// Appends `part` to `into`, welding points that are exactly equal.
void append_soup(TriangleSoup& into, const TriangleSoup& part);

// Welds an unindexed list of corner points (3 per triangle) on exact equality into `soup`.
void weld_into(TriangleSoup& soup, const std::vector<Vec3>& corners);

// Exact welding of a point list: -0 and +0 are one point, otherwise bitwise equality.
struct WeldMap {
  std::vector<std::uint32_t> canon;  // per input point: its index in `points`
  std::vector<Vec3> points;          // distinct points, in order of first occurrence
  std::size_t merged() const { return canon.size() - points.size(); }
};
WeldMap weld_exact(const std::vector<Vec3>& points);

// Per triangle, the index of the file it came from (0 when its patch names no file).
std::vector<std::uint32_t> file_of_triangles(const TriangleSoup& soup);

// Splits a soup read from several files into one soup per file (points renumbered, patches
// kept; files without triangles left out); `triangle_of` (optional) receives, per part, the original index of each triangle.
std::vector<TriangleSoup> split_by_file(const TriangleSoup& soup,
                                        std::vector<std::vector<std::uint32_t>>* triangle_of = nullptr);

}  // namespace hulk
