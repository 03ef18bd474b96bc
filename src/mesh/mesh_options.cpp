// Manifest and command-line text -> MeshOptions.
#include "hulk/mesh/mesh_options.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "hulk/common/error.hpp"
#include "hulk/hexmesh/hexmesh.hpp"

namespace hulk {

const char* balance_name(Balance b) { return b == Balance::Face ? "face" : "vertex"; }
const char* strategy_name(Strategy s) { return s == Strategy::Uniform ? "uniform" : "paper"; }

Balance balance_from_name(const std::string& name) {
  if (name == "vertex") return Balance::Vertex;
  if (name == "face") return Balance::Face;
  throw InputError("balance '" + name + "': must be vertex or face");
}

Strategy strategy_from_name(const std::string& name) {
  if (name == "paper") return Strategy::Paper;
  if (name == "uniform") return Strategy::Uniform;
  throw InputError("strategy '" + name + "': must be paper or uniform");
}

std::array<int, 3> parse_grid(const std::string& text) {
  std::array<int, 3> n{};
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%dx%d%c", &n[0], &n[1], &n[2], &tail) != 3 || n[0] < 1 || n[1] < 1 || n[2] < 1)
    throw InputError("--grid '" + text + "': expected NXxNYxNZ with positive counts");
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
  if (!o.is_object()) throw InputError(source + ": \"options\" must be an object");
  auto given = [&](const char* key) { return o.contains(key) && !(keep && keep(key)); };
  auto take = [&](const char* key, auto& field) {
    if (given(key)) field = o[key].get<std::remove_reference_t<decltype(field)>>();
  };
  try {
    take("cycles", opt.cycles);
    take("cells", opt.cells);
    take("initial_refinement", opt.initial_refinement);
    take("max_cells", opt.max_cells);
    take("eps_factor", opt.eps_factor);
    take("max_level", opt.max_level);
    take("drop_background", opt.drop_background);
    if (given("grid")) opt.grid = parse_grid(o["grid"].get<std::string>());
    if (given("balance")) opt.balance = balance_from_name(o["balance"].get<std::string>());
    if (given("strategy")) opt.strategy = strategy_from_name(o["strategy"].get<std::string>());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": bad \"options\": " + e.what());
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
  return HexMesh(std::move(forest), material, keep, std::move(names));
}

}  // namespace hulk
