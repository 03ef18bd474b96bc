// How the user names the solids of a model: `--solid [NAME=]FILE[,FILE...]` options or a JSON
// manifest (the generator's format), a GOCAD Model3d (.ml) or a directory of surface files.
// Mostly paths: surface files are read in model; .ml regions arrive already assembled.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hulk/common/geometry.hpp"
#include "hulk/surface_io/stl.hpp"

namespace hulk {

struct SolidSpec {
  std::string name;                  // formation name (defaults to the first file's stem)
  std::vector<std::string> files;    // one or more surface files forming this solid
  // Parts already read (regions of a .ml model); `files` then only says where they came from.
  std::vector<std::shared_ptr<const TriangleSoup>> parts;
  int material = -1;                 // -1: assigned by position (1..n)
  std::optional<double> volume;      // exact volume if the manifest states it
};

struct ModelSpec {
  std::vector<SolidSpec> solids;     // priority order: the first containing solid wins
  std::optional<Box3> box;
  int background_material = 0;
  nlohmann::json options = nlohmann::json::object();  // manifest "options" (mesh settings)
  std::string source;                // manifest path, or empty
  std::vector<std::string> notes;    // what reading the source decided (dropped parts, ...)
};

// Parses "[NAME=]FILE[,FILE...]". Throws InputError on an empty name or file list.
SolidSpec parse_solid_option(const std::string& text);

// Reads a model source: a JSON manifest (below), a GOCAD Model3d `.ml` (one solid per REGION,
// in file order, named after it; the Universe and parts listed with both signs left out, said
// in `notes`), or a directory of surface files (one solid per file with a surface extension,
// in name order, named by file stem: GemPy-style exports, one surface per formation).
ModelSpec load_model_source(const std::string& path);
// True for what load_model_source takes rather than a surface file: .json, .ml, a directory.
bool is_model_source(const std::string& path);

// Puts the named solids first, in the given order; the others follow in their order. Throws
// InputError on a name that is not a solid of the model (listing the names it has).
void apply_priority(ModelSpec& spec, const std::vector<std::string>& names);

// Reads a manifest: {"solids":[{"name","material","files":[...],"volume"}], "box":[6 numbers],
// "background_material", "options":{...}}; relative file paths are taken from its directory.
ModelSpec load_manifest(const std::string& path);

// Gives solids without an explicit material the ids 1..n by position; checks ids are >= 1 and
// differ from the background. Solids may share a material (parts of one formation).
void assign_materials(ModelSpec& spec);

// The solid's surface: its in-memory parts, else its files read and welded (read_solid).
TriangleSoup read_solid(const SolidSpec& spec);

// Parses "xmin,ymin,zmin,xmax,ymax,zmax".
Box3 parse_box(const std::string& text);

}  // namespace hulk

namespace hulk {

// The model as the command line gives it: a manifest, or one `--solid` per formation in priority
// order, with optional explicit material ids (one per --solid, in order).
// `priority` reorders the solids (apply_priority) before materials are assigned.
ModelSpec spec_from_command_line(const std::string& manifest, const std::vector<std::string>& solids,
                                 const std::vector<int>& material_ids, std::optional<int> background,
                                 const std::vector<std::string>& priority = {});

}  // namespace hulk
