#include "hulk/model/solid_spec.hpp"

#include <charconv>
#include <filesystem>
#include <climits>
#include <cmath>

#include "hulk/common/error.hpp"
#include "hulk/common/json_number.hpp"
#include "hulk/common/read_file.hpp"

namespace hulk {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t b = 0;
  while (true) {
    std::size_t e = s.find(sep, b);
    out.push_back(s.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return out;
}

double parse_number(const std::string& tok, const std::string& context) {
  double v = 0;
  auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  if (ec != std::errc() || end != tok.data() + tok.size() || !std::isfinite(v))
    throw InputError(context + ": not a finite number: '" + tok + "'");
  return v;
}

}  // namespace

SolidSpec parse_solid_option(const std::string& text) {
  SolidSpec spec;
  std::string files = text;
  // A '=' before the first path separator or comma marks a name (paths may contain '=').
  std::size_t eq = text.find('=');
  if (eq != std::string::npos && text.substr(0, eq).find_first_of("/,") == std::string::npos) {
    spec.name = text.substr(0, eq);
    files = text.substr(eq + 1);
    if (spec.name.empty()) throw InputError("--solid '" + text + "': empty solid name before '='");
  }
  for (auto& f : split(files, ','))
    if (!f.empty()) spec.files.push_back(f);
  if (spec.files.empty()) throw InputError("--solid '" + text + "': no STL file given");
  if (spec.name.empty()) spec.name = std::filesystem::path(spec.files[0]).stem().string();
  return spec;
}

Box3 parse_box(const std::string& text) {
  auto parts = split(text, ',');
  if (parts.size() != 6) throw InputError("--box '" + text + "': expected xmin,ymin,zmin,xmax,ymax,zmax");
  Box3 b;
  for (int i = 0; i < 3; ++i) {
    b.lo[i] = parse_number(parts[i], "--box");
    b.hi[i] = parse_number(parts[i + 3], "--box");
    if (!(b.lo[i] < b.hi[i])) throw InputError("--box '" + text + "': min must be below max on every axis");
  }
  if (!std::isfinite(b.volume()))
    throw InputError("--box '" + text + "': extents overflow double arithmetic");
  return b;
}

ModelSpec load_manifest(const std::string& path) {
  const std::string text = read_regular_file(path, "manifest", std::size_t(64) << 20);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON: " + e.what());
  }
  ModelSpec spec;
  spec.source = path;
  auto dir = std::filesystem::path(path).parent_path();
  try {
    if (!j.contains("solids") || !j["solids"].is_array() || j["solids"].empty())
      throw InputError(path + ": manifest has no \"solids\" list");
    for (const auto& s : j["solids"]) {
      SolidSpec solid;
      if (!s.is_object()) throw InputError(path + ": each entry of \"solids\" must be an object");
      solid.name = s.value("name", std::string());
      if (!s.contains("files") || !s["files"].is_array() || s["files"].empty())
        throw InputError(path + ": solid '" + solid.name + "' has no \"files\"");
      for (const auto& f : s["files"]) {
        std::filesystem::path fp(f.get<std::string>());
        solid.files.push_back((fp.is_absolute() ? fp : dir / fp).lexically_normal().string());
      }
      if (solid.name.empty()) solid.name = std::filesystem::path(solid.files[0]).stem().string();
      const std::string where = path + ": solid '" + solid.name + "'";
      if (s.contains("material"))
        solid.material = static_cast<int>(json_integer(s["material"], 1, INT32_MAX, where + " \"material\""));
      if (s.contains("volume")) solid.volume = json_real(s["volume"], 0, HUGE_VAL, where + " \"volume\"");
      spec.solids.push_back(std::move(solid));
    }
    if (j.contains("box")) {
      if (!j["box"].is_array() || j["box"].size() != 6) throw InputError(path + ": \"box\" must hold 6 numbers");
      std::vector<double> b;
      for (const auto& v : j["box"]) b.push_back(json_real(v, -HUGE_VAL, HUGE_VAL, path + ": \"box\""));
      Box3 box{{b[0], b[1], b[2]}, {b[3], b[4], b[5]}};
      for (int i = 0; i < 3; ++i)
        if (!(box.lo[i] < box.hi[i])) throw InputError(path + ": \"box\" min must be below max");
      spec.box = box;
    }
    if (j.contains("background_material"))
      spec.background_material =
          static_cast<int>(json_integer(j["background_material"], INT32_MIN, INT32_MAX, path + ": \"background_material\""));
    if (j.contains("options")) {
      if (!j["options"].is_object()) throw InputError(path + ": \"options\" must be an object");
      spec.options = j["options"];
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": malformed manifest: " + e.what());
  }
  return spec;
}

void assign_materials(ModelSpec& spec) {
  for (std::size_t i = 0; i < spec.solids.size(); ++i) {
    auto& s = spec.solids[i];
    if (s.material < 0) s.material = static_cast<int>(i) + 1;
    // Names go into every output format's text (Gmsh physical names, Exodus blocks, field
    // names): a control character would break those files.
    for (unsigned char c : s.name)
      if (c < 0x20 || c == 0x7f)
        throw InputError("solid name '" + s.name + "' holds a control character (newline, tab, ...)");
    if (s.material == spec.background_material)
      throw InputError("solid '" + s.name + "': material id " + std::to_string(s.material) +
                       " equals the background material");
  }
}

}  // namespace hulk

namespace hulk {

ModelSpec spec_from_command_line(const std::string& manifest, const std::vector<std::string>& solids,
                                 const std::vector<int>& material_ids, std::optional<int> background,
                                 const std::vector<std::string>& priority) {
  if (!manifest.empty() && !solids.empty())
    throw InputError("give either a model manifest or --solid options, not both");
  if (manifest.empty() && solids.empty()) throw InputError("no solids: give --solid [NAME=]FILE[,FILE...] or MODEL.json");
  ModelSpec spec = manifest.empty() ? ModelSpec{} : load_model_source(manifest);
  for (const auto& s : solids) spec.solids.push_back(parse_solid_option(s));
  if (!priority.empty()) apply_priority(spec, priority);
  if (!material_ids.empty()) {
    if (material_ids.size() != spec.solids.size())
      throw InputError("--material-id given " + std::to_string(material_ids.size()) + " times for " +
                       std::to_string(spec.solids.size()) + " solids");
    for (std::size_t i = 0; i < material_ids.size(); ++i) spec.solids[i].material = material_ids[i];
  }
  if (background) spec.background_material = *background;
  assign_materials(spec);
  return spec;
}

}  // namespace hulk
