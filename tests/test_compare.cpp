// compare_cells against ground truth: constructed changes (one material, one refined cell,
// dropped cells), a brute-force oracle that locates every finest-lattice cell in both forests,
// reordered/renumbered inputs, single-precision points, meshes on no common lattice; the
// Morton key against the forest's order; the compare command's exit codes.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <map>
#include <random>

#include "../src/compare/compare_internal.hpp"
#include "hulk/compare/compare.hpp"
#include "hulk/compare/digest.hpp"
#include "hulk/common/error.hpp"
#include "hulk/io/vtk.hpp"
#include "hulk/io/vtu.hpp"
#include "io_test_common.hpp"

using namespace hulk;

namespace {

// Random adaptive forest with materials from a function of the centre.
Forest random_forest(std::uint32_t seed, int cycles, const Box3& box = {{-10, 5, -3}, {20, 25, 7}}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Forest f = Forest(box, 3, 2, 1, 7).refined_all(1);
  for (int c = 0; c < cycles; ++c) {
    std::vector<std::int8_t> flags(f.size(), kKeep);
    for (std::size_t i = 0; i < f.size(); ++i) flags[i] = u(rng) < 0.15 ? kRefine : (u(rng) < 0.3 ? kCoarsen : kKeep);
    f = f.adapt(flags);
  }
  return f;
}

std::vector<std::int32_t> materials(const Forest& f, double shift) {
  std::vector<std::int32_t> m(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec3 p = f.centre(i);
    m[i] = std::hypot(p.x - 3 - shift, p.y - 14, p.z - 1) < 6 ? 2 : (p.z < 2 + shift ? 1 : 3);
  }
  return m;
}

struct Brute {
  std::map<std::pair<int, int>, double> pairs;
  double size_volume = 0;
  int max_level = 0;
};

// Every finest-lattice cell located in both forests (same box and lattice level).
Brute brute(const Forest& a, const std::vector<std::int32_t>& ma, const Forest& b,
            const std::vector<std::int32_t>& mb) {
  Brute r;
  const int L = a.lattice_level();
  int finest = 0;
  for (auto* f : {&a, &b})
    for (std::size_t i = 0; i < f->size(); ++i) finest = std::max(finest, f->level(i));
  const std::uint32_t step = a.edge(finest);
  const Vec3 h = a.lattice_spacing();
  const double unit = h.x * h.y * h.z * double(step) * step * step;
  std::size_t ia = 0, ib = 0;
  for (std::uint32_t z = 0; z < a.lattice_extent(2); z += step)
    for (std::uint32_t y = 0; y < a.lattice_extent(1); y += step)
      for (std::uint32_t x = 0; x < a.lattice_extent(0); x += step) {
        ia = a.find(x, y, z, ia);
        ib = b.find(x, y, z, ib);
        if (ma[ia] != mb[ib]) r.pairs[{ma[ia], mb[ib]}] += unit;
        if (a.level(ia) != b.level(ib)) {
          r.size_volume += unit;
          r.max_level = std::max(r.max_level, std::abs(a.level(ia) - b.level(ib)));
        }
      }
  (void)L;
  return r;
}

CellBoxes boxes(const Forest& f, const std::vector<std::int32_t>& m) {
  return cell_boxes(HexMesh(f, m), "forest");
}

}  // namespace

TEST_CASE("Morton key orders like the forest, including coordinates beyond 21 bits") {
  std::mt19937 rng(3);
  for (int bits : {5, 21, 24, 31}) {
    std::uniform_int_distribution<std::uint32_t> u(0, (std::uint32_t(1) << bits) - 1);
    for (int k = 0; k < 20000; ++k) {
      const std::uint32_t a[3] = {u(rng), u(rng), u(rng)}, b[3] = {u(rng), u(rng), u(rng)};
      const bool want = morton_less(a[0], a[1], a[2], b[0], b[1], b[2]);
      const bool got = detail::morton(a[0], a[1], a[2]) < detail::morton(b[0], b[1], b[2]);
      REQUIRE(want == got);
    }
  }
}

TEST_CASE("identical meshes, reordered and renumbered, compare equal") {
  HexMesh m = iotest::sample_mesh(false);
  CellBoxes a = cell_boxes(m, "a");
  CellBoxes b = a;
  std::mt19937 rng(9);
  std::vector<std::size_t> perm(b.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  for (std::size_t i = 0; i < perm.size(); ++i) b.box[i] = a.box[perm[i]], b.material[i] = a.material[perm[i]];
  CompareResult r = compare_cells(a, b);
  CHECK(r.identical);
  CHECK(r.mode == "lattice");
  CHECK(r.coverage == "full");
  CHECK(r.matched == m.num_cells());
  CHECK(r.difference_box.empty());
  CHECK(cells_digest(a)["hash"] == cells_digest(b)["hash"]);
}

TEST_CASE("one cell's material changed: exactly that cell and its volume") {
  HexMesh m = iotest::sample_mesh(true);
  CellBoxes a = cell_boxes(m, "a"), b = a;
  const std::size_t c = m.num_cells() / 3;
  b.material[c] = 42;
  CompareResult r = compare_cells(a, b);
  CHECK_FALSE(r.identical);
  CHECK(r.matched == m.num_cells());
  CHECK(r.material_changed.cells == 1);
  CHECK(r.material_changed.volume == Approx(m.cell_volume(c)).epsilon(1e-12));
  REQUIRE(r.material_pairs.size() == 1);
  CHECK(r.material_pairs.begin()->first == std::make_pair(m.material()[c], 42));
  CHECK(r.material_pairs.begin()->second == Approx(m.cell_volume(c)).epsilon(1e-12));
  CHECK(r.only_a.cells == 0);
  CHECK(r.only_b.cells == 0);
  CHECK(r.size_volume == 0);
  CHECK(r.difference_box == m.cell_box(c));
  REQUIRE(r.examples.size() == 1);
  CHECK(r.examples[0].kind == "material");
  CHECK(r.examples[0].box == m.cell_box(c));
  CHECK(cells_digest(a)["hash"] != cells_digest(b)["hash"]);
  // The exact-corner mode finds the same.
  CompareOptions ex;
  ex.exact = true;
  CompareResult e = compare_cells(a, b, ex);
  CHECK(e.mode == "exact");
  CHECK(e.material_changed.cells == 1);
  CHECK(e.material_pairs == r.material_pairs);
}

TEST_CASE("one cell refined: level difference, no material difference") {
  Forest f = Forest(Box3{{0, 0, 0}, {8, 4, 4}}, 2, 1, 1, 6).refined_all(2);
  std::vector<std::int32_t> m = materials(f, 0);
  std::vector<std::int8_t> flags(f.size(), kKeep);
  const std::size_t c = 21;
  flags[c] = kRefine;
  std::vector<Provenance> from;
  Forest g = f.adapt(flags, {}, &from);
  REQUIRE(g.size() == f.size() + 7);  // no ripple in a uniform forest
  std::vector<std::int32_t> mg(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) mg[i] = m[from[i].old];
  CompareResult r = compare_cells(boxes(f, m), boxes(g, mg));
  CHECK_FALSE(r.identical);
  CHECK(r.matched == f.size() - 1);
  CHECK(r.material_pairs.empty());
  CHECK(r.material_changed.cells == 0);
  CHECK(r.max_level_difference == 1);
  CHECK(r.size_volume == Approx(f.volume(c)).epsilon(1e-12));
  CHECK(r.size_box == f.cell_box(c));
  CHECK(r.difference_box == f.cell_box(c));
  CHECK(r.a_refined_in_b.cells == 1);
  CHECK(r.b_coarsened_in_a.cells == 8);
  CHECK(r.only_a.cells == 1);
  CHECK(r.only_b.cells == 8);
  CHECK(r.a_uncovered.cells + r.b_uncovered.cells == 0);
  CHECK(r.a_volume_not_in_b == 0);
  // Swapped sides: the mirror figures.
  CompareResult s = compare_cells(boxes(g, mg), boxes(f, m));
  CHECK(s.b_refined_in_a.cells == 1);
  CHECK(s.a_coarsened_in_b.cells == 8);
  CHECK(s.max_level_difference == 1);
  // A child of another material: that child's volume as a material difference.
  std::size_t child = 0;
  while (from[child].kind != Origin::Refined) ++child;
  mg[child] = 99;
  CompareResult t = compare_cells(boxes(f, m), boxes(g, mg));
  REQUIRE(t.material_pairs.size() == 1);
  CHECK(t.material_pairs.begin()->first == std::make_pair(m[c], 99));
  CHECK(t.material_pairs.begin()->second == Approx(g.volume(child)).epsilon(1e-12));
}

TEST_CASE("different forests: material pairs, size volume and level difference match a brute-force oracle") {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    Forest a = random_forest(seed, 3), b = random_forest(seed + 100, 3 + seed % 2);
    std::vector<std::int32_t> ma = materials(a, 0), mb = materials(b, 0.7);
    Brute o = brute(a, ma, b, mb);
    CompareResult r = compare_cells(boxes(a, ma), boxes(b, mb));
    INFO("seed " << seed);
    REQUIRE(r.coverage == "full");
    CHECK_FALSE(r.identical);
    REQUIRE(r.material_pairs.size() == o.pairs.size());
    for (auto& [k, v] : o.pairs) CHECK(r.material_pairs[k] == Approx(v).epsilon(1e-9));
    CHECK(r.size_volume == Approx(o.size_volume).epsilon(1e-9));
    CHECK(r.max_level_difference == o.max_level);
    // Both tile the box: nothing uncovered, every cell accounted for.
    CHECK(r.a_volume_not_in_b == Approx(0).margin(1e-6));
    CHECK(r.matched + r.only_a.cells == a.size());
    CHECK(r.matched + r.only_b.cells == b.size());
  }
}

TEST_CASE("dropped cells are reported as not covered, with their volume") {
  Forest f = random_forest(7, 2);
  std::vector<std::int32_t> m = materials(f, 0);
  std::vector<std::uint8_t> keep(f.size(), 1);
  double dropped = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < f.size(); i += 5) keep[i] = 0, dropped += f.volume(i), ++n;
  CellBoxes a = boxes(f, m), b = cell_boxes(HexMesh(f, m, keep), "b");
  CompareResult r = compare_cells(a, b);
  CHECK(r.a_uncovered.cells == n);
  CHECK(r.a_uncovered.volume == Approx(dropped).epsilon(1e-12));
  CHECK(r.a_volume_not_in_b == Approx(dropped).epsilon(1e-12));
  CHECK(r.only_b.cells == 0);
  CHECK(r.matched == f.size() - n);
}

TEST_CASE("single-precision points match within tolerance; exact mode does not") {
  Forest f = random_forest(4, 3, Box3{{0.1, 0.2, 0.3}, {3.3, 2.9, 1.7}});
  std::vector<std::int32_t> m = materials(f, 0);
  CellBoxes a = boxes(f, m), b = a;
  b.float32_points = true;
  for (Box3& x : b.box)
    for (int k = 0; k < 3; ++k) x.lo[k] = float(x.lo[k]), x.hi[k] = float(x.hi[k]);
  CompareResult r = compare_cells(a, b);
  CHECK(r.identical);
  CHECK(r.mode == "lattice-tolerant");
  CHECK(r.lattice.max_deviation > 0);
  CHECK(r.lattice.max_deviation < 1e-3);
  CHECK(cells_digest(a)["hash"] == cells_digest(b)["hash"]);
  CompareOptions ex;
  ex.exact = true;
  CompareResult e = compare_cells(a, b, ex);
  CHECK_FALSE(e.identical);
  CHECK(e.coverage == "identical-cells-only");
}

TEST_CASE("single-precision points far from the origin (UTM-like) still find the lattice") {
  Forest f = random_forest(11, 3, Box3{{500000, 4200000, -3000}, {504000, 4203000, 0}});
  std::vector<std::int32_t> m = materials(f, 0);
  CellBoxes a = boxes(f, m), b = a;
  b.float32_points = true;
  for (Box3& x : b.box)
    for (int k = 0; k < 3; ++k) x.lo[k] = float(x.lo[k]), x.hi[k] = float(x.hi[k]);
  CompareResult r = compare_cells(a, b);
  INFO(r.note << " dev " << r.lattice.max_deviation);
  CHECK(r.identical);
  CHECK(r.mode == "lattice-tolerant");
}

TEST_CASE("meshes on no common lattice fall back to exact matching") {
  HexMesh m = iotest::sample_mesh(false);
  CellBoxes a = cell_boxes(m, "a"), b = a;
  double hmin = 1e300;
  for (const Box3& x : a.box) hmin = std::min(hmin, x.hi.x - x.lo.x);
  for (Box3& x : b.box) x.lo.x += 0.3 * hmin, x.hi.x += 0.3 * hmin;  // off-lattice shift
  CompareResult r = compare_cells(a, b);
  CHECK(r.mode == "exact");
  CHECK(r.matched == 0);
  CHECK(r.only_a.cells == a.size());
  CHECK(r.only_b.cells == b.size());
  CHECK(r.only_a.volume == Approx(m.forest().box().volume()).epsilon(1e-9));
}

TEST_CASE("non-cubic lattice cells and overlapping cells: equal cells only") {
  CellBoxes a;
  for (int i = 0; i < 4; ++i) {
    a.box.push_back(Box3{{3.0 * i, 0, 0}, {3.0 * i + 1, 1, 1}});      // unit cube
    a.box.push_back(Box3{{3.0 * i + 1, 0, 0}, {3.0 * i + 3, 1, 1}});  // 2 x 1 x 1
    a.material.push_back(i);
    a.material.push_back(i + 10);
  }
  CellBoxes b = a;
  b.material[3] = 7;
  CompareResult r = compare_cells(a, b);
  CHECK(r.mode == "lattice");
  CHECK(r.coverage == "identical-cells-only");
  CHECK(r.material_changed.cells == 1);
  CHECK(r.material_changed.volume == Approx(2.0));
  CellBoxes c = a;
  c.box.push_back(a.box[0]);
  c.material.push_back(0);
  CompareResult d = compare_cells(a, c);
  CHECK_FALSE(d.identical);
  CHECK(d.only_b.cells == 1);
}

TEST_CASE("compare command: exit 0 identical, 1 different, 2 unreadable; JSON report") {
  const auto dir = iotest::work_dir("test_compare");
  HexMesh m = iotest::sample_mesh(true);
  const std::string a = (dir / "a.vtu").string(), v = (dir / "a.vtk").string(), c = (dir / "c.vtu").string();
  io::write_vtu(a, m);
  io::write_vtk(v, m);
  std::vector<std::int32_t> mat(m.forest().size(), 0);
  for (std::size_t i = 0; i < m.num_cells(); ++i) mat[m.cell_leaf()[i]] = m.material()[i];
  std::vector<std::uint8_t> keep(m.forest().size(), 0);
  for (std::size_t i = 0; i < m.num_cells(); ++i) keep[m.cell_leaf()[i]] = 1;
  mat[m.cell_leaf()[5]] = 77;
  io::write_vtu(c, HexMesh(m.forest(), mat, keep));
  auto run = [&](const std::string& args) {
    const std::string cmd = std::string(HULK_CLI) + " " + args + " > " + (dir / "out.txt").string() + " 2>&1";
    const int st = std::system(cmd.c_str());
    return WEXITSTATUS(st);
  };
  CHECK(run("compare " + a + " " + v) == 0);
  CHECK(run("compare " + a + " " + c + " --json") == 1);
  const auto j = nlohmann::json::parse(iotest::slurp(dir / "out.txt"));
  CHECK(j["material_changed"]["cells"] == 1);
  CHECK(j["material_pairs"][0]["b"] == 77);
  CHECK(j["material_pairs"][0]["volume"].get<double>() == Approx(m.cell_volume(5)).epsilon(1e-12));
  CHECK(run("compare " + a + " " + (dir / "nope.vtu").string()) == 2);
  std::ofstream((dir / "junk.vtu").string()) << "junk";
  CHECK(run("compare " + (dir / "junk.vtu").string() + " " + a) == 2);
  // Against a digest file.
  CHECK(run("digest " + a + " -o " + (dir / "a.json").string()) == 0);
  CHECK(run("compare " + (dir / "a.json").string() + " " + v) == 0);
  CHECK(run("compare " + (dir / "a.json").string() + " " + c) == 1);
}
