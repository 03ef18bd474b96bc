// Manifest and command-line text -> MeshOptions.
#include "hulk/mesh/mesh_options.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "hulk/common/error.hpp"
#include "hulk/common/json_number.hpp"
#include "hulk/common/parallel.hpp"
#include "hulk/hexmesh/hexmesh.hpp"

namespace hulk {

const char* balance_name(Balance b) { return b == Balance::Face ? "face" : "vertex"; }
const char* strategy_name(Strategy s) {
  return s == Strategy::Uniform ? "uniform" : s == Strategy::Adaptive ? "adaptive" : "paper";
}

Balance balance_from_name(const std::string& name) {
  if (name == "vertex") return Balance::Vertex;
  if (name == "face") return Balance::Face;
  throw InputError("balance '" + name + "': must be vertex or face");
}

Strategy strategy_from_name(const std::string& name) {
  if (name == "paper") return Strategy::Paper;
  if (name == "uniform") return Strategy::Uniform;
  if (name == "adaptive") return Strategy::Adaptive;
  throw InputError("strategy '" + name + "': must be adaptive, paper or uniform");
}

std::array<int, 3> parse_grid(const std::string& text) {
  std::array<int, 3> n{};
  char tail = 0;
  if (std::sscanf(text.c_str(), "%9dx%9dx%9d%c", &n[0], &n[1], &n[2], &tail) != 3 || n[0] < 1 || n[1] < 1 || n[2] < 1)
    throw InputError("--grid '" + text + "': expected NXxNYxNZ with positive counts below 10^9");
  return n;
}

std::string option_flag(std::string_view key) {
  std::string flag = "--";
  for (char c : key) flag += c == '_' ? '-' : c;
  return flag;
}

void apply_mesh_options(const nlohmann::json& o, MeshOptions& opt, const std::string& source,
                        const std::function<bool(std::string_view)>& keep) {
  if (o.is_null()) return;
  const std::string where = source + ": \"options\"";
  if (!o.is_object()) throw InputError(where + " must be an object");
  // Unknown keys are refused: a typo would otherwise silently mesh with the default.
  static const char* const known[] = {"cycles",    "cells",     "grid",    "initial_refinement", "max_cells",
                                      "eps_factor", "max_level", "balance", "strategy",           "drop_background",
                                      "tolerance", "misassigned", "misassigned_mean", "conforming"};
  for (const auto& [key, value] : o.items())
    if (std::find(std::begin(known), std::end(known), key) == std::end(known)) {
      std::string list;
      for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + k;
      throw InputError(where + ": unknown key \"" + key + "\" (known: " + list + ")");
    }
  auto given = [&](const char* key) { return o.contains(key) && !(keep && keep(key)); };
  auto integer = [&](const char* key, std::int64_t lo, std::int64_t hi) {
    return json_integer(o[key], lo, hi, where + " \"" + key + "\"");
  };
  auto text = [&](const char* key) {
    if (!o[key].is_string()) throw InputError(where + " \"" + key + "\" must be a string");
    return o[key].get<std::string>();
  };
  try {
    if (given("cycles")) opt.cycles = static_cast<int>(integer("cycles", 0, 1000));
    if (given("cells")) opt.cells = static_cast<std::size_t>(integer("cells", 1, kMaxLeaves));
    if (given("initial_refinement")) opt.initial_refinement = static_cast<int>(integer("initial_refinement", 0, kMaxLevel));
    if (given("max_cells")) opt.max_cells = static_cast<std::size_t>(integer("max_cells", 0, INT64_MAX));
    if (given("eps_factor")) opt.eps_factor = json_real(o["eps_factor"], 0, 1e6, where + " \"eps_factor\"");
    if (given("max_level")) opt.max_level = static_cast<int>(integer("max_level", 0, kMaxLevel));
    if (given("tolerance")) opt.targets.tolerance_percent = json_real(o["tolerance"], 0, 1e6, where + " \"tolerance\"");
    if (given("misassigned"))
      opt.targets.misassigned_percent = json_real(o["misassigned"], 0, 1e6, where + " \"misassigned\"");
    if (given("misassigned_mean"))
      opt.targets.mean_misassigned_percent = json_real(o["misassigned_mean"], 0, 1e6, where + " \"misassigned_mean\"");
    if (given("conforming")) {
      if (!o["conforming"].is_boolean()) throw InputError(where + " \"conforming\" must be true or false");
      opt.conforming = o["conforming"].get<bool>();
    }
    if (given("drop_background")) {
      if (!o["drop_background"].is_boolean()) throw InputError(where + " \"drop_background\" must be true or false");
      opt.drop_background = o["drop_background"].get<bool>();
    }
    if (given("grid")) opt.grid = parse_grid(text("grid"));
    if (given("balance")) opt.balance = balance_from_name(text("balance"));
    if (given("strategy")) opt.strategy = strategy_from_name(text("strategy"));
  } catch (const InputError& e) {
    throw InputError(source + ": bad \"options\": " + e.what());
  }
}

MeshOptions mesh_options_from_json(const nlohmann::json& object, const std::string& source) {
  MeshOptions opt;
  apply_mesh_options(object, opt, source);
  return opt;
}

HexMesh make_hexmesh(Forest&& forest, const std::vector<std::int32_t>& material, const Model& model,
                     const MeshOptions& options) {
  std::vector<std::uint8_t> keep;
  if (options.drop_background) {
    keep.resize(material.size());
    for (std::size_t n = 0; n < keep.size(); ++n) keep[n] = material[n] != model.background();
  }
  std::vector<Material> names;
  for (const auto& [id, name] : model.material_names()) names.push_back({id, name});
  return HexMesh(std::move(forest), material, keep, std::move(names), resolve_threads(options.threads));
}

}  // namespace hulk
