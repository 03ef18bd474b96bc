// MeshOptions from text: the names of the enum settings, the NXxNYxNZ grid and a manifest's
// "options" object. The defaults live in MeshOptions alone; these only override them.
#pragma once
#include <array>
#include <functional>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "hulk/mesh/mesher.hpp"

namespace hulk {

const char* balance_name(Balance b);      // "vertex", "face"
const char* strategy_name(Strategy s);    // "paper", "uniform", "adaptive"
// Inverses of the above; throw InputError naming the accepted values.
Balance balance_from_name(const std::string& name);
Strategy strategy_from_name(const std::string& name);
// "NXxNYxNZ" with positive counts; throws InputError.
std::array<int, 3> parse_grid(const std::string& text);

// Applies a manifest's "options" object onto `options`. Keys: cycles, cells, grid
// ("NXxNYxNZ"), initial_refinement, max_cells, eps_factor, max_level, balance, strategy,
// drop_background, tolerance, misassigned; other keys are refused. A key for which `keep(key)` returns true is left as
// it is (the command line set it). Throws InputError naming `source` on a value of the wrong
// type or out of range.
void apply_mesh_options(const nlohmann::json& object, MeshOptions& options, const std::string& source,
                        const std::function<bool(std::string_view key)>& keep = {});
// The defaults with `object` applied.
MeshOptions mesh_options_from_json(const nlohmann::json& object, const std::string& source = "options");
// The command-line option of a manifest key: "initial_refinement" -> "--initial-refinement".
std::string option_flag(std::string_view key);

}  // namespace hulk
