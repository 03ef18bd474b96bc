// How the user names the solids of a model: `--solid [NAME=]FILE[,FILE...]` options or a JSON
// manifest (the generator's format). Paths only; reading happens in stl/model.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hulk/common/geometry.hpp"

namespace hulk {

struct SolidSpec {
  std::string name;                  // formation name (defaults to the first file's stem)
  std::vector<std::string> files;    // one or more STL files forming this solid
  int material = -1;                 // -1: assigned by position (1..n)
  std::optional<double> volume;      // exact volume if the manifest states it
};

struct ModelSpec {
  std::vector<SolidSpec> solids;     // priority order: the first containing solid wins
  std::optional<Box3> box;
  int background_material = 0;
  nlohmann::json options = nlohmann::json::object();  // manifest "options" (mesh settings)
  std::string source;                // manifest path, or empty
};

// Parses "[NAME=]FILE[,FILE...]". Throws InputError on an empty name or file list.
SolidSpec parse_solid_option(const std::string& text);

// Reads a manifest: {"solids":[{"name","material","files":[...],"volume"}], "box":[6 numbers],
// "background_material", "options":{...}}; relative file paths are taken from its directory.
ModelSpec load_manifest(const std::string& path);

// Gives solids without an explicit material the ids 1..n by position; checks ids are >= 1 and
// differ from the background. Solids may share a material (parts of one formation).
void assign_materials(ModelSpec& spec);

// Parses "xmin,ymin,zmin,xmax,ymax,zmax".
Box3 parse_box(const std::string& text);

}  // namespace hulk

namespace hulk {

// The model as the command line gives it: a manifest, or one `--solid` per formation in priority
// order, with optional explicit material ids (one per --solid, in order).
ModelSpec spec_from_command_line(const std::string& manifest, const std::vector<std::string>& solids,
                                 const std::vector<int>& material_ids, std::optional<int> background);

}  // namespace hulk
