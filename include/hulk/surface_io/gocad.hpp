// GOCAD ASCII: TSurf surfaces (.ts) and Model3d models (.ml: TSurfs cut into TFACE parts,
// REGIONs as signed lists of parts, LAYERs as lists of regions), read and written.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "hulk/surface_io/surface_io.hpp"

namespace hulk {

// One TSurf object: its vertices (VRTX/PVRTX, ATOMs resolved to the vertex they repeat) and
// its TFACE parts, each a list of triangles indexing `points`.
struct TSurf {
  std::string name;              // HEADER "name:", else empty
  std::size_t line = 0;          // line of its "GOCAD TSurf" header
  std::vector<Vec3> points;
  std::vector<std::vector<Tri>> faces;  // one per TFACE, in file order
};

// Every object of a GOCAD ASCII file that is a TSurf (other object types are refused). Errors
// name the file and line: unknown vertex ids in TRGL/ATOM, duplicate ids, NaN/Inf, missing END.
std::vector<TSurf> parse_tsurfs(std::string_view bytes, const std::string& name);

// A region of a Model3d assembled into one closed surface, outward oriented by the signs.
struct GocadRegion {
  int id = 0;
  std::string name;
  std::string layer;                     // the LAYER listing it, or empty
  TriangleSoup soup;                     // patches: one per TFACE part, "SURFACE:TFACE_ID"
  std::vector<int> dropped_parts;        // TFACE ids listed with both signs (internal faults)
};

struct GocadModel {
  std::string name;
  std::vector<GocadRegion> regions;      // file order; the Universe (the outside) left out
  std::vector<std::string> notes;        // what the assembly decided, one line each
};

// Reads a Model3d (.ml) file. Throws InputError naming file, line and defect: a region that
// refers to an unknown TFACE, a TFACE without triangles in its TSurf, key vertices that are not
// in the part, a TSurf the model lists but the file lacks, a region left with no parts.
GocadModel read_gocad_model(const std::string& path);
GocadModel parse_gocad_model(std::string_view bytes, const std::string& name);

// Writes one closed soup as a GOCAD TSurf with one TFACE (coordinates in shortest round-trip
// form, so reading it back gives the same doubles). Temporary file, renamed into place.
void write_tsurf(const std::string& path, const TriangleSoup& soup);

// A Model3d with one TSurf (one TFACE) per closed part and one REGION per part listing it with
// the sign that makes it outward; parts of one solid share a LAYER named after the solid, and
// the regions are named NAME (one part) or NAME_1, NAME_2, ...
struct GocadSolid {
  std::string name;
  std::vector<const TriangleSoup*> parts;
};
void write_gocad_model(const std::string& path, const std::string& model_name, const std::vector<GocadSolid>& solids);

}  // namespace hulk
