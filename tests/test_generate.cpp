// Synthetic models: checked against CGAL (closedness, orientation, self-intersection, volume,
// point containment), exact rational volumes, and an STL round trip.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sys/wait.h>

#include "hulk/common/error.hpp"
#include "hulk/generate/generate.hpp"
#include "test_generate_common.hpp"

using namespace gentest;

TEST_CASE("dike: one closed, outward, non-self-intersecting body inside the box", "[generate]") {
  for (int r : {10, 40, 100}) {
    auto model = hulk::make_dike(r);
    INFO("resolution " << r);
    REQUIRE(model.kind == "dike");
    REQUIRE(model.solids.size() == 1);
    REQUIRE(model.solids[0].parts.size() == 1);
    REQUIRE(model.solids[0].material == 1);
    check_model(model);
    // Strictly inside the box: host rock all around.
    auto bb = model.solids[0].parts[0].soup.bbox();
    for (int c = 0; c < 3; ++c) {
      REQUIRE(bb.lo[c] > model.box.lo[c]);
      REQUIRE(bb.hi[c] < model.box.hi[c]);
    }
    // A narrow peak: the top 30% of the body's height occupies under 1% of its plan area.
    const auto& soup = model.solids[0].parts[0].soup;
    double zcut = bb.lo.z + 0.7 * (bb.hi.z - bb.lo.z);
    double plan_above = 0, plan_all = 0;
    for (std::size_t t = 0; t < soup.size(); ++t) {
      double a = 0.5 * normal_z(soup, t);
      if (a <= 0) continue;
      plan_all += a;
      if (soup.corner(t, 0).z > zcut && soup.corner(t, 1).z > zcut && soup.corner(t, 2).z > zcut)
        plan_above += a;
    }
    if (r >= 40) {
      REQUIRE(plan_above > 0);
      REQUIRE(plan_above < 0.01 * plan_all);
    }
  }
}

TEST_CASE("basin: formations tile the box and share interface vertices", "[generate]") {
  for (int layers : {1, 3, 5, 40}) {
    int r = layers == 5 ? 40 : 10;
    auto model = hulk::make_basin(layers, r);
    INFO("layers " << layers << " resolution " << r);
    REQUIRE(model.solids.size() == std::size_t(layers));
    check_model(model);
    Q sum = 0;
    for (std::size_t k = 0; k < model.solids.size(); ++k) {
      REQUIRE(model.solids[k].material == int(k) + 1);
      REQUIRE(model.solids[k].parts.size() == 1);
      sum += exact_volume(model.solids[k].parts[0].soup);
    }
    REQUIRE(sum == box_volume(model.box));  // exactly, in rationals
    double dsum = 0;
    for (const auto& s : model.solids) dsum += s.volume;
    REQUIRE(std::abs(dsum - model.box.volume()) <= 1e-12 * model.box.volume());
    for (std::size_t k = 0; k + 1 < model.solids.size(); ++k)
      check_shared_interface(model.solids[k].parts[0].soup, model.solids[k + 1].parts[0].soup);
    if (layers == 5) check_tiling(model, 300);
  }
}

TEST_CASE("faulted: every formation has two closed parts; blocks tile the box", "[generate]") {
  // (layers, resolution): coarse, medium, the committed example, and thin layers (40) whose
  // slipped bottom formation is only ~7 m thick next to the fault.
  for (auto [layers, r] : {std::pair{4, 8}, {4, 24}, {5, 40}, {40, 16}}) {
    auto model = hulk::make_faulted(layers, r);
    INFO("layers " << layers << " resolution " << r);
    REQUIRE(model.solids.size() == std::size_t(layers));
    check_model(model);
    Q sum = 0;
    for (const auto& s : model.solids) {
      REQUIRE(s.parts.size() == 2);
      for (const auto& p : s.parts) sum += exact_volume(p.soup);
    }
    REQUIRE(sum == box_volume(model.box));
    for (int side = 0; side < 2; ++side)
      for (std::size_t k = 0; k + 1 < model.solids.size(); ++k)
        check_shared_interface(model.solids[k].parts[side].soup, model.solids[k + 1].parts[side].soup);
    // A rigid normal slip: along every row y, the west (hanging-wall) block's interfaces meet
    // the fault exactly `throw` = H / (2 layers) lower than the east block's (up to the 2^-9 z
    // lattice). Formation 2's parts hold interfaces 1 and 2 on the fault.
    auto fault_z = [&](const hulk::TriangleSoup& s) {
      std::map<double, std::vector<double>> by_row;
      for (const auto& p : s.points)
        if (p.x == 2000 + 0.5 * (p.z + 1000)) by_row[p.y].push_back(p.z);
      for (auto& [y, zs] : by_row) std::sort(zs.begin(), zs.end());
      return by_row;
    };
    auto west = fault_z(model.solids[1].parts[0].soup), east = fault_z(model.solids[1].parts[1].soup);
    const double throw_ = 2000.0 / (2 * layers);
    REQUIRE(west.size() == east.size());
    REQUIRE(west.size() > 2);
    for (const auto& [y, zs] : west) {
      INFO("y " << y);
      REQUIRE(east.count(y) == 1);
      REQUIRE(zs.size() == 2);
      REQUIRE(east[y].size() == 2);
      for (int i = 0; i < 2; ++i) REQUIRE(std::abs(zs[i] - (east[y][i] - throw_)) <= 1.0 / 256);
    }
    if (r >= 16) check_tiling(model, 300);
  }
}

TEST_CASE("triangle counts: formula matches, target picks the nearest resolution", "[generate]") {
  for (const char* kind : {"dike", "basin", "faulted"})
    for (int r : {4, 7, 16, 33}) {
      INFO(kind << " " << r);
      auto model = hulk::make_model(kind, 3, r);
      REQUIRE(model.triangle_count() == hulk::generated_triangle_count(kind, 3, r));
    }
  for (const char* kind : {"dike", "basin", "faulted"}) {
    std::size_t target = 12'000'000;
    int r = hulk::resolution_for_triangles(kind, 5, target);
    auto dist = [&](int q) {
      auto n = hulk::generated_triangle_count(kind, 5, q);
      return n > target ? n - target : target - n;
    };
    REQUIRE(dist(r) <= dist(r - 1));
    REQUIRE(dist(r) <= dist(r + 1));
    REQUIRE(dist(r) < target / 100);
  }
  REQUIRE_THROWS_AS(hulk::make_basin(0, 10), hulk::InputError);
  REQUIRE_THROWS_AS(hulk::make_dike(2), hulk::InputError);
  REQUIRE_THROWS_AS(hulk::make_model("volcano", 3, 10), hulk::InputError);
}

TEST_CASE("write_model: manifest and STL round trip without loss", "[generate]") {
  namespace fs = std::filesystem;
  auto model = hulk::make_faulted(3, 10);
  for (auto format : {hulk::StlFormat::Binary, hulk::StlFormat::Ascii}) {
    fs::path dir = fs::path(HULK_BINARY_DIR) / "test_generate_out" /
                   (format == hulk::StlFormat::Binary ? "bin" : "ascii");
    fs::remove_all(dir);
    std::string manifest = hulk::write_model(model, dir.string(), format);
    REQUIRE(fs::path(manifest) == dir / "model.json");
    std::ifstream in(manifest);
    auto j = nlohmann::json::parse(in);
    REQUIRE(j["hulk_model"] == 1);
    REQUIRE(j["kind"] == "faulted");
    REQUIRE(j["background_material"] == 0);
    REQUIRE(j["box"].size() == 6);
    REQUIRE(j["box"][2].get<double>() == model.box.lo.z);
    REQUIRE(j["box"][3].get<double>() == model.box.hi.x);
    REQUIRE(j["solids"].size() == model.solids.size());
    for (std::size_t i = 0; i < model.solids.size(); ++i) {
      const auto& s = model.solids[i];
      const auto& js = j["solids"][i];
      REQUIRE(js["name"] == s.name);
      REQUIRE(js["material"] == s.material);
      REQUIRE(js["volume"].get<double>() == s.volume);  // full precision
      REQUIRE(js["files"].size() == s.parts.size());
      for (std::size_t p = 0; p < s.parts.size(); ++p) {
        std::string file = js["files"][p];
        REQUIRE(fs::path(file).filename() == file);  // relative to the manifest
        auto back = hulk::read_stl((dir / file).string());
        const auto& orig = s.parts[p].soup;
        REQUIRE(back.size() == orig.size());
        REQUIRE(back.points.size() == orig.points.size());
        for (std::size_t t = 0; t < orig.size(); ++t)
          for (int k = 0; k < 3; ++k) REQUIRE(back.corner(t, k) == orig.corner(t, k));
      }
    }
  }
}

TEST_CASE("committed data/ examples are exactly what the generator makes", "[generate]") {
  namespace fs = std::filesystem;
  // The commands recorded in data/SOURCES.md.
  struct Example {
    const char* kind;
    int layers, resolution;
  };
  for (auto ex : {Example{"dike", 5, 64}, Example{"basin", 5, 32}, Example{"faulted", 5, 40}}) {
    INFO(ex.kind);
    fs::path dir = fs::path(HULK_SOURCE_DIR) / "data" / ex.kind;
    std::ifstream in(dir / "model.json");
    REQUIRE(in);
    auto j = nlohmann::json::parse(in);
    auto model = hulk::make_model(ex.kind, ex.layers, ex.resolution);
    REQUIRE(j["kind"] == ex.kind);
    REQUIRE(j["solids"].size() == model.solids.size());
    for (std::size_t i = 0; i < model.solids.size(); ++i) {
      const auto& s = model.solids[i];
      REQUIRE(j["solids"][i]["name"] == s.name);
      REQUIRE(j["solids"][i]["volume"].get<double>() == s.volume);
      REQUIRE(j["solids"][i]["files"].size() == s.parts.size());
      for (std::size_t p = 0; p < s.parts.size(); ++p) {
        auto back = hulk::read_stl((dir / j["solids"][i]["files"][p].get<std::string>()).string());
        const auto& orig = s.parts[p].soup;
        REQUIRE(back.size() == orig.size());
        bool same = true;
        for (std::size_t t = 0; t < orig.size() && same; ++t)
          for (int k = 0; k < 3; ++k) same = same && back.corner(t, k) == orig.corner(t, k);
        REQUIRE(same);
      }
    }
  }
}

#ifdef HULK_GEN
TEST_CASE("hulk-gen: writes the model, reports counts, rejects bad arguments", "[generate][cli]") {
  namespace fs = std::filesystem;
  fs::path dir = fs::path(HULK_BINARY_DIR) / "test_generate_out" / "cli";
  fs::remove_all(dir);
  fs::path log = dir.parent_path() / "cli.log";
  auto run = [&](const std::string& args) {
    std::string cmd = std::string(HULK_GEN) + " " + args + " > " + log.string() + " 2>&1";
    int rc = std::system(cmd.c_str());
    std::ifstream in(log);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return std::pair{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, text};
  };
  auto [rc, out] = run("faulted --layers 3 --resolution 12 -o " + dir.string());
  INFO(out);
  REQUIRE(rc == 0);
  auto n = hulk::generated_triangle_count("faulted", 3, 12);
  REQUIRE(out.find(std::to_string(n) + " triangles total") != std::string::npos);
  REQUIRE(out.find("layer3") != std::string::npos);
  auto model = hulk::make_faulted(3, 12);
  std::ifstream in(dir / "model.json");
  REQUIRE(in);
  auto j = nlohmann::json::parse(in);
  REQUIRE(j["solids"].size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    REQUIRE(j["solids"][i]["volume"].get<double>() == model.solids[i].volume);
    for (const auto& f : j["solids"][i]["files"]) REQUIRE(fs::is_regular_file(dir / f.get<std::string>()));
  }

  auto [rc2, out2] = run("dike --target-triangles 1000000 --count");
  REQUIRE(rc2 == 0);
  int r = hulk::resolution_for_triangles("dike", 5, 1000000);
  REQUIRE(out2.find("resolution=" + std::to_string(r) + " triangles=" +
                    std::to_string(hulk::generated_triangle_count("dike", 5, r))) != std::string::npos);

  REQUIRE(run("basin --resolution 2 -o " + dir.string()).first == 2);  // out of range
  REQUIRE(run("basin --layers 0 -o " + dir.string()).first == 2);
  REQUIRE(run("volcano -o " + dir.string()).first != 0);
  REQUIRE(run("basin").first == 2);  // no output directory
}
#endif

// Hidden (run by hand: test_generate "[slow]"): the same CGAL checks at larger resolutions.
TEST_CASE("larger models pass the same checks", "[.][slow]") {
  check_model(hulk::make_dike(400), 1e-10);
  check_model(hulk::make_faulted(5, 200), 1e-10);
  check_model(hulk::make_faulted(40, 100), 1e-10);
  check_model(hulk::make_basin(12, 200), 1e-10);
}
