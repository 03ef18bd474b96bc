// The report's distance figures against brute force: for every cycle, the mean and max distance
// of interface-cell centres to their formation's surface (every solid for background cells),
// computed over all triangles with CGAL's point-triangle distance, must match what the mesher
// reports, although it keeps unchanged cells' distances and seeds searches from the previous
// cycle; and the kept/searched split must cover exactly the interface cells.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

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
  }
}
