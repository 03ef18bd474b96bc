// Manifest "options" -> MeshOptions: every key reaches its field, keys the command line set are
// kept, defaults are MeshOptions' own, bad values are refused naming the manifest.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "hulk/common/error.hpp"
#include "hulk/mesh/mesh_options.hpp"

using namespace hulk;
using nlohmann::json;

TEST_CASE("mesh options: every manifest key sets its field") {
  const json o = {{"cycles", 7},          {"cells", 999},          {"grid", "4x6x8"},
                  {"initial_refinement", 1}, {"max_cells", 123456}, {"eps_factor", 0.25},
                  {"max_level", 9},        {"balance", "face"},     {"strategy", "uniform"},
                  {"drop_background", true}, {"tolerance", 0.5},   {"misassigned", 7.5},
                  {"misassigned_mean", 2.25}};
  const MeshOptions m = mesh_options_from_json(o);
  CHECK(m.cycles == 7);
  CHECK(m.cells == 999);
  REQUIRE(m.grid);
  CHECK(*m.grid == std::array<int, 3>{4, 6, 8});
  CHECK(m.initial_refinement == 1);
  CHECK(m.max_cells == 123456);
  CHECK(m.eps_factor == 0.25);
  CHECK(m.max_level == 9);
  CHECK(m.balance == Balance::Face);
  CHECK(m.strategy == Strategy::Uniform);
  CHECK(m.drop_background);
  CHECK(m.targets.tolerance_percent == 0.5);
  CHECK(m.targets.misassigned_percent == 7.5);
  CHECK(m.targets.mean_misassigned_percent == 2.25);
}

TEST_CASE("mesh options: an empty object keeps the defaults; unknown keys are ignored") {
  const MeshOptions d;
  const MeshOptions m = mesh_options_from_json(json{{"colour", "red"}});
  CHECK(m.cycles == d.cycles);
  CHECK(m.cells == d.cells);
  CHECK(!m.grid);
  CHECK(m.initial_refinement == d.initial_refinement);
  CHECK(m.eps_factor == d.eps_factor);
  CHECK(m.max_level == d.max_level);
  CHECK(m.balance == d.balance);
  CHECK(m.strategy == d.strategy);
  CHECK(m.drop_background == d.drop_background);
  CHECK(mesh_options_from_json(json()).cycles == d.cycles);  // no "options" at all
}

TEST_CASE("mesh options: keys the command line set are left alone") {
  MeshOptions m;
  m.cycles = 1;
  m.grid = std::array<int, 3>{2, 2, 2};
  const json o = {{"cycles", 5}, {"grid", "8x8x8"}, {"eps_factor", 0.5}};
  apply_mesh_options(o, m, "model.json", [](std::string_view key) { return key == "cycles" || key == "grid"; });
  CHECK(m.cycles == 1);
  CHECK(*m.grid == std::array<int, 3>{2, 2, 2});
  CHECK(m.eps_factor == 0.5);
  CHECK(option_flag("initial_refinement") == "--initial-refinement");
  CHECK(option_flag("cycles") == "--cycles");
}

TEST_CASE("mesh options: bad values are refused naming the manifest") {
  auto message = [](const json& o) {
    try {
      mesh_options_from_json(o, "dir/model.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  using Catch::Matchers::Contains;
  CHECK_THAT(message({{"cycles", "four"}}), Contains("dir/model.json") && Contains("options"));
  CHECK_THAT(message({{"grid", "8x8"}}), Contains("dir/model.json") && Contains("NXxNYxNZ"));
  CHECK_THAT(message({{"grid", "8x0x8"}}), Contains("NXxNYxNZ"));
  CHECK_THAT(message({{"grid", "8x8x8junk"}}), Contains("NXxNYxNZ"));
  CHECK_THAT(message({{"balance", "edge"}}), Contains("vertex or face"));
  CHECK_THAT(message({{"strategy", "fast"}}), Contains("paper or uniform"));
  CHECK_THAT(message(json::array({1, 2})), Contains("must be an object"));
  CHECK(balance_from_name(balance_name(Balance::Face)) == Balance::Face);
  CHECK(strategy_from_name(strategy_name(Strategy::Uniform)) == Strategy::Uniform);
}
