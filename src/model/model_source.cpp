// Model sources besides the JSON manifest: GOCAD Model3d files and directories of surfaces.
#include <algorithm>
#include <filesystem>

#include "hulk/common/error.hpp"
#include "hulk/model/solid_spec.hpp"
#include "hulk/surface_io/gocad.hpp"
#include "hulk/surface_io/surface_io.hpp"

namespace hulk {
namespace {

namespace fs = std::filesystem;

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

ModelSpec spec_of_gocad(const std::string& path) {
  GocadModel m = read_gocad_model(path);
  ModelSpec spec;
  spec.source = path;
  spec.notes = m.notes;
  for (auto& r : m.regions) {
    SolidSpec s;
    s.name = r.name;
    r.soup.files = {path + " region " + r.name};
    s.files = r.soup.files;
    s.parts.push_back(std::make_shared<const TriangleSoup>(std::move(r.soup)));
    spec.solids.push_back(std::move(s));
  }
  return spec;
}

ModelSpec spec_of_directory(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && surface_format_of(e.path().string())) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw InputError(dir + ": directory holds no surface file (" + surface_extensions() + ")");
  ModelSpec spec;
  spec.source = dir;
  for (const auto& f : files) {
    SolidSpec s;
    s.name = fs::path(f).stem().string();
    s.files = {f};
    spec.solids.push_back(std::move(s));
  }
  return spec;
}

}  // namespace

bool is_model_source(const std::string& path) {
  const std::string ext = lower_extension(path);
  std::error_code ec;
  return ext == ".json" || ext == ".ml" || fs::is_directory(path, ec);
}

ModelSpec load_model_source(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return spec_of_directory(path);
  if (lower_extension(path) == ".ml") return spec_of_gocad(path);
  if (surface_format_of(path))
    throw InputError(path + ": a surface file, not a model: give it as --solid NAME=" + path +
                     " (or a model.json, a GOCAD .ml, a directory of surfaces)");
  return load_manifest(path);
}

void apply_priority(ModelSpec& spec, const std::vector<std::string>& names) {
  std::vector<SolidSpec> ordered;
  std::vector<bool> taken(spec.solids.size(), false);
  for (const auto& n : names) {
    std::size_t found = spec.solids.size();
    for (std::size_t i = 0; i < spec.solids.size() && found == spec.solids.size(); ++i)
      if (!taken[i] && spec.solids[i].name == n) found = i;
    if (found == spec.solids.size()) {
      std::string known;
      for (const auto& s : spec.solids) known += (known.empty() ? "" : ", ") + s.name;
      throw InputError("--priority: no solid named '" + n + "' (or named twice); the model has: " + known);
    }
    taken[found] = true;
    ordered.push_back(spec.solids[found]);
  }
  for (std::size_t i = 0; i < spec.solids.size(); ++i)
    if (!taken[i]) ordered.push_back(spec.solids[i]);
  spec.solids = std::move(ordered);
}

TriangleSoup read_solid(const SolidSpec& spec) {
  if (spec.parts.empty()) return read_solid(spec.name, spec.files);
  TriangleSoup soup = *spec.parts[0];
  for (std::size_t i = 1; i < spec.parts.size(); ++i) append_soup(soup, *spec.parts[i]);
  soup.name = spec.name;
  return soup;
}

}  // namespace hulk
