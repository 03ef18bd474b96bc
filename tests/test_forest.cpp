// Forest tests against brute-force oracles (pairwise geometry on small forests).
#include <algorithm>
#include <catch2/catch.hpp>
#include <random>
#include <set>
#include <utility>

#include "hulk/forest/forest.hpp"

using namespace hulk;

namespace {

struct IBox {
  std::int64_t lo[3], hi[3];
};
IBox ibox(const Forest& f, std::size_t n) {
  const Octant& o = f[n];
  const std::int64_t s = f.edge(o.level);
  return {{o.x, o.y, o.z}, {o.x + s, o.y + s, o.z + s}};
}
// Dimension of the closed intersection of two boxes (-1: disjoint, 0 vertex, 1 edge, 2 face,
// 3 overlap).
int contact_dim(const IBox& a, const IBox& b) {
  int dim = 0;
  for (int k = 0; k < 3; ++k) {
    std::int64_t lo = std::max(a.lo[k], b.lo[k]), hi = std::min(a.hi[k], b.hi[k]);
    if (lo > hi) return -1;
    if (lo < hi) ++dim;
  }
  return dim;
}

// Independent balance oracle: all pairs that touch (vertex mode) or share a face (face mode).
bool brute_balanced(const Forest& f, Balance mode) {
  for (std::size_t a = 0; a < f.size(); ++a)
    for (std::size_t b = a + 1; b < f.size(); ++b) {
      int d = contact_dim(ibox(f, a), ibox(f, b));
      if (d < 0 || (mode == Balance::Face && d != 2)) continue;
      if (std::abs(f.level(a) - f.level(b)) > 1) return false;
    }
  return true;
}

// Leaves across face `face` of leaf n by brute force: face contact of positive area on that side.
std::vector<std::uint32_t> brute_face_neighbors(const Forest& f, std::size_t n, int face) {
  std::vector<std::uint32_t> out;
  IBox a = ibox(f, n);
  const int ax = face / 2;
  for (std::size_t m = 0; m < f.size(); ++m) {
    if (m == n) continue;
    IBox b = ibox(f, m);
    if (contact_dim(a, b) != 2) continue;
    if ((face & 1) ? b.lo[ax] == a.hi[ax] : b.hi[ax] == a.lo[ax]) out.push_back(std::uint32_t(m));
  }
  return out;
}

std::vector<std::int8_t> random_flags(const Forest& f, std::mt19937& rng, double pr, double pc) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::int8_t> flags(f.size(), kKeep);
  // Coarsen flags are drawn per spatial region so that whole families get them.
  for (std::size_t i = 0; i < f.size(); ++i) {
    double r = u(rng);
    if (r < pr) flags[i] = kRefine;
    else if (r < pr + pc) flags[i] = kCoarsen;
  }
  for (std::size_t i = 0; i + 8 <= f.size(); ++i)
    if (flags[i] == kCoarsen && u(rng) < 0.7) {
      for (std::size_t k = i; k < i + 8; ++k) flags[k] = kCoarsen;
      i += 7;
    }
  return flags;
}

void check_provenance(const Forest& old, const Forest& nu, const std::vector<Provenance>& from,
                      const std::vector<std::int8_t>& flags, int max_level) {
  REQUIRE(from.size() == nu.size());
  std::vector<int> covered(old.size(), 0);
  for (std::size_t i = 0; i < nu.size(); ++i) {
    const Octant& o = nu[i];
    const Provenance& p = from[i];
    REQUIRE(p.old < old.size());
    const Octant& src = old[p.old];
    switch (p.kind) {
      case Origin::Same:
        REQUIRE(src == o);
        ++covered[p.old];
        break;
      case Origin::Refined: {
        REQUIRE(int(o.level) == src.level + 1);
        const std::uint32_t s = old.edge(src.level);
        REQUIRE((o.x >= src.x && o.x < src.x + s && o.y >= src.y && o.y < src.y + s &&
                 o.z >= src.z && o.z < src.z + s));
        REQUIRE(src.level < max_level);
        covered[p.old] = 8;
        break;
      }
      case Origin::Coarsened: {
        REQUIRE(src.level >= 1);
        REQUIRE(int(o.level) == src.level - 1);
        REQUIRE(p.old + 8 <= old.size());
        const std::uint32_t s = nu.edge(o.level);
        for (std::uint32_t k = p.old; k < p.old + 8; ++k) {
          const Octant& c = old[k];
          REQUIRE(int(c.level) == o.level + 1);
          REQUIRE((c.x >= o.x && c.x < o.x + s && c.y >= o.y && c.y < o.y + s && c.z >= o.z &&
                   c.z < o.z + s));
          REQUIRE(flags[k] == kCoarsen);  // only flagged leaves are merged
          ++covered[k];
        }
        break;
      }
    }
  }
  // Every old leaf is accounted for; every honoured refine request was executed.
  for (std::size_t k = 0; k < old.size(); ++k) {
    REQUIRE(covered[k] >= 1);
    if (flags[k] == kRefine && old.level(k) < max_level) REQUIRE(covered[k] == 8);
  }
}

}  // namespace

TEST_CASE("morton_less agrees with interleaved keys", "[forest]") {
  std::mt19937 rng(1);
  std::uniform_int_distribution<std::uint32_t> d(0, (1u << 21) - 1);
  auto key = [](std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    std::uint64_t k = 0;
    for (int b = 0; b < 21; ++b)
      k |= std::uint64_t((x >> b) & 1) << (3 * b) | std::uint64_t((y >> b) & 1) << (3 * b + 1) |
           std::uint64_t((z >> b) & 1) << (3 * b + 2);
    return k;
  };
  for (int t = 0; t < 20000; ++t) {
    std::uint32_t a[3] = {d(rng), d(rng), d(rng)}, b[3] = {d(rng), d(rng), d(rng)};
    if (t % 3 == 0) b[t % 2] = a[t % 2];
    REQUIRE(morton_less(a[0], a[1], a[2], b[0], b[1], b[2]) ==
            (key(a[0], a[1], a[2]) < key(b[0], b[1], b[2])));
    REQUIRE(hulk::morton_key21(a[0], a[1], a[2]) == key(a[0], a[1], a[2]));
  }
}

TEST_CASE("root grid and geometry", "[forest]") {
  Box3 box{{-1, 0, 2}, {2, 1, 3.5}};
  Forest f(box, 3, 2, 4, 5);
  REQUIRE(f.size() == 24);
  f.check_invariants(Balance::Vertex);
  REQUIRE(f.coord(0, 0) == -1.0);
  REQUIRE(f.coord(0, f.lattice_extent(0)) == 2.0);
  REQUIRE(f.coord(2, f.lattice_extent(2)) == 3.5);
  Forest g = f.refined_all(2);
  REQUIRE(g.size() == 24 * 64);
  g.check_invariants(Balance::Vertex);
  double vol = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    vol += g.volume(i);
    REQUIRE(g.cell_box(i).contains(g.centre(i)));
  }
  REQUIRE(vol == Approx(box.volume()).epsilon(1e-12));
  // A leaf's parent box holds it, is the box of the leaf its family coarsens into, and is its
  // own box at level 0.
  for (std::size_t i = 0; i < f.size(); ++i) REQUIRE(f.parent_box(i) == f.cell_box(i));
  Forest h = f.refined_all(1);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Box3 p = g.parent_box(i);
    const Box3 c = g.cell_box(i);
    REQUIRE((p.contains(c.lo) && p.contains(c.hi)));
    REQUIRE(p.volume() == Approx(8 * c.volume()).epsilon(1e-12));
    REQUIRE(p == h.cell_box(i / 8));  // refined_all keeps each family together, in parent order
  }
  REQUIRE_THROWS(Forest(box, 0, 1, 1, 3));
  REQUIRE_THROWS(Forest(box, 1 << 13, 1, 1, 20));
}

TEST_CASE("find agrees with a linear scan", "[forest]") {
  // Lattice level 6 finds through Morton keys; 21 with 3 roots along x (3 x 2^21 lattice points,
  // past the keys' 21 bits) through the coordinate comparison.
  for (int lattice : {6, 21}) {
    Forest f(Box3{{0, 0, 0}, {1, 1, 1}}, lattice == 6 ? 2 : 3, 3, 2, lattice);
    std::mt19937 rng(7);
    for (int cycle = 0; cycle < 4; ++cycle) f = f.adapt(random_flags(f, rng, 0.3, 0.0), {Balance::Vertex, 6});
    std::uniform_int_distribution<std::uint32_t> dx(0, f.lattice_extent(0) - 1),
        dy(0, f.lattice_extent(1) - 1), dz(0, f.lattice_extent(2) - 1);
    std::uniform_int_distribution<std::size_t> dh(0, f.size() - 1);
    for (int t = 0; t < 3000; ++t) {
      std::uint32_t p[3] = {dx(rng), dy(rng), dz(rng)};
      std::size_t want = Forest::npos;
      for (std::size_t i = 0; i < f.size(); ++i) {
        IBox b = ibox(f, i);
        if (p[0] >= b.lo[0] && p[0] < b.hi[0] && p[1] >= b.lo[1] && p[1] < b.hi[1] &&
            p[2] >= b.lo[2] && p[2] < b.hi[2])
          want = i;
      }
      REQUIRE(f.find(p[0], p[1], p[2], dh(rng)) == want);
    }
    REQUIRE(f.find(f.lattice_extent(0), 0, 0) == Forest::npos);
  }
}

TEST_CASE("random adapt sequences keep the invariants", "[forest]") {
  for (Balance mode : {Balance::Vertex, Balance::Face}) {
    std::mt19937 rng(mode == Balance::Vertex ? 11 : 12);
    Forest f(Box3{{0, 0, 0}, {3, 2, 2}}, 3, 2, 2, 6);
    AdaptOptions opts{mode, 5};
    for (int cycle = 0; cycle < 12; ++cycle) {
      const double pr = f.size() > 1500 ? 0.03 : 0.25;
      auto flags = random_flags(f, rng, pr, 0.3);
      std::vector<Provenance> from;
      Forest g = f.adapt(flags, opts, &from);
      REQUIRE(f.plan_adapt(flags, opts).count == g.size());
      g.check_invariants(mode);
      REQUIRE(brute_balanced(g, mode));
      for (std::size_t i = 0; i < g.size(); ++i) REQUIRE(g.level(i) <= 5);
      check_provenance(f, g, from, flags, 5);
      f = std::move(g);
    }
    // The ripple must have had work to do for the test to mean anything.
    auto lv = f.count_per_level();
    REQUIRE(lv[4] + lv[5] > 0);
  }
}

TEST_CASE("face neighbours and connections agree with brute force", "[forest]") {
  for (Balance mode : {Balance::Vertex, Balance::Face}) {
    std::mt19937 rng(21);
    Forest f = Forest(Box3{{0, 0, 0}, {2, 2, 1}}, 2, 2, 1, 6).refined_all(1);
    for (int cycle = 0; cycle < 5; ++cycle) f = f.adapt(random_flags(f, rng, 0.25, 0.2), {mode});
    REQUIRE(f.size() > 300);
    std::set<std::pair<std::uint32_t, std::uint32_t>> brute_pairs;
    for (std::size_t n = 0; n < f.size(); ++n)
      for (int face = 0; face < 6; ++face) {
        auto got = f.face_neighbors(n, face);
        auto want = brute_face_neighbors(f, n, face);
        std::sort(got.begin(), got.end());
        REQUIRE(got == want);
        REQUIRE(f.on_boundary(n, face) == want.empty());
        for (auto m : want) brute_pairs.insert({std::min<std::uint32_t>(n, m), std::max<std::uint32_t>(n, m)});
      }
    std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
    std::size_t count = 0;
    f.for_each_face_connection([&](std::size_t fine, int face, std::size_t other) {
      ++count;
      REQUIRE(f.level(fine) >= f.level(other));
      auto nb = f.face_neighbors(fine, face);
      REQUIRE(std::find(nb.begin(), nb.end(), other) != nb.end());
      pairs.insert({std::uint32_t(std::min(fine, other)), std::uint32_t(std::max(fine, other))});
    });
    REQUIRE(count == pairs.size());  // each pair exactly once
    REQUIRE(pairs == brute_pairs);

    std::vector<std::int32_t> val(f.size());
    std::uniform_int_distribution<int> dv(0, 2);
    for (auto& v : val) v = dv(rng) == 0 ? 1 : 0;
    auto d1 = f.face_neighbor_differs(val, 1);
    auto d3 = f.face_neighbor_differs(val, 3);
    REQUIRE(d1 == d3);
    for (std::size_t n = 0; n < f.size(); ++n) {
      bool want = false;
      for (int face = 0; face < 6; ++face)
        for (auto m : brute_face_neighbors(f, n, face)) want |= val[m] != val[n];
      REQUIRE(bool(d1[n]) == want);
    }
  }
}

TEST_CASE("coarsening stops at the roots", "[forest]") {
  Forest roots(Box3{{0, 0, 0}, {1, 1, 1}}, 2, 2, 2, 4);
  Forest f = roots.refined_all(2);
  REQUIRE(f.size() == 8 * 64);
  for (int t = 0; t < 4; ++t) {
    std::vector<std::int8_t> flags(f.size(), kCoarsen);
    std::vector<Provenance> from;
    Forest g = f.adapt(flags, {}, &from);
    g.check_invariants(Balance::Vertex);
    check_provenance(f, g, from, flags, 4);
    f = std::move(g);
  }
  REQUIRE(f.size() == 8);
  REQUIRE(f.leaves() == roots.leaves());
}

TEST_CASE("coarsening never breaks the balance", "[forest]") {
  for (Balance mode : {Balance::Vertex, Balance::Face}) {
    // Refine towards one corner repeatedly: a graded forest.
    Forest f = Forest(Box3{{0, 0, 0}, {1, 1, 1}}, 2, 2, 2, 7).refined_all(3);
    for (int t = 0; t < 2; ++t) {
      std::vector<std::int8_t> flags(f.size(), kKeep);
      flags[0] = kRefine;
      f = f.adapt(flags, {mode});
    }
    f.check_invariants(mode);
    REQUIRE(f.level(0) == 5);
    // Ask everything except the finest family to coarsen; families next to finer cells must stay.
    std::vector<std::int8_t> flags(f.size(), kCoarsen);
    for (std::size_t i = 0; i < f.size(); ++i)
      if (f.level(i) == 5) flags[i] = kKeep;
    std::vector<Provenance> from;
    Forest g = f.adapt(flags, {mode}, &from);
    g.check_invariants(mode);
    REQUIRE(brute_balanced(g, mode));
    REQUIRE(g.size() < f.size());  // something merged
    std::size_t merged = std::count_if(from.begin(), from.end(),
                                       [](const Provenance& p) { return p.kind == Origin::Coarsened; });
    REQUIRE(merged > 0);
    auto lv = g.count_per_level();
    REQUIRE(lv[5] == 8);
    REQUIRE(lv[4] > 0);  // level-4 cells next to the finest family could not merge
    REQUIRE(lv[3] > 0);
    REQUIRE(lv[2] > 0);  // far-field families did merge
  }
}

TEST_CASE("the ripple and the merge tests in parallel give the serial plan", "[forest]") {
  // Enough leaves (over 4 x 32^3) for plan_adapt to split its merge tests over two threads, and
  // mixed levels so that refinement ripples (in rounds, scanned in parallel).
  std::mt19937 rng(5);
  Forest f = Forest(Box3{{0, 0, 0}, {4, 1, 1}}, 4, 1, 1, 7).refined_all(5);
  f = f.adapt(random_flags(f, rng, 0.02, 0.0), {Balance::Vertex, 7});
  REQUIRE(f.size() > 2 * 65536);
  for (Balance mode : {Balance::Vertex, Balance::Face}) {
    const auto flags = random_flags(f, rng, 0.01, 0.5);
    const Forest::AdaptPlan one = f.plan_adapt(flags, {mode, 7, 1});
    const Forest::AdaptPlan two = f.plan_adapt(flags, {mode, 7, 2});
    REQUIRE(one.count == two.count);
    REQUIRE(one.refine == two.refine);
    REQUIRE(one.merge == two.merge);
    const Forest::AdaptPlan three = f.plan_adapt(flags, {mode, 7, 3});
    REQUIRE(three.refine == one.refine);
    REQUIRE(three.merge == one.merge);
    // The ripple forced leaves beyond the flagged ones, and only coarser neighbours of refined ones
    // (the adapted forest is balanced, checked below).
    const auto flagged = std::count(flags.begin(), flags.end(), kRefine);
    CHECK(std::count(two.refine.begin(), two.refine.end(), 1) > flagged);
    const std::size_t merges = std::count(two.merge.begin(), two.merge.end(), 1);
    CHECK(merges > 1000);
    Forest g = f.adapt(two);
    REQUIRE(g.size() == two.count);
    g.check_invariants(mode);
  }
}

TEST_CASE("refine flags at max level are dropped, ripple refines the coarse side", "[forest]") {
  Forest f = Forest(Box3{{0, 0, 0}, {1, 1, 1}}, 1, 1, 1, 8).refined_all(2);
  std::vector<std::int8_t> flags(f.size(), kRefine);
  Forest g = f.adapt(flags, {Balance::Vertex, 2});
  REQUIRE(g.size() == f.size());
  // One deep cell drags its neighbourhood along.
  for (int t = 0; t < 4; ++t) {
    std::vector<std::int8_t> fl(g.size(), kKeep);
    auto lv = g.count_per_level();
    int deepest = int(lv.size()) - 1;
    while (lv[deepest] == 0) --deepest;
    std::size_t pick = 0;
    while (g.level(pick) != deepest) ++pick;
    fl[pick] = kRefine;
    g = g.adapt(fl);
    g.check_invariants(Balance::Vertex);
  }
  auto lv = g.count_per_level();
  REQUIRE(lv[6] == 8);
  REQUIRE(brute_balanced(g, Balance::Vertex));
  REQUIRE_THROWS(g.adapt(std::vector<std::int8_t>(3, kKeep)));
}
