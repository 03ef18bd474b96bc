// The pre-pass step times reach the report: one entry per solid in model order, the sums are
// the sums of the entries, the trees that were built took time, and the printed summary names
// the slowest solid. (The times themselves are benchmarks' business, not asserted here.)
#include <catch2/catch.hpp>

#include "hulk/mesh/mesher.hpp"
#include "hulk/mesh/report.hpp"
#include "hulk/model/model.hpp"
#include "test_repair_common.hpp"

using namespace hulk;

TEST_CASE("pre-pass times: per solid in the report, summed, trees timed") {
  std::vector<TriangleSoup> soups;
  for (int i = 0; i < 3; ++i) {
    TriangleSoup s = repair_test::grid_cube(4 + 8 * i, 1.0, {1.5 * i, 0, 0});
    s.name = "cube" + std::to_string(i);
    soups.push_back(std::move(s));
  }
  const Model model = Model::from_soups(std::move(soups));
  for (const Solid& s : model.solids()) {
    CHECK(s.times.bsp > 0);
    CHECK(s.times.surface > 0);
    CHECK(s.times.repair == 0);  // from_soups neither reads nor repairs
  }
  MeshOptions opt;
  opt.cells = 512;
  opt.cycles = 1;
  const MeshResult res = run_mesher(model, opt);
  REQUIRE(res.prepass.size() == 3);
  const nlohmann::json j = report_json(res);
  const auto& per = j.at("prepass").at("solids");
  REQUIRE(per.size() == 3);
  double bsp = 0, aabb = 0, total = 0;
  for (std::size_t i = 0; i < per.size(); ++i) {
    CHECK(per[i].at("name") == model.solids()[i].name);
    CHECK(per[i].at("bsp_build").get<double>() == model.solids()[i].times.bsp);
    bsp += per[i].at("bsp_build").get<double>();
    aabb += per[i].at("aabb_build").get<double>();
    total += per[i].at("total").get<double>();
  }
  CHECK(j.at("prepass").at("sum").at("bsp_build").get<double>() == Approx(bsp));
  CHECK(j.at("prepass").at("sum").at("aabb_build").get<double>() == Approx(aabb));
  CHECK(j.at("prepass").at("sum").at("total").get<double>() == Approx(total));
  std::size_t slowest = 0;
  for (std::size_t i = 1; i < 3; ++i)
    if (model.solids()[i].times.total() > model.solids()[slowest].times.total()) slowest = i;
  const std::string text = format_report(res);
  CHECK(text.find("pre-pass, seconds summed over 3 solid(s)") != std::string::npos);
  CHECK(text.find("slowest solid '" + model.solids()[slowest].name + "'") != std::string::npos);
}
