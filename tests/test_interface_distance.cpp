// The report's distance figures against brute force: for every cycle, the mean and max distance
// of interface-cell centres to their formation's surface (every solid for background cells),
// computed over all triangles with CGAL's point-triangle distance, must match what the mesher
// reports, although it keeps unchanged cells' distances and seeds searches from the previous
// cycle; and the kept/searched split must cover exactly the interface cells. With a sample
// (--distance-sample), the stated 95% interval must hold the exact mean, the same whatever the
// thread count, and a model small enough must say exact.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "hulk/generate/generate.hpp"
#include "hulk/generate/model_of.hpp"
#include "hulk/mesh/mesher.hpp"
#include "hulk/model/model.hpp"

using namespace hulk;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

namespace {

double brute_distance(const Model& model, int material, Vec3 p) {
  double best = std::numeric_limits<double>::infinity();
  K::Point_3 q(p.x, p.y, p.z);
  for (const Solid& s : model.solids()) {
    if (material != model.background() && s.material != material) continue;
    for (const SolidPart& part : s.parts)
      for (const Tri& t : part.soup().triangles) {
        auto pt = [&](int k) {
          Vec3 v = part.soup().points[t[k]];
          return K::Point_3(v.x, v.y, v.z);
        };
        best = std::min(best, CGAL::squared_distance(q, K::Triangle_3(pt(0), pt(1), pt(2))));
      }
  }
  return std::sqrt(best);
}

}  // namespace

TEST_CASE("interface distances: kept and seeded figures equal brute force on every cycle") {
  Model model = model_of(make_faulted(3, 12));
  MeshOptions opt;
  opt.cells = 2048;
  opt.strategy = Strategy::Paper;  // the paper's cycles keep refining (adaptive may stop at cycle 0)
  opt.threads = 2;
  opt.distance_sample = 0;  // --exact-distances
  for (int cycles = 0; cycles <= 3; ++cycles) {
    opt.cycles = cycles;
    MeshResult r = run_mesher(model, opt);
    const CycleReport& rep = r.cycles.back();
    std::vector<std::uint8_t> iface = r.forest.face_neighbor_differs(r.material, 1);
    double sum = 0, mx = 0;
    std::size_t n_iface = 0;
    for (std::size_t n = 0; n < r.forest.size(); ++n) {
      if (!iface[n]) continue;
      double d = brute_distance(model, r.material[n], r.forest.centre(n));
      sum += d;
      mx = std::max(mx, d);
      ++n_iface;
    }
    INFO("cycle " << cycles << ": searched " << rep.distances_searched << ", kept " << rep.distances_kept);
    REQUIRE(n_iface > 0);
    CHECK(rep.interface_cells == n_iface);
    CHECK(rep.distances_searched + rep.distances_kept == n_iface);
    if (cycles > 0) CHECK(rep.distances_kept > 0);
    CHECK(rep.mean_interface_distance == Approx(sum / static_cast<double>(n_iface)).epsilon(1e-9));
    CHECK(rep.max_interface_distance == Approx(mx).epsilon(1e-9));
    CHECK(rep.distance_exact);
    CHECK(rep.distance_ci95 == 0);
  }
}

namespace {

MeshResult run(const Model& model, Strategy strategy, int cycles, std::size_t sample, unsigned threads) {
  MeshOptions opt;
  opt.cells = 2048;
  opt.strategy = strategy;
  opt.cycles = cycles;
  opt.distance_sample = sample;
  opt.threads = threads;
  return run_mesher(model, opt);
}

}  // namespace

// The estimate against the exact figures of the same mesh (the exact run is checked against
// brute force above). A 95% interval misses the truth now and then, so over many (model,
// sample size, cycle) cases: at least 85% of them inside, every one within twice the half-width
// (~4 standard errors), the max a lower bound, the sample near its requested size.
TEST_CASE("interface distances: the sampled mean's 95% interval holds the exact mean") {
  int cases = 0, inside = 0;
  for (const char* name : {"faulted", "basin", "dike"}) {
    const std::string kind = name;
    const Model model = model_of(kind == "faulted" ? make_faulted(3, 12) : kind == "basin" ? make_basin(4, 12) : make_dike(16));
    for (Strategy strategy : {Strategy::Paper, Strategy::Adaptive}) {
      const MeshResult exact = run(model, strategy, 3, 0, 2);
      for (std::size_t sample : {100, 400, 1500}) {
        const MeshResult est = run(model, strategy, 3, sample, 2);
        REQUIRE(est.cycles.size() == exact.cycles.size());
        for (std::size_t c = 0; c < est.cycles.size(); ++c) {
          const CycleReport& e = est.cycles[c];
          const CycleReport& x = exact.cycles[c];
          INFO(name << " " << int(strategy) << " sample " << sample << " cycle " << c << ": estimate "
                    << e.mean_interface_distance << " +- " << e.distance_ci95 << ", exact " << x.mean_interface_distance
                    << ", searched " << e.distances_searched << ", kept " << e.distances_kept << " of "
                    << e.interface_cells);
          REQUIRE(e.interface_cells == x.interface_cells);  // the same mesh: the figures do not steer it
          CHECK(e.distances_searched + e.distances_kept <= e.interface_cells);
          CHECK(e.max_interface_distance <= x.max_interface_distance * (1 + 1e-12));
          if (e.distance_exact) {
            CHECK(e.interface_cells - e.distances_kept <= sample);
            CHECK(e.mean_interface_distance == Approx(x.mean_interface_distance).epsilon(1e-9));
            continue;
          }
          const double candidates = double(e.interface_cells - e.distances_kept);
          CHECK(candidates > double(sample));
          const double expect = std::max(double(sample), std::floor(candidates / 64));
          CHECK(std::abs(double(e.distances_searched) - expect) <= 5 * std::sqrt(expect));
          const double err = std::abs(e.mean_interface_distance - x.mean_interface_distance);
          CHECK(err <= 2 * e.distance_ci95);
          ++cases;
          inside += err <= e.distance_ci95;
        }
      }
    }
  }
  INFO(inside << " of " << cases << " sampled cycles inside their 95% interval");
  WARN(inside << " of " << cases << " sampled cycles inside their 95% interval");
  CHECK(cases >= 15);
  CHECK(inside >= 0.85 * cases);
}

TEST_CASE("interface distances: the sample and its estimate do not depend on the thread count") {
  const Model model = model_of(make_faulted(3, 12));
  const MeshResult one = run(model, Strategy::Paper, 3, 300, 1);
  for (unsigned threads : {2u, 3u}) {
    const MeshResult r = run(model, Strategy::Paper, 3, 300, threads);
    REQUIRE(r.cycles.size() == one.cycles.size());
    bool sampled = false;
    for (std::size_t c = 0; c < r.cycles.size(); ++c) {
      INFO("threads " << threads << " cycle " << c);
      sampled = sampled || !r.cycles[c].distance_exact;
      CHECK(r.cycles[c].distance_exact == one.cycles[c].distance_exact);
      CHECK(r.cycles[c].distances_searched == one.cycles[c].distances_searched);
      CHECK(r.cycles[c].distances_kept == one.cycles[c].distances_kept);
      CHECK(r.cycles[c].mean_interface_distance == one.cycles[c].mean_interface_distance);
      CHECK(r.cycles[c].distance_ci95 == one.cycles[c].distance_ci95);
      CHECK(r.cycles[c].max_interface_distance == one.cycles[c].max_interface_distance);
    }
    CHECK(sampled);
  }
}

TEST_CASE("interface distances: a model within the default sample is exact on every cycle") {
  const Model model = model_of(make_faulted(3, 8));
  MeshOptions opt;  // the default sample size
  opt.grid = std::array<int, 3>{3, 3, 3};
  opt.cycles = 1;
  opt.strategy = Strategy::Paper;
  const MeshResult r = run_mesher(model, opt);
  opt.distance_sample = 0;
  const MeshResult exact = run_mesher(model, opt);
  REQUIRE(r.cycles.size() == exact.cycles.size());
  for (std::size_t c = 0; c < r.cycles.size(); ++c) {
    INFO("cycle " << c << ": " << r.cycles[c].interface_cells << " interface cells, " << r.cycles[c].distances_kept
                  << " kept");
    REQUIRE(r.cycles[c].interface_cells - r.cycles[c].distances_kept <= MeshOptions{}.distance_sample);
    CHECK(r.cycles[c].distance_exact);
    CHECK(r.cycles[c].distance_ci95 == 0);
    CHECK(r.cycles[c].mean_interface_distance == exact.cycles[c].mean_interface_distance);
    CHECK(r.cycles[c].max_interface_distance == exact.cycles[c].max_interface_distance);
  }
}
