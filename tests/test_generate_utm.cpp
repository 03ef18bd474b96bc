// The utm kind (issue 14's real-export stand-in): the same exact checks as every generated model
// (float32, closed, manifold, outward, no self-intersection, exact volumes, tiling), and the
// features it exists for: UTM coordinates, 20 formations with slivers, pinch-outs and wedges,
// a fault, nearly flat interfaces, long thin triangles; deterministic.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "hulk/generate/generate.hpp"
#include "test_generate_common.hpp"

using namespace gentest;

namespace {

double norm(hulk::Vec3 v) { return std::sqrt(hulk::dot(v, v)); }

const hulk::GeneratedSolid& solid_named(const hulk::GeneratedModel& m, const std::string& name) {
  for (const auto& s : m.solids)
    if (s.name == name) return s;
  FAIL("no solid " << name);
  return m.solids.front();
}

// Longest edge over the height on it (about 1.15 for an equilateral triangle).
double aspect(const hulk::TriangleSoup& s, const hulk::Tri& t) {
  hulk::Vec3 a = s.points[t[0]], b = s.points[t[1]], c = s.points[t[2]];
  double area2 = norm(hulk::cross(b - a, c - a));
  double l = std::max({norm(b - a), norm(c - b), norm(a - c)});
  return l * l / area2;
}

}  // namespace

TEST_CASE("utm: closed, outward, float32, exact volumes, tiles its UTM box", "[generate][utm]") {
  for (int r : {16, 40}) {
    INFO("resolution " << r);
    auto m = hulk::make_model("utm", 0, r);
    REQUIRE(m.kind == "utm");
    REQUIRE(m.solids.size() == 20u);
    // float32 coordinates, closed, outward, no self-intersection, stored volumes exact; CGAL's
    // double volume loses ~1e-11 relative on 2.5 m slivers at UTM offsets (ours is exact).
    check_model(m, 1e-9);
    Q total = 0;
    for (const auto& s : m.solids)
      for (const auto& p : s.parts) total += exact_volume(p.soup);
    REQUIRE(total == box_volume(m.box));
    check_tiling(m, 1500);
    REQUIRE(m.triangle_count() == hulk::generated_triangle_count("utm", 0, r));
    REQUIRE(m.box.lo.x == 500000);
    REQUIRE(m.box.lo.y == 5000000);
  }
  for (int layers : {15, 25}) {
    auto m = hulk::make_model("utm", layers, 24);
    REQUIRE(m.solids.size() == std::size_t(layers));
    check_model(m, 1e-9);
  }
}

TEST_CASE("utm: volumes are the intended thicknesses times the plan", "[generate][utm]") {
  auto m = hulk::make_model("utm", 0, 60);
  const double lx = 40000, ly = 16000, plan = lx * ly;
  // Formations between two interior interfaces keep their nominal thickness (the fold is
  // parallel, the undulations average out to < 1% of the area, the fault gap is 100-300 m of lx).
  struct Want {
    const char* name;
    double volume, rel;
  };
  const Want want[] = {
      {"layer3", 4 * plan, 0.03},   {"layer4", 150 * plan, 0.02},   {"layer6", 2.5 * plan, 0.03},
      {"layer16", 8 * plan, 0.03},  {"layer19", 5 * plan, 0.03},    {"layer17", 200 * plan, 0.02},
      // Pinch-outs: full west of line - 6 km, linear to zero at the line (10, 16, 18 km).
      {"layer5_pinch", 30 * (10000 - 3000) * ly, 0.05},
      {"layer11_pinch", 25 * (16000 - 3000) * ly, 0.05},
      {"layer18_pinch", 35 * (18000 - 3000) * ly, 0.05},
      // Growth wedges: zero at their line, full at the fault (x = 22000 at mid-depth).
      {"layer8_wedge", 55 * 0.5 * (22000 - 12000) * ly, 0.12},
      {"layer15_wedge", 45 * 0.5 * (22000 - 14000) * ly, 0.12},
  };
  for (const Want& w : want) {
    const auto& s = solid_named(m, w.name);
    INFO(w.name << ": volume " << s.volume << ", intended " << w.volume);
    CHECK(std::abs(s.volume - w.volume) <= w.rel * w.volume);
  }
  // Pinch-outs and wedges exist in the hanging wall only (one part), the others in both blocks.
  for (const auto& s : m.solids) {
    bool special = s.name.find("_pinch") != std::string::npos || s.name.find("_wedge") != std::string::npos;
    CHECK(s.parts.size() == (special ? 1u : 2u));
  }
}

TEST_CASE("utm: nearly coplanar neighbours above the unconformity, long thin triangles", "[generate][utm]") {
  auto m = hulk::make_model("utm", 0, 60);
  // layer16 (8 m) lies above the unconformity: in the footwall (no wedge below it tilts it) its
  // top and bottom have a few cm of relief over 40 km.
  const auto& part = solid_named(m, "layer16").parts.at(1).soup;
  REQUIRE(part.name.find("_east") != std::string::npos);
  std::size_t steep = 0, caps = 0;
  std::set<std::vector<double>> normals;
  for (const auto& t : part.triangles) {
    hulk::Vec3 n = hulk::cross(part.points[t[1]] - part.points[t[0]], part.points[t[2]] - part.points[t[0]]);
    double h = std::hypot(n.x, n.y), len = norm(n);
    if (std::abs(n.z) < 0.5 * len) continue;  // walls
    ++caps;
    steep += h > 1e-4 * len;
    normals.insert({n.x / len, n.y / len});
  }
  CHECK(caps > 500);
  CHECK(steep == 0);                   // every cap triangle within 1e-4 rad of horizontal
  CHECK(normals.size() > caps / 4);    // yet not coplanar: rounding and relief tilt them apart
  // Long thin triangles: like the RINGMesh exports (p95 aspect 16-280), the p95 is above 15.
  std::vector<double> a;
  for (const auto& s : m.solids)
    for (const auto& p : s.parts)
      for (const auto& t : p.soup.triangles) a.push_back(aspect(p.soup, t));
  std::sort(a.begin(), a.end());
  CHECK(a[a.size() * 95 / 100] > 15);
  CHECK(a[a.size() / 2] < 10);
}

TEST_CASE("utm: deterministic, sizes by target", "[generate][utm]") {
  auto a = hulk::make_model("utm", 0, 30), b = hulk::make_model("utm", 0, 30);
  REQUIRE(a.solids.size() == b.solids.size());
  for (std::size_t i = 0; i < a.solids.size(); ++i) {
    REQUIRE(a.solids[i].volume == b.solids[i].volume);
    REQUIRE(a.solids[i].parts.size() == b.solids[i].parts.size());
    for (std::size_t k = 0; k < a.solids[i].parts.size(); ++k) {
      const auto &pa = a.solids[i].parts[k].soup, &pb = b.solids[i].parts[k].soup;
      REQUIRE(pa.triangles == pb.triangles);
      REQUIRE(pa.points.size() == pb.points.size());
      for (std::size_t v = 0; v < pa.points.size(); ++v) REQUIRE((pa.points[v].x == pb.points[v].x && pa.points[v].y == pb.points[v].y && pa.points[v].z == pb.points[v].z));
    }
  }
  for (double target : {1e5, 1e6, 1.2e7}) {
    int r = hulk::resolution_for_triangles("utm", 0, std::size_t(target));
    double n = double(hulk::generated_triangle_count("utm", 0, r));
    CHECK(std::abs(n - target) < 0.02 * target);
  }
}
