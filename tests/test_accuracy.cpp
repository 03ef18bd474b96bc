// The misassigned-volume estimate against brute-force sampling, its zero on lattice-aligned
// interfaces, and the adaptive strategy's volume-preserving coarsening.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "hulk/generate/generate.hpp"
#include "hulk/generate/model_of.hpp"
#include "hulk/mesh/accuracy.hpp"
#include "hulk/mesh/criteria.hpp"
#include "hulk/mesh/mesher.hpp"
#include "hulk/model/model.hpp"
#include "accuracy_test_common.hpp"
#include "slab_model.hpp"

using namespace hulk;
using hulk::test::paper_mesh;

namespace {

struct Sums {
  std::map<int, double> in, out;
  double total = 0;
};

// Every leaf (cut by a surface or not), s^3 sub-cell midpoints, each classified on its own.
Sums brute_force(const Forest& f, const std::vector<std::int32_t>& mat, const Model& model, int s) {
  Sums r;
  for (std::size_t n = 0; n < f.size(); ++n) {
    Box3 b = f.cell_box(n);
    Vec3 e = b.extent();
    double w = f.volume(n) / (s * s * s);
    for (int k = 0; k < s; ++k)
      for (int j = 0; j < s; ++j)
        for (int i = 0; i < s; ++i) {
          Vec3 p{b.lo.x + (i + 0.5) * e.x / s, b.lo.y + (j + 0.5) * e.y / s, b.lo.z + (k + 0.5) * e.z / s};
          int t = model.material_at(p);
          if (t == mat[n]) continue;
          r.in[mat[n]] += w;
          r.out[t] += w;
          r.total += w;
        }
  }
  return r;
}

// The estimate's error bound: volume of the s^3 sub-cells that a surface meets.
double crossed_subcell_volume(const Forest& f, const Model& model, int s) {
  double v = 0;
  for (std::size_t n = 0; n < f.size(); ++n) {
    Box3 b = f.cell_box(n);
    if (!model.surface_meets(b)) continue;
    Vec3 e = b.extent();
    for (int k = 0; k < s; ++k)
      for (int j = 0; j < s; ++j)
        for (int i = 0; i < s; ++i) {
          Box3 c{{b.lo.x + i * e.x / s, b.lo.y + j * e.y / s, b.lo.z + k * e.z / s},
                 {b.lo.x + (i + 1) * e.x / s, b.lo.y + (j + 1) * e.y / s, b.lo.z + (k + 1) * e.z / s}};
          if (model.surface_meets(c)) v += c.volume();
        }
  }
  return v;
}

std::map<int, unsigned __int128> lattice_volumes(const Forest& f, const std::vector<std::int32_t>& mat) {
  std::map<int, unsigned __int128> u;
  for (std::size_t n = 0; n < f.size(); ++n) {
    unsigned __int128 e = f.edge(f.level(n));
    u[mat[n]] += e * e * e;
  }
  return u;
}

}  // namespace

TEST_CASE("misassigned estimate equals brute-force sampling on the same points, and is within its bound of a finer one") {
  Model model = model_of(make_faulted(3, 12));
  MeshResult r = paper_mesh(model, 512, 1);
  const Forest& f = r.forest;

  // Same sub-lattice, every leaf queried: skipping uncut leaves and answering uncut parts once
  // per box must change nothing.
  AccuracyEstimate e8 = estimate_misassigned(f, r.material, model, 8, 2);
  Sums b8 = brute_force(f, r.material, model, 8);
  REQUIRE(e8.misassigned > 0);
  CHECK(e8.misassigned == Approx(b8.total).epsilon(1e-12));
  for (const auto& [m, v] : e8.per_material) {
    CHECK(v.wrongly_in == Approx(b8.in[m]).epsilon(1e-12).margin(1e-9));
    CHECK(v.wrongly_out == Approx(b8.out[m]).epsilon(1e-12).margin(1e-9));
  }
  // The 4^3 estimate and the 8^3 sampling both lie within their crossed sub-cell volume of the
  // true misassigned volume, so they differ by at most the sum of the two bounds.
  AccuracyEstimate e4 = estimate_misassigned(f, r.material, model, 4, 1);
  const double bound4 = crossed_subcell_volume(f, model, 4);
  const double bound = bound4 + crossed_subcell_volume(f, model, 8);
  INFO("4^3 " << e4.misassigned << ", 8^3 " << b8.total << ", bound " << bound);
  CHECK(std::abs(e4.misassigned - b8.total) <= bound);
  double cut_volume = 0;  // the bound is tighter than "every cut cell may be wrong"
  for (std::size_t n = 0; n < f.size(); ++n)
    if (e4.cut[n]) cut_volume += f.volume(n);
  CHECK(bound4 < 0.75 * cut_volume);
  // The run's own report (samples of unchanged leaves reused from cycle 0) carries the same figures.
  CHECK(r.cycles.back().misassigned_box_percent == 100.0 * e4.misassigned / f.box().volume());
}

TEST_CASE("misassigned estimate equals one query per sample for odd and even lattices on a refined forest") {
  // The sampler answers surface-free sub-lattices with one query; per sample and leaf it must
  // give what classifying every sample alone gives, whatever the lattice's split (odd s too).
  Model model = model_of(make_faulted(3, 12));
  MeshResult r = paper_mesh(model, 1000, 2);
  for (int s : {1, 2, 3, 4, 5}) {
    INFO("s = " << s);
    AccuracyEstimate e = estimate_misassigned(r.forest, r.material, model, s, 2);
    Sums b = brute_force(r.forest, r.material, model, s);
    // s = 1 samples the centres, which gave the leaves their materials: nothing is wrong.
    if (s == 1) CHECK(b.total == 0);
    else REQUIRE(e.misassigned > 0);
    CHECK(e.misassigned == Approx(b.total).epsilon(1e-12));
    for (const auto& [m, v] : e.per_material) {
      CHECK(v.wrongly_in == Approx(b.in[m]).epsilon(1e-12).margin(1e-9));
      CHECK(v.wrongly_out == Approx(b.out[m]).epsilon(1e-12).margin(1e-9));
    }
  }
}

TEST_CASE("misassigned estimate is exactly 0 when every interface lies on cell faces") {
  // 8^3 roots over [0,8]^3: cuts at z = 2 and 5 are faces of level-0 cells.
  Model model = test::slabs(Box3{{0, 0, 0}, {8, 8, 8}}, {2, 5});
  Forest f = Forest(model.box(), 8, 8, 8, 3).refined_all(1);
  std::vector<std::int32_t> mat(f.size());
  for (std::size_t n = 0; n < f.size(); ++n) mat[n] = model.material_at(f.centre(n));
  AccuracyEstimate e = estimate_misassigned(f, mat, model, 4, 2);
  CHECK(e.cut_cells > 0);  // boxes touching the interfaces are sampled...
  CHECK(e.misassigned == 0);  // ...and agree everywhere
  for (const auto& [m, v] : e.per_material) {
    CHECK(v.wrongly_in == 0);
    CHECK(v.wrongly_out == 0);
  }
}

TEST_CASE("adaptive coarsening never changes a formation's exact lattice volume") {
  std::size_t merged = 0;
  for (const GeneratedModel& g : {make_faulted(3, 16), make_dike(24)}) {
    Model model = model_of(g);
    MeshOptions opt;
    opt.strategy = Strategy::Adaptive;
    opt.cells = 4096;
    opt.threads = 2;
    for (int c = 0; c <= 3; ++c) {
      opt.cycles = c;
      MeshResult r = run_mesher(model, opt);
      const Forest& f = r.forest;
      AccuracyEstimate acc = estimate_misassigned(f, r.material, model, opt.samples_per_axis, 2);
      // The run reused unchanged leaves' samples from cycle to cycle: same figures as afresh.
      CHECK(r.cycles.back().misassigned_box_percent == 100.0 * acc.misassigned / f.box().volume());
      std::vector<std::uint8_t> differs = f.face_neighbor_differs(r.material, 2);
      FlagInput in{f, r.material, differs, model, r.eps * r.eps, r.max_level, 2};
      FlagResult fr = adaptive_flags(in, acc, r.cycles.back(), opt.targets);
      for (auto& fl : fr.flags)
        if (fl == kRefine) fl = kKeep;  // coarsening alone
      AdaptOptions aopt;
      aopt.max_level = r.max_level;
      Forest next = f.adapt(fr.flags, aopt);
      INFO("cycle " << c << ": " << f.size() << " -> " << next.size() << " leaves");
      merged += f.size() - next.size();
      std::vector<std::int32_t> mat(next.size());
      for (std::size_t n = 0; n < next.size(); ++n) mat[n] = model.material_at(next.centre(n));
      CHECK(lattice_volumes(next, mat) == lattice_volumes(f, r.material));
    }
  }
  CHECK(merged > 0);  // the property was exercised
}

TEST_CASE("solids tiling the box up to their vertices' rounding leave no background formation") {
  // Two slabs over a 10 x 10 x 1 km box at UTM-size coordinates; the top face of the upper one
  // is `gap` below the box's top, and the box is set to the full extent.
  auto run = [](double gap) {
    const Box3 box{{5e5, 5e6, -1000}, {5.1e5, 5.01e6, 0}};
    std::vector<SolidInput> solids;
    solids.push_back({"lower", 1, {test::box_soup({box.lo, {box.hi.x, box.hi.y, -500}}, "lower")}});
    solids.push_back({"upper", 2, {test::box_soup({{box.lo.x, box.lo.y, -500}, {box.hi.x, box.hi.y, -gap}}, "upper")}});
    Model model = Model::from_solids(std::move(solids), {}, 0);
    model.set_box(box);
    return paper_mesh(model, 512, 0);
  };
  // float32 spacing at 5e6 is 0.5: a 1 mm gap is below what rounding makes, 8 m is not.
  MeshResult sliver = run(1e-3);
  CHECK(sliver.cycles.back().materials.count(0) == 0);
  CHECK(sliver.warnings.empty());
  MeshResult gap = run(8);
  REQUIRE(gap.cycles.back().materials.count(0) == 1);
  CHECK(gap.cycles.back().materials.at(0).exact_volume == Approx(1e4 * 1e4 * 8));
  CHECK_FALSE(gap.warnings.empty());  // 8 m under 30 m cells: no background cell at all
}

TEST_CASE("refinement lookahead: samples left in each child's minority, against one query per sample") {
  Model model = model_of(make_faulted(3, 12));
  MeshResult r = paper_mesh(model, 512, 1);
  const Forest& f = r.forest;
  for (int s : {2, 4, 5}) {
    AccuracyEstimate e = estimate_misassigned(f, r.material, model, s, 2);
    std::size_t checked = 0, helps = 0;
    for (std::size_t n = 0; n < f.size(); ++n) {
      if (!e.disagree[n]) continue;
      Box3 b = f.cell_box(n);
      Vec3 x = b.extent();
      std::map<int, std::map<int, int>> per_child;  // child -> material -> samples
      for (int k = 0; k < s; ++k)
        for (int j = 0; j < s; ++j)
          for (int i = 0; i < s; ++i) {
            Vec3 p{b.lo.x + (i + 0.5) * x.x / s, b.lo.y + (j + 0.5) * x.y / s, b.lo.z + (k + 0.5) * x.z / s};
            const int h = (s + 1) / 2;
            ++per_child[(i >= h) + 2 * (j >= h) + 4 * (k >= h)][model.material_at(p)];
          }
      int minority = 0;
      bool tie = false;
      std::map<int, int> delta{{r.material[n], -s * s * s}};
      for (const auto& [c, counts] : per_child) {
        int all = 0, best = 0, leader = 0, leaders = 0;
        for (const auto& [m, k] : counts) {
          all += k;
          if (k > best) best = k, leader = m, leaders = 1;
          else if (k == best) ++leaders;
        }
        minority += all - best;
        tie = tie || leaders > 1;
        delta[leader] += all;
      }
      INFO("s = " << s << ", leaf " << n);
      CHECK(e.after_refine[n] == minority);
      std::map<int, int> got;
      int sum = 0;
      for (const auto& [m, d] : e.refine_delta[n]) {
        CHECK(d != 0);
        got[m] = d;
        sum += d;
      }
      CHECK(sum == 0);  // refinement moves volume between materials, never creates it
      if (!tie) {  // a tied child may go either way
        std::erase_if(delta, [](const auto& p) { return p.second == 0; });
        CHECK(got == delta);
      }
      CHECK(e.after_refine[n] <= e.disagree[n]);
      helps += e.after_refine[n] < e.disagree[n];
      ++checked;
    }
    CHECK(checked > 20);
    CHECK(helps > 0);
  }
}

TEST_CASE("the per-leaf sampler gives every leaf what the forest's estimate gives it") {
  // The distributed mesher samples leaf by leaf (LeafSampler); its records must be the serial
  // estimate's, lookahead included, for the selection by need to decide the same.
  Model model = model_of(make_faulted(3, 12));
  MeshResult r = paper_mesh(model, 1000, 2);
  const Forest& f = r.forest;
  for (int s : {2, 3, 4}) {
    INFO("s = " << s);
    AccuracyEstimate e = estimate_misassigned(f, r.material, model, s, 2);
    LeafSampler sampler(model, s);
    LeafSamples leaf;
    std::size_t cut = 0, looked = 0;
    for (std::size_t n = 0; n < f.size(); ++n) {
      sampler.sample(f.cell_box(n), r.material[n], leaf);
      INFO("leaf " << n);
      REQUIRE(leaf.cut == bool(e.cut[n]));
      CHECK(leaf.disagree == e.disagree[n]);
      CHECK(leaf.other == e.other[n]);
      CHECK(leaf.after_refine == e.after_refine[n]);
      CHECK(std::ranges::equal(leaf.wrong, e.wrong[n]));
      CHECK(std::ranges::equal(leaf.refine_delta, e.refine_delta[n]));
      cut += leaf.cut;
      looked += !leaf.refine_delta.empty();
    }
    CHECK(cut > 100);
    CHECK(looked > 20);
  }
}

TEST_CASE("the estimate's tallies and figures do not depend on the thread count") {
  // The tallies are gathered per block of leaves and the block size follows the thread count:
  // laid out in leaf order, they must come out the same, as must every figure summed from them.
  Model model = model_of(make_faulted(3, 12));
  MeshResult r = paper_mesh(model, 1000, 2);
  // Enough leaves that the blocks differ between the thread counts (at least 64 leaves each).
  REQUIRE(r.forest.size() > 16 * 64 * 3);
  const AccuracyEstimate one = estimate_misassigned(r.forest, r.material, model, 4, 1);
  REQUIRE(one.wrong.size() == r.forest.size());
  REQUIRE(one.refine_delta.size() == r.forest.size());
  CHECK(one.wrong.items.size() > 100);
  CHECK(one.refine_delta.items.size() > 100);
  for (unsigned threads : {2u, 3u, 7u}) {
    INFO("threads " << threads);
    const AccuracyEstimate e = estimate_misassigned(r.forest, r.material, model, 4, threads);
    CHECK(e.wrong == one.wrong);
    CHECK(e.refine_delta == one.refine_delta);
    CHECK(e.cut == one.cut);
    CHECK(e.disagree == one.disagree);
    CHECK(e.after_refine == one.after_refine);
    CHECK(e.other == one.other);
    CHECK(e.misassigned == one.misassigned);
    REQUIRE(e.per_material.size() == one.per_material.size());
    for (const auto& [m, v] : one.per_material) {
      CHECK(e.per_material.at(m).wrongly_in == v.wrongly_in);
      CHECK(e.per_material.at(m).wrongly_out == v.wrongly_out);
    }
  }
}

TEST_CASE("where solids overlap, each sample is the first solid's that holds it, as one query per sample gives") {
  // The sampler asks a later solid only about the samples no earlier one holds; with three
  // overlapping boxes (not on the lattice) and a solid of two parts, that must not change what
  // each sample gets.
  using hulk::test::box_soup;
  std::vector<SolidInput> solids;
  solids.push_back({"a", 7, {box_soup(Box3{{0.13, 0.11, 0.17}, {0.71, 0.69, 0.73}}, "a")}});
  solids.push_back({"b", 3,
                    {box_soup(Box3{{0.4, 0.2, 0.31}, {0.93, 0.8, 0.97}}, "b1"),
                     box_soup(Box3{{0.05, 0.75, 0.05}, {0.35, 0.95, 0.4}}, "b2")}});
  solids.push_back({"c", 5, {box_soup(Box3{{0.27, 0.05, 0.05}, {0.61, 0.9, 0.55}}, "c")}});
  Model model = Model::from_solids(std::move(solids), {}, 0);
  model.set_box(Box3{{0, 0, 0}, {1, 1, 1}});
  Forest f = Forest(Box3{{0, 0, 0}, {1, 1, 1}}, 3, 3, 3, 4).refined_all(1);
  std::vector<std::int8_t> flags(f.size(), kKeep);
  for (std::size_t n = 0; n < f.size(); n += 3) flags[n] = kRefine;
  f = f.adapt(flags);
  std::vector<std::int32_t> mat(f.size());
  for (std::size_t n = 0; n < f.size(); ++n) mat[n] = model.material_at(f.centre(n));
  for (int s : {4, 6}) {
    INFO("s = " << s);
    AccuracyEstimate e = estimate_misassigned(f, mat, model, s, 2);
    Sums b = brute_force(f, mat, model, s);
    REQUIRE(b.total > 0);
    CHECK(e.misassigned == Approx(b.total).epsilon(1e-12));
    for (int m : {0, 3, 5, 7}) {
      CHECK(e.per_material[m].wrongly_in == Approx(b.in[m]).epsilon(1e-12).margin(1e-12));
      CHECK(e.per_material[m].wrongly_out == Approx(b.out[m]).epsilon(1e-12).margin(1e-12));
    }
    // Samples where the later solids lie under an earlier one are the earlier one's: solid c
    // (inside a and b for most of its volume) gets less than its box.
    CHECK(b.out[5] + b.in[5] > 0);
  }
}

TEST_CASE("the estimate after an adapt, from the previous one and the provenance, equals one from scratch") {
  // Unchanged leaves take their samples over; children of an uncut leaf and merges of uncut
  // families are known uncut without a look. Neither may change a figure.
  Model model = model_of(make_faulted(3, 12));
  MeshResult r = paper_mesh(model, 2000, 1);
  const Forest& f = r.forest;
  const AccuracyEstimate before = estimate_misassigned(f, r.material, model, 4, 2);
  std::mt19937 rng(3);
  std::vector<std::int8_t> flags(f.size(), kKeep);
  std::size_t uncut_refined = 0;
  for (std::size_t n = 0; n < f.size(); ++n) {
    const unsigned u = rng() % 10;
    flags[n] = u < 3 ? kRefine : (u < 8 ? kCoarsen : kKeep);
    uncut_refined += flags[n] == kRefine && !before.cut[n];
  }
  REQUIRE(uncut_refined > 0);
  std::vector<Provenance> from;
  const Forest g = f.adapt(flags, {}, &from);
  std::vector<std::int32_t> mat(g.size());
  for (std::size_t n = 0; n < g.size(); ++n) mat[n] = model.material_at(g.centre(n));
  std::size_t merged = 0, refined = 0;
  for (const Provenance& p : from) {
    merged += p.kind == Origin::Coarsened;
    refined += p.kind == Origin::Refined;
  }
  REQUIRE(merged > 0);
  REQUIRE(refined > 0);
  for (unsigned threads : {1u, 2u}) {
    const AccuracyEstimate next = estimate_misassigned(g, mat, model, 4, threads, &before, &from);
    const AccuracyEstimate fresh = estimate_misassigned(g, mat, model, 4, threads);
    CHECK(next.reused > 0);
    REQUIRE(next.cut == fresh.cut);
    REQUIRE(next.disagree == fresh.disagree);
    REQUIRE(next.other == fresh.other);
    REQUIRE(next.after_refine == fresh.after_refine);
    REQUIRE(next.wrong == fresh.wrong);
    REQUIRE(next.refine_delta == fresh.refine_delta);
    REQUIRE(next.cut_cells == fresh.cut_cells);
    REQUIRE(next.misassigned == fresh.misassigned);
    for (const auto& [m, v] : fresh.per_material) {
      REQUIRE(next.per_material.at(m).wrongly_in == v.wrongly_in);
      REQUIRE(next.per_material.at(m).wrongly_out == v.wrongly_out);
    }
  }
}
