// `hulk-robust repair` end to end: files in, exit code, report, file written (or not), read back
// and judged by check_solid and the generator's exact volumes.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "hulk/check/check.hpp"
#include "hulk/surface_io/stl.hpp"
#include "hulk/repair/repair.hpp"
#include "test_repair_common.hpp"

using namespace hulk;
using namespace repair_test;
namespace fs = std::filesystem;

namespace {

struct Run {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Run cli(const fs::path& dir, const std::string& args) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  std::string cmd = std::string("\"") + HULK_CLI + "\" repair " + args + " >\"" + out.string() +
                    "\" 2>\"" + err.string() + "\"";
  int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

std::string q(const fs::path& p) { return "\"" + p.string() + "\""; }

// The written solid is valid and encloses the expected volume.
void require_valid_file(const fs::path& p, double volume, StlFormat format) {
  StlReadInfo info;
  TriangleSoup s = read_stl(p.string(), &info);
  CHECK(info.format == format);
  SolidCheck c = check_solid(s);
  INFO(to_text(c));
  REQUIRE(c.valid());
  REQUIRE(std::abs(c.volume - volume) <= 1e-9 * volume);
}

}  // namespace

TEST_CASE("repair CLI: inverted binary solid, text and JSON reports", "[repair][cli]") {
  const fs::path dir = scratch("cli_flip");
  GeneratedModel m = make_dike(16);
  TriangleSoup s = m.solids[0].parts[0].soup;
  flip_all(s);
  write_stl((dir / "in.stl").string(), s);
  fs::remove(dir / "out.stl");

  Run r = cli(dir, q(dir / "in.stl") + " -o " + q(dir / "out.stl"));
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("1 of 1 shells inverted"));
  CHECK_THAT(r.out, Catch::Contains("check: valid"));
  require_valid_file(dir / "out.stl", m.solids[0].volume, StlFormat::Binary);

  r = cli(dir, q(dir / "in.stl") + " -o " + q(dir / "out2.stl") + " --json --ascii");
  REQUIRE(r.code == 0);
  auto j = nlohmann::json::parse(r.out);
  CHECK(j["orientation"]["shells_inverted"] == 1);
  CHECK(j["ok"] == true);
  CHECK(j["changed"] == true);
  CHECK(j["format"] == "ascii");
  CHECK(std::abs(j["volume_before"].get<double>() + m.solids[0].volume) <= 1e-9 * m.solids[0].volume);
  require_valid_file(dir / "out2.stl", m.solids[0].volume, StlFormat::Ascii);
}

TEST_CASE("repair CLI: truncated binary file is unreadable (exit 2), nothing written", "[repair][cli]") {
  const fs::path dir = scratch("cli_trunc");
  write_stl((dir / "full.stl").string(), dike(8));
  std::string bytes = slurp(dir / "full.stl");
  bytes.resize(bytes.size() - 50 - 17);  // cut inside the second-to-last record
  std::ofstream(dir / "cut.stl", std::ios::binary) << bytes;
  fs::remove(dir / "out.stl");
  Run r = cli(dir, q(dir / "cut.stl") + " -o " + q(dir / "out.stl"));
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("cut.stl"));
  CHECK_THAT(r.err, Catch::Contains("truncated"));
  CHECK_FALSE(fs::exists(dir / "out.stl"));
}

TEST_CASE("repair CLI: a hole over --max-hole-edges is refused (exit 1), nothing written", "[repair][cli]") {
  const fs::path dir = scratch("cli_hole");
  TriangleSoup s = grid_cube(10, 10);
  std::vector<std::size_t> face;
  for (std::size_t t = 0; t < 200; ++t) face.push_back(t);  // one whole face: 40 edges
  remove_triangles(s, face);
  write_stl((dir / "open.stl").string(), s);
  fs::remove(dir / "out.stl");
  Run r = cli(dir, q(dir / "open.stl") + " -o " + q(dir / "out.stl"));
  INFO(r.out << r.err);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("hole with 40 edges exceeds --max-hole-edges 32"));
  CHECK_THAT(r.err, Catch::Contains("nothing written"));
  CHECK_FALSE(fs::exists(dir / "out.stl"));

  r = cli(dir, q(dir / "open.stl") + " -o " + q(dir / "out.stl") + " --json");
  CHECK(r.code == 1);
  {
    auto j = nlohmann::json::parse(r.out);
    CHECK(j["ok"] == false);
    CHECK(j["holes"]["too_large"] == std::vector<int>{40});
    CHECK_THAT(j["error"].get<std::string>(), Catch::Contains("exceeds --max-hole-edges 32"));
  }
  CHECK_FALSE(fs::exists(dir / "out.stl"));

  r = cli(dir, q(dir / "open.stl") + " -o " + q(dir / "out.stl") + " --max-hole-edges 40 --json");
  REQUIRE(r.code == 0);
  auto j = nlohmann::json::parse(r.out);
  CHECK(j["holes"]["closed"] == std::vector<int>{40});
  require_valid_file(dir / "out.stl", 1000.0, StlFormat::Binary);
}

TEST_CASE("repair CLI: perturbed ASCII export welded with --weld-tol, written ASCII", "[repair][cli]") {
  const fs::path dir = scratch("cli_weld");
  GeneratedModel m = make_dike(16);
  const TriangleSoup& clean = m.solids[0].parts[0].soup;
  write_stl((dir / "noisy.stl").string(), unweld_perturbed(clean, 1e-9, 4), StlFormat::Ascii);
  const double size = clean.bbox().max_extent();
  std::ostringstream tol;
  tol.precision(17);
  tol << 1e-7 * size;
  Run r = cli(dir, q(dir / "noisy.stl") + " -o " + q(dir / "out.stl") + " --json --weld-tol " + tol.str());
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  auto j = nlohmann::json::parse(r.out);
  CHECK(j["weld"]["within_tolerance"] == 3 * clean.size() - clean.points.size());
  CHECK(j["weld"]["max_move"].get<double>() <= 2 * std::sqrt(3.0) * 1e-9 * size);
  CHECK(j["format"] == "ascii");  // the noisy coordinates are not float32
  require_valid_file(dir / "out.stl", m.solids[0].volume, StlFormat::Ascii);

  r = cli(dir, q(dir / "noisy.stl") + " -o " + q(dir / "out3.stl") + " --weld-tol 1000");
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("at least half the shortest triangle edge"));
  CHECK_FALSE(fs::exists(dir / "out3.stl"));
}

TEST_CASE("repair CLI: several files of one solid", "[repair][cli]") {
  SECTION("patches of one surface, with holes and a flipped patch") {
    const fs::path dir = scratch("cli_patches");
    GeneratedModel m = make_dike(16);
    TriangleSoup clean = m.solids[0].parts[0].soup;
    TriangleSoup a = clean, b = clean;
    const std::size_t half = 2 * clean.size() / 3;  // the flipped patch is the minority
    a.triangles.resize(half);
    b.triangles.erase(b.triangles.begin(), b.triangles.begin() + static_cast<std::ptrdiff_t>(half));
    a.patch.clear();
    b.patch.clear();
    flip_all(b);
    remove_triangles(a, scattered_triangles(a, 3, 2));
    write_stl((dir / "a.stl").string(), a);
    write_stl((dir / "b.stl").string(), b);
    Run r = cli(dir, q(dir / "a.stl") + " " + q(dir / "b.stl") + " -o " + q(dir / "out.stl") + " --json");
    INFO(r.out << r.err);
    REQUIRE(r.code == 0);
    auto j = nlohmann::json::parse(r.out);
    CHECK(j["parts"] == 1);
    CHECK(j["holes"]["closed"].size() == 3);
    CHECK(j["orientation"]["triangles_flipped"].get<std::size_t>() == b.size());
    require_valid_file(dir / "out.stl", m.solids[0].volume, StlFormat::Binary);
  }
  SECTION("separate closed bodies touching along a fault, one inverted") {
    const fs::path dir = scratch("cli_fault");
    GeneratedModel m = make_faulted(3, 12);
    const GeneratedSolid& f = m.solids[1];
    REQUIRE(f.parts.size() == 2);
    TriangleSoup west = f.parts[0].soup;
    flip_all(west);
    write_stl((dir / "west.stl").string(), west);
    write_stl((dir / "east.stl").string(), f.parts[1].soup);
    Run r = cli(dir, q(dir / "west.stl") + " " + q(dir / "east.stl") + " -o " + q(dir / "out.stl") + " --json");
    INFO(r.out << r.err);
    REQUIRE(r.code == 0);
    auto j = nlohmann::json::parse(r.out);
    CHECK(j["parts"] == 2);
    CHECK(j["orientation"]["shells_inverted"] == 1);
    CHECK(j["dropped"]["duplicate"] == 0);
    CHECK(std::abs(j["volume_after"].get<double>() - f.volume) <= 1e-9 * f.volume);
  }
}

TEST_CASE("repair CLI: a self-intersecting solid is refused with the place", "[repair][cli]") {
  const fs::path dir = scratch("cli_selfint");
  TriangleSoup s = grid_cube(2, 4);
  append_soup(s, grid_cube(2, 4, {1.5, 1.5, 1.5}));
  write_stl((dir / "clay.stl").string(), s);
  fs::remove(dir / "out.stl");
  Run r = cli(dir, q(dir / "clay.stl") + " -o " + q(dir / "out.stl"));
  INFO(r.out << r.err);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("solid 'clay': "));
  CHECK_THAT(r.err, Catch::Contains("self-intersecting triangle pairs near ("));
  CHECK_FALSE(fs::exists(dir / "out.stl"));
}
