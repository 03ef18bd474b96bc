// The geology kinds (thin, pinchout, wedge): the same CGAL and exact-volume checks as the
// other models, plus the features they exist for: UTM float32 coordinates, a 10:1 box,
// formations far thinner than a default cell, a pinch-out and a hanging-wall wedge.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <utility>
#include <vector>
#include <string>

#include "hulk/common/error.hpp"
#include "hulk/generate/generate.hpp"
#include "test_generate_common.hpp"

using namespace gentest;

namespace {

hulk::Box3 part_bounds(const hulk::TriangleSoup& soup) {
  hulk::Box3 b{soup.points[0], soup.points[0]};
  for (const auto& p : soup.points)
    for (int c = 0; c < 3; ++c) {
      b.lo[c] = std::min(b.lo[c], p[c]);
      b.hi[c] = std::max(b.hi[c], p[c]);
    }
  return b;
}

const hulk::GeneratedSolid& solid_ending(const hulk::GeneratedModel& m, const std::string& suffix) {
  for (const auto& s : m.solids)
    if (s.name.size() >= suffix.size() && s.name.compare(s.name.size() - suffix.size(), suffix.size(), suffix) == 0)
      return s;
  FAIL("no solid named *" << suffix);
  return m.solids.front();
}

// Exact sum of all parts' volumes equals the box volume: the formations tile it.
void check_tiles_exactly(const hulk::GeneratedModel& m) {
  Q total = 0;
  for (const auto& s : m.solids)
    for (const auto& p : s.parts) total += exact_volume(p.soup);
  REQUIRE(total == box_volume(m.box));
}

}  // namespace

TEST_CASE("geology kinds: closed, outward, exact volumes, tile their UTM box", "[generate][geology]") {
  for (const char* kind : {"thin", "pinchout", "wedge"}) {
    for (int r : {16, 40}) {
      INFO(kind << " resolution " << r);
      auto m = hulk::make_model(kind, 0, r);
      REQUIRE(m.kind == kind);
      REQUIRE(m.solids.size() == (std::string(kind) == "pinchout" ? 7u : 9u));
      check_model(m);  // float32 coordinates, closed, outward, no self-intersection, volumes
      check_tiles_exactly(m);
      check_tiling(m, 1500);
      REQUIRE(m.triangle_count() == hulk::generated_triangle_count(kind, 0, r));
      // UTM-size coordinates and a wide flat box.
      REQUIRE(m.box.lo.x == 500000);
      REQUIRE(m.box.lo.y == 5000000);
      REQUIRE((m.box.hi.x - m.box.lo.x) / (m.box.hi.z - m.box.lo.z) == 10);
    }
  }
}

TEST_CASE("geology kinds: formations thinner than a default cell", "[generate][geology]") {
  auto m = hulk::make_model("thin", 0, 24);
  const auto& b = m.box;
  double plan = (b.hi.x - b.lo.x) * (b.hi.y - b.lo.y);
  double box = plan * (b.hi.z - b.lo.z);
  double default_cell = std::cbrt(box / 32768);  // mesh's default --cells, before coarsening
  double thinnest = 1e300;
  int thin = 0;
  for (const auto& s : m.solids) {
    double mean = s.volume / plan;  // mean thickness: every formation spans the whole plan
    thinnest = std::min(thinnest, mean);
    thin += mean < 0.5 * default_cell;
  }
  INFO("default cell " << default_cell << " m, thinnest " << thinnest << " m");
  REQUIRE(thinnest < 0.15 * default_cell);
  REQUIRE(thin >= 4);
}

TEST_CASE("pinchout: one formation thins to zero on a plan column and is absent beyond", "[generate][geology]") {
  for (int r : {16, 48}) {
    INFO("resolution " << r);
    auto m = hulk::make_model("pinchout", 0, r);
    const auto& pinch = solid_ending(m, "_pinch");
    REQUIRE(pinch.parts.size() == 1);
    auto pb = part_bounds(pinch.parts[0].soup);
    double lx = m.box.hi.x - m.box.lo.x, h = lx / r;
    REQUIRE(pb.lo.x == m.box.lo.x);
    REQUIRE(std::abs(pb.hi.x - (m.box.lo.x + 0.6 * lx)) <= 0.5 * h + 1);
    // The pinch line: points on the last column are shared by top and bottom (one vertex each,
    // welded in the shell), so the column holds exactly one point per plan row.
    std::size_t on_edge = 0;
    for (const auto& p : pinch.parts[0].soup.points) on_edge += p.x == pb.hi.x;
    std::size_t rows = static_cast<std::size_t>(std::lround(0.16 * r)) + 1;
    REQUIRE(on_edge == std::max<std::size_t>(rows, 3));
    // Beyond the pinch the formations below and above touch: volumes still tile the box.
    check_tiles_exactly(m);
  }
}

TEST_CASE("wedge: a growth wedge only in the hanging wall, every other formation in two parts", "[generate][geology]") {
  auto m = hulk::make_model("wedge", 0, 40);
  const auto& wedge = solid_ending(m, "_wedge");
  REQUIRE(wedge.parts.size() == 1);
  REQUIRE(wedge.parts[0].file.find("_west") != std::string::npos);
  for (const auto& s : m.solids)
    if (&s != &wedge) REQUIRE(s.parts.size() == 2);
  // West of the fault x = 22000 + (z + 2000) / 2 (local x), starting near 0.3 lx.
  const double x0 = m.box.lo.x;
  for (const auto& p : wedge.parts[0].soup.points) REQUIRE(p.x - x0 <= 22000 + 0.5 * (p.z + 2000));
  auto wb = part_bounds(wedge.parts[0].soup);
  REQUIRE(std::abs(wb.lo.x - x0 - 12000) <= 40000.0 / 40);
  // Its thickness grows linearly from zero at its first column towards the fault:
  // 250 m x rise x (1 +- 0.15), measured between top and bottom points on vertical columns.
  std::map<std::pair<double, double>, std::vector<double>> columns;
  for (const auto& p : wedge.parts[0].soup.points) columns[{p.x, p.y}].push_back(p.z);
  int measured = 0;
  for (const auto& [xy, zs] : columns) {
    double rise = (xy.first - wb.lo.x) / (x0 + 22000 - wb.lo.x);
    bool vertical = xy.first - x0 < 19000;  // east of it the columns fan out towards the fault
    if (zs.size() == 1 && vertical) REQUIRE(xy.first == wb.lo.x);  // the pinch line: one shared point
    if (zs.size() != 2) continue;
    double t = std::abs(zs[1] - zs[0]);
    REQUIRE(t >= 250 * rise * 0.85 - 0.01);
    REQUIRE(t <= 250 * rise * 1.15 + 0.01);
    ++measured;
  }
  REQUIRE(measured > 20);
}

TEST_CASE("geology kinds: many formations, triangle counts and targets", "[generate][geology]") {
  for (const char* kind : {"thin", "pinchout", "wedge"})
    for (int layers : {3, 19, 25})
      for (int r : {12, 30}) {
        INFO(kind << " layers " << layers << " resolution " << r);
        auto m = hulk::make_model(kind, layers, r);
        REQUIRE(m.solids.size() == std::size_t(layers));
        REQUIRE(m.triangle_count() == hulk::generated_triangle_count(kind, layers, r));
        check_tiles_exactly(m);
      }
  int r = hulk::resolution_for_triangles("wedge", 19, 100000);
  auto n = hulk::generated_triangle_count("wedge", 19, r);
  REQUIRE(std::abs(double(n) - 1e5) < 0.05e5);
  REQUIRE_THROWS_AS(hulk::make_model("thin", 2, 20), hulk::InputError);
}
