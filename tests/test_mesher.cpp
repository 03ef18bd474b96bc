// The refinement cycles: forest invariants on every cycle, materials against an independent
// oracle (CGAL Side_of_triangle_mesh via a brute-force re-classification), the paper's quality
// trend on the dike, budgets and determinism across thread counts.
#include <catch2/catch.hpp>

#include <cmath>

#include "hulk/generate/model_of.hpp"
#include "hulk/mesh/mesher.hpp"
#include "hulk/model/model.hpp"

using namespace hulk;

namespace {

// Every cycle's forest is checked by re-running the mesher with cycles = 0..n: the forest after
// k cycles must tile the box, be sorted and balanced, and every leaf's material must equal a
// direct query of its centre (so inheritance never guessed wrong).
void check_cycles(const Model& model, MeshOptions opt, int cycles) {
  for (int c = 0; c <= cycles; ++c) {
    opt.cycles = c;
    MeshResult r = run_mesher(model, opt);
    INFO("cycle " << c);
    REQUIRE_NOTHROW(r.forest.check_invariants(opt.balance));
    REQUIRE(r.material.size() == r.forest.size());
    std::size_t wrong = 0;
    for (std::size_t n = 0; n < r.forest.size(); ++n)
      wrong += r.material[n] != model.material_at(r.forest.centre(n));
    CHECK(wrong == 0);
    // adaptive may stop before the last cycle (targets met); paper always runs them all
    REQUIRE(r.cycles.size() <= static_cast<std::size_t>(c + 1));
    if (opt.strategy == Strategy::Paper || r.stop_reason == "cycles")
      REQUIRE(r.cycles.size() == static_cast<std::size_t>(c + 1));
    const CycleReport& last = r.cycles.back();
    CHECK(last.cells == r.forest.size());
    double total = 0;
    for (auto& [m, f] : last.materials) total += f.volume;
    CHECK(total == Approx(r.forest.box().volume()).epsilon(1e-12));
  }
}

}  // namespace

TEST_CASE("background grid is near-cubic and close to the requested count") {
  Box3 b{{0, 0, 0}, {4, 2, 1}};
  auto g = background_grid(b, 32768);
  CHECK(g[0] == 2 * g[1]);
  CHECK(g[1] == 2 * g[2]);
  std::size_t n = std::size_t(g[0]) * g[1] * g[2];
  CHECK(n > 32768 / 2);
  CHECK(n < 32768 * 2);
}

TEST_CASE("dike: invariants and exact materials on every cycle, both balance modes") {
  Model model = model_of(make_dike(24));
  MeshOptions opt;
  opt.cells = 4096;
  for (Strategy s : {Strategy::Paper, Strategy::Adaptive}) {
    opt.strategy = s;
    opt.balance = Balance::Vertex;
    check_cycles(model, opt, 3);
    opt.balance = Balance::Face;
    check_cycles(model, opt, 3);
  }
}

TEST_CASE("basin and faulted: invariants and exact materials on every cycle") {
  MeshOptions opt;
  opt.cells = 2048;
  for (Strategy s : {Strategy::Paper, Strategy::Adaptive}) {
    opt.strategy = s;
    check_cycles(model_of(make_basin(4, 16)), opt, 3);
    check_cycles(model_of(make_faulted(3, 16)), opt, 3);
  }
}

TEST_CASE("dike: volume deviation and mean interface distance fall from cycle 1 to the last") {
  Model model = model_of(make_dike(48));
  MeshOptions opt;  // the paper's defaults: 32768 cells, R = 2, 4 cycles
  opt.strategy = Strategy::Paper;
  opt.threads = 2;
  MeshResult r = run_mesher(model, opt);
  REQUIRE(r.cycles.size() == 5);
  const auto& first = r.cycles[1].materials.at(1);
  const auto& last = r.cycles.back().materials.at(1);
  INFO("deviation " << first.deviation_percent << "% -> " << last.deviation_percent << "%");
  CHECK(std::abs(last.deviation_percent) < std::abs(first.deviation_percent));
  INFO("mean distance " << r.cycles[1].mean_interface_distance << " -> " << r.cycles.back().mean_interface_distance);
  CHECK(r.cycles.back().mean_interface_distance < r.cycles[1].mean_interface_distance);
  // Refinement follows the interface: the finest level holds cells, and far field is coarse.
  CHECK(r.cycles.back().cells_per_level.size() == 7);
  CHECK(r.cycles.back().cells_per_level[0] > 0);
  // Most new leaves inherit their material without a BSP query.
  CHECK(r.cycles.back().inherited > r.cycles.back().queries);
}

TEST_CASE("coarsening after cycle 0 lowers the cell count (the paper's Table 2 shape)") {
  Model model = model_of(make_dike(24));
  MeshOptions opt;  // 32768 background cells from 8^3 roots, as in the paper
  opt.strategy = Strategy::Paper;
  opt.cycles = 1;
  MeshResult r = run_mesher(model, opt);
  REQUIRE(r.cycles.size() == 2);
  CHECK(r.cycles[0].flagged_coarsen > 0);
  CHECK(r.cycles[0].cells == std::size_t(r.grid[0]) * r.grid[1] * r.grid[2]);
  CHECK(r.grid[0] == 4 * r.roots[0]);
  INFO("cells " << r.cycles[0].cells << " -> " << r.cycles[1].cells);
  CHECK(r.cycles[1].cells < r.cycles[0].cells);
}

TEST_CASE("max-cells stops before a cycle that would exceed the budget") {
  Model model = model_of(make_dike(24));
  MeshOptions opt;
  opt.strategy = Strategy::Paper;
  opt.cells = 4096;
  opt.cycles = 6;
  MeshResult full = run_mesher(model, opt);
  REQUIRE(full.cycles.size() >= 3);
  opt.max_cells = full.cycles[2].cells;  // allows exactly two cycles
  MeshResult r = run_mesher(model, opt);
  CHECK(r.stop_reason == "max-cells");
  CHECK(r.forest.size() <= opt.max_cells);
  CHECK(r.forest.size() == full.cycles[2].cells);
}

TEST_CASE("uniform strategy refines every interface cell and never coarsens") {
  Model model = model_of(make_dike(24));
  MeshOptions opt;
  opt.cells = 4096;
  opt.cycles = 2;
  opt.strategy = Strategy::Uniform;
  MeshResult r = run_mesher(model, opt);
  for (const auto& c : r.cycles) {
    CHECK(c.flagged_coarsen == 0);
    CHECK(c.eps_stopped == 0);
  }
  CHECK(r.cycles[1].cells > r.cycles[0].cells);
  CHECK(r.cycles[2].cells > r.cycles[1].cells);
}

TEST_CASE("results do not depend on the thread count") {
  Model model = model_of(make_faulted(3, 16));
  for (Strategy s : {Strategy::Paper, Strategy::Adaptive}) {
    MeshOptions opt;
    opt.strategy = s;
    opt.cells = 4096;
    opt.cycles = 3;
    opt.threads = 1;
    MeshResult a = run_mesher(model, opt);
    opt.threads = 2;
    MeshResult b = run_mesher(model, opt);
    CHECK(a.forest.leaves() == b.forest.leaves());
    CHECK(a.material == b.material);
    CHECK(a.cycles.back().mean_interface_distance == b.cycles.back().mean_interface_distance);
    CHECK(a.cycles.back().misassigned_box_percent == b.cycles.back().misassigned_box_percent);
  }
}

TEST_CASE("points exactly on lattice-aligned interfaces follow the closed-set rule") {
  // Two stacked boxes meeting at z = 1.5 with a grid whose cell centres fall exactly on it.
  auto box_soup = [](const char* name, Vec3 lo, Vec3 hi) {
    TriangleSoup s;
    s.name = name;
    Vec3 c[8];
    for (int i = 0; i < 8; ++i) c[i] = {i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z};
    int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    std::vector<Vec3> corners;
    for (auto& f : q) corners.insert(corners.end(), {c[f[0]], c[f[1]], c[f[2]], c[f[0]], c[f[2]], c[f[3]]});
    weld_into(s, corners);
    return s;
  };
  std::vector<TriangleSoup> soups;
  soups.push_back(box_soup("upper", {0, 0, 1.5}, {3, 3, 3}));
  soups.push_back(box_soup("lower", {0, 0, 0}, {3, 3, 1.5}));
  Model model = Model::from_soups(std::move(soups), {1, 2});
  // Centre z of the middle layer of a 1x1x3 grid = 1.5 exactly: the interface.
  CHECK(model.classify({1.5, 1.5, 1.5}).where == Side::OnBoundary);
  CHECK(model.material_at({1.5, 1.5, 1.5}) == 1);  // first solid in user order wins
  MeshOptions opt;
  opt.grid = std::array<int, 3>{1, 1, 3};
  opt.initial_refinement = 0;
  opt.cycles = 0;
  MeshResult r = run_mesher(model, opt);
  REQUIRE(r.forest.size() == 3);
  CHECK(r.material == std::vector<std::int32_t>{2, 1, 1});
}
