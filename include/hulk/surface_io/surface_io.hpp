// Reading one closed surface from any supported file format into a welded TriangleSoup: STL
// (our reader), OFF, OBJ and PLY (CGAL's readers behind checks), GOCAD TSurf (our reader; see
// docs/INPUTS.md for why). The format is chosen by the file extension.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hulk/surface_io/stl.hpp"

namespace hulk {

enum class SurfaceFormat { Stl, Off, Obj, Ply, GocadTSurf };

// The format named by a file's extension (case-insensitive): .stl .off .obj .ply .ts; none for
// anything else (.ml is a whole model, see gocad.hpp).
std::optional<SurfaceFormat> surface_format_of(const std::string& path);
const char* format_name(SurfaceFormat format);
// The extensions read_surface accepts, for messages: ".stl, .off, .obj, .ply, .ts".
std::string surface_extensions();

// Reads one surface file, welding exactly equal vertices. Throws InputError naming the file and
// the line (text formats), byte offset (binary) or element index of the first defect: empty or
// truncated file, garbage, NaN/Inf coordinates, counts that disagree with the data, vertex
// indices out of range, faces that are not triangles, trailing data, zero triangles.
TriangleSoup read_surface(const std::string& path);

// The same on bytes already in memory (fuzzing, tests); `name` stands for the file in messages.
// STL bytes go through read_stl's parser via a temporary-free path only when given a file, so
// this entry takes the formats that are parsed from memory: OFF, OBJ, PLY, GOCAD TSurf.
TriangleSoup read_surface_bytes(std::string_view bytes, SurfaceFormat format, const std::string& name);

// Reads several files (any supported formats) as one solid; welds across files.
TriangleSoup read_solid(const std::string& name, const std::vector<std::string>& paths);

// An indexed polygon list as read by a format parser, before welding.
struct IndexedSurface {
  std::vector<Vec3> points;
  std::vector<Tri> triangles;
};

// Welds an indexed surface into a soup named after `path` (one patch, one file). Points must be
// finite and indices in range (the readers check both before calling this).
TriangleSoup soup_of(const IndexedSurface& surface, const std::string& path);

}  // namespace hulk
