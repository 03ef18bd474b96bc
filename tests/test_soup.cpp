// The soup primitives that check, repair and the model share: exact welding, edge uses, shells,
// volumes (exact sign, rounded value), shell nesting without a shell cap, splitting by file, and
// a part whose trees share its soup. Oracles: the construction (known cubes, depths, volumes).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>
#include <stdexcept>

#include "hulk/check/check.hpp"
#include "hulk/model/model.hpp"
#include "hulk/repair/repair.hpp"
#include "hulk/soup/nesting.hpp"
#include "hulk/soup/topology.hpp"
#include "hulk/soup/volume.hpp"
#include "test_repair_common.hpp"

using namespace hulk;
using repair_test::grid_cube;

namespace {

TriangleSoup box(Vec3 lo, double size, bool inward = false) { return grid_cube(1, size, lo, inward); }

TriangleSoup merged(const std::vector<TriangleSoup>& parts) {
  TriangleSoup s = parts.at(0);
  for (std::size_t i = 1; i < parts.size(); ++i) append_soup(s, parts[i]);
  return s;
}

// A box [0, 60]^3 holding 5 x 5 x 5 cubic cavities of side 8 at spacing 11; every cavity whose
// index sum is even holds an island cube of side 4: 1 + 125 + 63 = 189 shells. Depths by
// construction: box 0, cavities 1, islands 2. `bad_island` (>= 0) is built inward.
struct Nested {
  TriangleSoup soup;
  std::vector<int> depth;  // per shell, in shell order (order of first triangle)
};
Nested nested(int bad_island = -1) {
  Nested n;
  std::vector<TriangleSoup> parts{box({0, 0, 0}, 60)};
  n.depth.push_back(0);
  int island = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 5; ++k) {
        const Vec3 lo{3.0 + 11 * i, 3.0 + 11 * j, 3.0 + 11 * k};
        parts.push_back(box(lo, 8, true));
        n.depth.push_back(1);
        if ((i + j + k) % 2 == 0) {
          parts.push_back(box({lo.x + 2, lo.y + 2, lo.z + 2}, 4, island == bad_island));
          n.depth.push_back(2);
          ++island;
        }
      }
  n.soup = merged(parts);
  n.soup.name = "nested";
  return n;
}

}  // namespace

TEST_CASE("soup: exact welding merges equal points (and -0 with +0) only") {
  const double next = std::nextafter(1.0, 2.0);
  const WeldMap w = weld_exact({{0, 0, 0}, {-0.0, 0, 0}, {1, 0, 0}, {next, 0, 0}, {1, 0, 0}});
  CHECK(w.canon == std::vector<std::uint32_t>{0, 0, 1, 2, 1});
  CHECK(w.points.size() == 3);
  CHECK(w.merged() == 2);
  CHECK(w.points[2].x == next);
}

TEST_CASE("soup: edge uses come out in (a, b, t, c) order, as a comparison sort gives") {
  // Random triangles over few vertices (long runs per vertex, repeated and collapsed corners),
  // a fan of 200 triangles around one vertex, and a skip mask.
  std::mt19937 rng(11);
  std::vector<Tri> tris;
  for (int t = 0; t < 3000; ++t) {
    std::uniform_int_distribution<std::uint32_t> v(0, t < 1500 ? 40 : 5000);
    tris.push_back({v(rng), v(rng), v(rng)});
  }
  for (std::uint32_t k = 0; k < 200; ++k) tris.push_back({7000, 7001 + k, 7002 + k});
  std::vector<std::uint8_t> skip(tris.size());
  for (auto& x : skip) x = rng() % 5 == 0;
  const std::vector<std::uint8_t>* masks[] = {&skip, nullptr};
  for (const auto* mask : masks) {
    std::vector<soup::EdgeUse> want;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      if (mask && (*mask)[t]) continue;
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t u = tris[t][c], v = tris[t][(c + 1) % 3];
        if (u != v)
          want.push_back({std::min(u, v), std::max(u, v), std::uint32_t(t), std::uint8_t(c), u < v});
      }
    }
    std::sort(want.begin(), want.end(), [](const soup::EdgeUse& x, const soup::EdgeUse& y) {
      return std::tie(x.a, x.b, x.t, x.c) < std::tie(y.a, y.b, y.t, y.c);
    });
    const auto got = mask ? soup::edge_uses(tris, *mask) : soup::edge_uses(tris);
    REQUIRE(got.size() == want.size());
    std::size_t same = 0;
    for (std::size_t i = 0; i < got.size(); ++i)
      same += got[i].a == want[i].a && got[i].b == want[i].b && got[i].t == want[i].t && got[i].c == want[i].c &&
              got[i].forward == want[i].forward;
    CHECK(same == got.size());
  }
  CHECK(soup::edge_uses({}).empty());
}

TEST_CASE("soup: later duplicates are the triangles a sort of vertex sets finds") {
  std::mt19937 rng(5);
  std::vector<Tri> tris;
  std::uniform_int_distribution<std::uint32_t> v(0, 12);  // few vertices: many repeats
  for (int t = 0; t < 4000; ++t) tris.push_back({v(rng), v(rng), v(rng)});
  for (std::uint32_t k = 0; k < 100; ++k) tris.push_back({20, 21 + k % 40, 70 + k % 7});  // a long bucket
  std::vector<std::uint8_t> skip(tris.size());
  for (auto& x : skip) x = rng() % 4 == 0;
  const std::vector<std::uint8_t>* masks[] = {&skip, nullptr};
  for (const auto* mask : masks) {
    std::vector<std::pair<Tri, std::uint32_t>> keys;
    for (std::uint32_t t = 0; t < tris.size(); ++t) {
      if (mask && (*mask)[t]) continue;
      Tri s = tris[t];
      std::sort(s.begin(), s.end());
      keys.push_back({s, t});
    }
    std::sort(keys.begin(), keys.end());
    std::vector<std::uint8_t> want(tris.size(), 0);
    for (std::size_t i = 1; i < keys.size(); ++i) want[keys[i].second] = keys[i].first == keys[i - 1].first;
    const auto got = mask ? soup::later_duplicates(tris, *mask) : soup::later_duplicates(tris);
    CHECK(got == want);
    CHECK(std::count(got.begin(), got.end(), 1) > 1000);
  }
}

TEST_CASE("soup: edge uses, closedness and shells of two cubes") {
  const TriangleSoup s = merged({box({0, 0, 0}, 1), box({3, 0, 0}, 2)});
  const auto uses = soup::edge_uses(s.triangles);
  CHECK(uses.size() == 2 * 36);  // 18 edges per cube, each used twice
  std::size_t edges = 0, consistent = 0;
  soup::for_each_edge(uses, [&](std::size_t i, std::size_t j) {
    ++edges;
    consistent += j - i == 2 && uses[i].forward != uses[i + 1].forward;
  });
  CHECK(edges == 36);
  CHECK(consistent == 36);
  CHECK(soup::closed(s.triangles));
  const soup::Shells sh = soup::shells_of(s.size(), uses);
  REQUIRE(sh.count == 2);
  for (std::size_t t = 0; t < s.size(); ++t) CHECK(sh.of[t] == (t < 12 ? 0u : 1u));
  std::vector<Tri> open(s.triangles.begin() + 1, s.triangles.end());
  CHECK_FALSE(soup::closed(open));
  CHECK_FALSE(soup::closed({}));
}

TEST_CASE("soup: volumes, exact sign and rounded value") {
  const TriangleSoup out = merged({box({0, 0, 0}, 2), box({10, 10, 10}, 3, true)});
  const auto uses = soup::edge_uses(out.triangles);
  const soup::Shells sh = soup::shells_of(out.size(), uses);
  const soup::ShellVolumes v = soup::exact_volumes(out.points, out.triangles, sh.of, sh.count);
  REQUIRE(sh.count == 2);
  CHECK(v.shell_sign == std::vector<int>{1, -1});
  CHECK(v.shell[0] == Approx(8));
  CHECK(v.shell[1] == Approx(-27));
  CHECK(v.total == Approx(-19));
  CHECK(v.total_sign == -1);
  CHECK(soup::rounded_volume(out.points, out.triangles) == Approx(-19));
  // A closed surface of zero volume (two triangles back to back): sign exactly 0.
  const std::vector<Vec3> p{{0, 0, 0}, {1e-300, 0, 0}, {0, 1, 0}};
  const std::vector<Tri> flat{{0, 1, 2}, {0, 2, 1}};
  const soup::ShellVolumes z = soup::exact_volumes(p, flat, {0, 0}, 1);
  CHECK(z.shell_sign[0] == 0);
  CHECK(z.total_sign == 0);
}

TEST_CASE("shell nesting: 189 shells decided exactly, check and repair agree") {
  const Nested good = nested();
  const auto uses = soup::edge_uses(good.soup.triangles);
  const soup::Shells sh = soup::shells_of(good.soup.size(), uses);
  REQUIRE(sh.count == good.depth.size());
  const soup::ShellNesting nest = soup::shell_nesting(good.soup.points, good.soup.triangles, sh.of, sh.count);
  CHECK(nest.decided);
  CHECK(nest.depth == good.depth);
  const SolidCheck c = check_solid(good.soup);
  CHECK(c.shells == good.depth.size());
  CHECK(c.nesting_checked);
  CHECK(c.misoriented_shells.count == 0);
  CHECK(c.valid());

  // One island turned inward: check finds exactly that shell, repair turns exactly it back.
  Nested bad = nested(7);
  const SolidCheck cb = check_solid(bad.soup);
  CHECK(cb.nesting_checked);
  CHECK(cb.misoriented_shells.count == 1);
  CHECK_FALSE(cb.valid());
  const RepairReport r = repair_solid(bad.soup);
  CHECK(r.ok);
  CHECK(r.shells_inverted == 1);
  CHECK(r.triangles_flipped == 0);
  const SolidCheck after = check_solid(bad.soup);
  CHECK(after.valid());
  CHECK(after.volume == Approx(c.volume));
}

TEST_CASE("shell nesting: a shell touching its container is decided by its other vertices") {
  // The inner cube's first vertices lie on the outer box's face x = 0; those at x = 1 decide.
  const TriangleSoup s = merged({box({0, 0, 0}, 4), box({0, 1, 1}, 1, true)});
  const auto uses = soup::edge_uses(s.triangles);
  const soup::Shells sh = soup::shells_of(s.size(), uses);
  const soup::ShellNesting nest = soup::shell_nesting(s.points, s.triangles, sh.of, sh.count);
  CHECK(nest.decided);
  CHECK(nest.depth == std::vector<int>{0, 1});
}

TEST_CASE("split_by_file: a file without triangles keeps the parts and origins aligned") {
  TriangleSoup s = merged({box({0, 0, 0}, 1), box({3, 0, 0}, 1)});
  s.files = {"a.stl", "empty.stl", "c.stl"};
  s.patch_names = {"a", "c"};
  s.file_of_patch = {0, 2};
  for (std::size_t t = 0; t < s.size(); ++t) s.patch[t] = t < 12 ? 0 : 1;
  const std::vector<std::uint32_t> file = file_of_triangles(s);
  CHECK(file[0] == 0);
  CHECK(file[12] == 2);
  std::vector<std::vector<std::uint32_t>> origin;
  const std::vector<TriangleSoup> parts = split_by_file(s, &origin);
  REQUIRE(parts.size() == 2);
  REQUIRE(origin.size() == 2);
  CHECK(parts[1].files == std::vector<std::string>{"c.stl"});
  CHECK(origin[1].front() == 12);
  for (std::size_t p = 0; p < 2; ++p)
    for (std::size_t t = 0; t < parts[p].size(); ++t)
      for (int k = 0; k < 3; ++k) CHECK(parts[p].corner(t, k) == s.corner(origin[p][t], k));
}

TEST_CASE("solid part: trees share the soup, so a moved part still answers; missing trees throw") {
  SolidPart part(box({0, 0, 0}, 2));
  part.build({}, true);
  std::vector<SolidPart> moved;
  moved.push_back(std::move(part));
  for (int i = 0; i < 20; ++i) moved.emplace_back(box({10.0 * (i + 1), 0, 0}, 1));  // reallocates
  const SolidPart& p = moved.front();
  CHECK(p.surface().within({1, 1, 2.5}, 0.25));
  CHECK_FALSE(p.surface().within({1, 1, 2.5}, 0.2));
  CHECK(p.bsp().side({1, 1, 1}) == Side::Inside);
  CHECK_THROWS_AS(moved.back().surface(), std::logic_error);
  CHECK_THROWS_AS(moved.back().bsp(), std::logic_error);
  ModelOptions no_surfaces;
  no_surfaces.build_surfaces = false;
  const Model m = Model::from_soups({box({0, 0, 0}, 2)}, {}, no_surfaces);
  CHECK(m.material_at({1, 1, 1}) == 1);
  CHECK_THROWS_AS(m.surface_within(1, {1, 1, 1}, 1), std::logic_error);
}
