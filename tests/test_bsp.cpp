// BSP side() against CGAL's Side_of_triangle_mesh (exact predicates) on random points and on
// points exactly on the surface; identical answers for every splitter order.
#include <catch2/catch.hpp>

#include <map>

#include "hulk/common/error.hpp"
#include "test_bsp_common.hpp"

using namespace bsptest;
using hulk::BspOptions;
using hulk::BspOrder;
using hulk::BspTree;

namespace {

struct Tally {
  std::size_t disagree = 0, inside = 0, outside = 0, boundary = 0;
  Vec3 first_bad{};
  Side bad_ours{}, bad_oracle{};
};

Tally compare(const BspTree& tree, const Oracle& oracle, const std::vector<Vec3>& pts) {
  Tally t;
  for (const Vec3& p : pts) {
    Side o = oracle(p);
    Side s = tree.side(p);
    if (o == Side::Inside) ++t.inside;
    if (o == Side::Outside) ++t.outside;
    if (o == Side::OnBoundary) ++t.boundary;
    if (o != s) {
      if (t.disagree == 0) {
        t.first_bad = p;
        t.bad_ours = s;
        t.bad_oracle = o;
      }
      ++t.disagree;
    }
  }
  return t;
}

void report(const char* what, const Tally& t) {
  if (t.disagree)
    UNSCOPED_INFO(what << ": first disagreement at (" << t.first_bad.x << ", " << t.first_bad.y << ", "
                       << t.first_bad.z << "): bsp " << hulk::to_string(t.bad_ours) << ", oracle "
                       << hulk::to_string(t.bad_oracle));
}

// Oracle agreement on uniform, surface and near-surface points for one solid and one order.
void check_solid(const TriangleSoup& s, BspOrder order, std::size_t n_random, std::size_t n_surface,
                 bool surface_exact) {
  BspOptions opt;
  opt.order = order;
  BspTree tree = BspTree::build(s, opt);
  Oracle oracle(s);
  INFO(s.name << " order " << hulk::to_string(order) << ": " << tree.stats().nodes << " nodes, "
              << tree.stats().split_fragments << " cuts, mean leaf depth " << tree.stats().mean_leaf_depth);
  Tally r = compare(tree, oracle, random_points(bbox(s), n_random, 17));
  report("random", r);
  CHECK(r.disagree == 0);
  CHECK(r.inside > n_random / 100);
  CHECK(r.outside > n_random / 100);
  Tally on = compare(tree, oracle, surface_points(s, n_surface, 5, false));
  report("on surface", on);
  CHECK(on.disagree == 0);
  if (surface_exact) CHECK(on.boundary == n_surface);
  CHECK(on.boundary >= n_surface * 9 / 10);
  Tally near = compare(tree, oracle, surface_points(s, n_surface, 6, true));
  report("near surface", near);
  CHECK(near.disagree == 0);
  CHECK(near.inside > 0);
  CHECK(near.outside > 0);
}

}  // namespace

TEST_CASE("orientation convention matches CGAL", "[bsp]") {
  Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  CHECK(hulk::bsp_detail::orientation(a, b, c, {0.3, 0.3, 1}) == 1);
  CHECK(hulk::bsp_detail::orientation(a, b, c, {0.3, 0.3, -1e-300}) == -1);
  CHECK(hulk::bsp_detail::orientation(a, b, c, {5, -7, 0}) == 0);
  // Exactly coplanar but far from axis-aligned: the filter cannot decide.
  Vec3 p{0.125, 0.25, 0.375}, q{1.0625, 0.6875, 2.3125}, r{-0.5, 3.0, 1.25};
  Vec3 m = 0.5 * (q + r);
  CHECK(hulk::bsp_detail::orientation(p, q, r, m) == 0);
}

TEST_CASE("parse_bsp_order", "[bsp]") {
  CHECK(hulk::parse_bsp_order("hybrid") == BspOrder::Hybrid);
  CHECK(hulk::parse_bsp_order("random") == BspOrder::Random);
  CHECK(hulk::parse_bsp_order("input") == BspOrder::Input);
  CHECK_THROWS_AS(hulk::parse_bsp_order("median"), hulk::InputError);
}

TEST_CASE("cube: oracle agreement and exact faces, every order", "[bsp]") {
  TriangleSoup cube = make_cube({0, 0, 0}, {2, 2, 2});
  for (BspOrder o : {BspOrder::Hybrid, BspOrder::Random, BspOrder::Input}) check_solid(cube, o, 100000, 3000, true);
  BspTree tree = BspTree::build(cube);
  // Round points on the faces, edges and corners, and just off them, on a lattice.
  std::size_t on = 0;
  for (int i = -1; i <= 5; ++i)
    for (int j = -1; j <= 5; ++j)
      for (int k = -1; k <= 5; ++k) {
        Vec3 p{0.5 * i, 0.5 * j, 0.5 * k};
        bool inside = p.x > 0 && p.x < 2 && p.y > 0 && p.y < 2 && p.z > 0 && p.z < 2;
        bool closed = p.x >= 0 && p.x <= 2 && p.y >= 0 && p.y <= 2 && p.z >= 0 && p.z <= 2;
        Side want = inside ? Side::Inside : (closed ? Side::OnBoundary : Side::Outside);
        on += want == Side::OnBoundary;
        CHECK(tree.side(p) == want);
      }
  CHECK(on == 98);  // 5^3 - 3^3 lattice points on the surface
  // A point in the plane of a face but off the solid is outside, never boundary.
  CHECK(tree.side({3, 1, 2}) == Side::Outside);
  CHECK(tree.side({-1, -1, 0}) == Side::Outside);
  CHECK(tree.side({2, 2, 2.0000000001}) == Side::Outside);
}

TEST_CASE("sphere: oracle agreement", "[bsp]") {
  TriangleSoup sphere = make_sphere({0.25, -0.5, 0.125}, 1.0, 90, 180);  // 32,040 triangles
  check_solid(sphere, BspOrder::Hybrid, 100000, 20000, true);
  // A convex solid makes every pure auto-partition a chain (each plane has all the rest behind
  // it), so the random and input orders get a coarser sphere and fewer points.
  TriangleSoup small = make_sphere({0.25, -0.5, 0.125}, 1.0, 24, 48);
  check_solid(small, BspOrder::Random, 20000, 5000, true);
  check_solid(small, BspOrder::Input, 20000, 5000, true);
}

TEST_CASE("concave dart: oracle agreement, every order", "[bsp]") {
  TriangleSoup dart = make_dart();
  for (BspOrder o : {BspOrder::Hybrid, BspOrder::Random, BspOrder::Input}) check_solid(dart, o, 100000, 5000, true);
}

TEST_CASE("layered block: plateaus, walls and lattice points on interfaces", "[bsp]") {
  TriangleSoup layer = make_layer(40, 10.0, 1.5);  // 7,040 triangles
  for (BspOrder o : {BspOrder::Hybrid, BspOrder::Random, BspOrder::Input}) check_solid(layer, o, 100000, 10000, true);
  BspTree tree = BspTree::build(layer);
  Oracle oracle(layer);
  // Background lattice (spacing 0.125 across, 0.25 up): many points lie exactly in the plateau
  // planes z=1 and z=5 and in the walls x,y = 0 and 10 (inside and outside the footprint), and
  // in the free splitting planes, which sit halfway between vertex coordinates (0.125 + 0.25 i).
  std::map<Side, std::size_t> seen;
  std::size_t bad = 0;
  for (int i = -8; i <= 88; ++i)
    for (int j = -8; j <= 88; ++j)
      for (int k = 0; k <= 28; ++k) {
        Vec3 p{0.125 * i, 0.125 * j, 0.25 * k};
        Side want = oracle(p);
        ++seen[want];
        bad += tree.side(p) != want;
      }
  CHECK(bad == 0);
  CHECK(seen[Side::OnBoundary] > 16000);
  CHECK(seen[Side::Inside] > 40000);
  CHECK(tree.stats().free_splits > 0);
  // Points in the plateau plane z=5 but outside the footprint are outside.
  CHECK(tree.side({11, 5, 5}) == Side::Outside);
  CHECK(tree.side({5, -0.25, 1}) == Side::Outside);
  CHECK(tree.side({0.125, 0.125, 5}) == Side::OnBoundary);
  CHECK(tree.side({0, 5, 3}) == Side::OnBoundary);
}

TEST_CASE("queries from entry(box), one by one or all together, give side()'s answers at every point of the box", "[bsp]") {
  // Boxes on the layered block's lattice put corners, faces and sample points exactly in plateau
  // planes, walls and free splitting planes; random boxes and point boxes cover the rest.
  TriangleSoup layer = make_layer(40, 10.0, 1.5);
  BspTree tree = BspTree::build(layer);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> cell(-4, 84), up(0, 24), len(0, 6);
  std::uniform_real_distribution<double> u(-0.5, 10.5);
  const hulk::Box3 everything{{-1e9, -1e9, -1e9}, {1e9, 1e9, 1e9}};
  const BspTree::NodeId root = tree.entry(everything);
  std::size_t deeper = 0, checked = 0;
  for (int n = 0; n < 3000; ++n) {
    hulk::Box3 b;
    if (n % 3 == 0) {
      b.lo = {0.125 * cell(rng), 0.125 * cell(rng), 0.25 * up(rng)};
      b.hi = {b.lo.x + 0.125 * len(rng), b.lo.y + 0.125 * len(rng), b.lo.z + 0.25 * (len(rng) % 3)};
    } else if (n % 3 == 1) {
      b.lo = {u(rng), u(rng), u(rng) * 0.6};
      b.hi = {b.lo.x + std::fabs(u(rng)) / 20, b.lo.y + std::fabs(u(rng)) / 20, b.lo.z + std::fabs(u(rng)) / 20};
    } else {
      b.lo = b.hi = {0.125 * cell(rng), 0.125 * cell(rng), 0.25 * up(rng)};
    }
    const BspTree::NodeId e = tree.entry(b);
    // Entering from an enclosing box's entry reaches the same node.
    hulk::Box3 big = b;
    for (int a = 0; a < 3; ++a) {
      big.lo[a] -= 0.5;
      big.hi[a] += 0.5;
    }
    REQUIRE(tree.entry(b, tree.entry(big)) == e);
    deeper += e != root;
    std::vector<Vec3> pts;
    for (int k = 0; k < 27; ++k) {  // corners, face and edge midpoints, centre
      const int c[3] = {k % 3, (k / 3) % 3, k / 9};
      Vec3 p;
      for (int a = 0; a < 3; ++a) p[a] = c[a] == 0 ? b.lo[a] : c[a] == 2 ? b.hi[a] : 0.5 * (b.lo[a] + b.hi[a]);
      if (!b.contains(p)) continue;
      REQUIRE(tree.side(p, e) == tree.side(p));
      pts.push_back(p);
      ++checked;
    }
    // All of them in one descent, from the box's entry and from the root; a repeated point too.
    pts.push_back(pts[n % pts.size()]);
    std::vector<Side> many(pts.size());
    tree.sides(pts, e, many);
    for (std::size_t k = 0; k < pts.size(); ++k) REQUIRE(many[k] == tree.side(pts[k]));
    tree.sides(pts, root, many);
    for (std::size_t k = 0; k < pts.size(); ++k) REQUIRE(many[k] == tree.side(pts[k]));
  }
  // From the root, points anywhere (outside the tree's box too) and on the surface.
  std::vector<Vec3> anywhere = random_points(bbox(layer), 2000, 3);
  for (Vec3 p : surface_points(layer, 1000, 4, false)) anywhere.push_back(p);
  anywhere.push_back({-100, 5, 3});
  std::vector<Side> many(anywhere.size());
  tree.sides(anywhere, root, many);
  std::map<Side, int> seen;
  Oracle oracle(layer);
  for (std::size_t k = 0; k < anywhere.size(); ++k) {
    REQUIRE(many[k] == tree.side(anywhere[k]));
    REQUIRE(many[k] == oracle(anywhere[k]));
    ++seen[many[k]];
  }
  CHECK(seen[Side::OnBoundary] > 500);
  CHECK(seen[Side::Inside] > 100);
  CHECK(seen[Side::Outside] > 100);
  // A subset by index (every third point, one twice): bits for those, the others untouched.
  std::vector<std::uint32_t> ids;
  for (std::uint32_t k = 0; k < anywhere.size(); k += 3) ids.push_back(k);
  ids.push_back(0);
  std::vector<std::uint8_t> bits(anywhere.size(), 7);
  tree.sides(anywhere, ids, root, bits);
  for (std::size_t k = 0; k < anywhere.size(); ++k) {
    if (k % 3) {
      REQUIRE(bits[k] == 7);
      continue;
    }
    const Side want = tree.side(anywhere[k]);
    REQUIRE(bits[k] == (want == Side::OnBoundary ? 3 : want == Side::Inside ? 1 : (bits[k] == 2 ? 2 : 0)));
    REQUIRE((bits[k] & 1) == (want != Side::Outside));
  }
  std::vector<std::uint32_t> bad{static_cast<std::uint32_t>(anywhere.size())};
  CHECK_THROWS(tree.sides(anywhere, bad, root, bits));
  std::vector<Side> wrong_size(3);
  CHECK_THROWS(tree.sides(anywhere, root, wrong_size));
  CHECK(checked > 50000);
  CHECK(deeper > 1500);  // most small boxes skip the top of the tree
}

TEST_CASE("every splitter order gives the same answers", "[bsp]") {
  TriangleSoup solids[] = {make_dart(), make_layer(16, 10.0, 2.0), make_sphere({0, 0, 0}, 2.0, 16, 32)};
  for (const auto& s : solids) {
    BspOptions h, r, i, h2;
    r.order = BspOrder::Random;
    r.seed = 99;
    i.order = BspOrder::Input;
    h2.free_split_threshold = 4;
    h2.candidates = 3;
    h2.seed = 7;
    BspTree th = BspTree::build(s, h), tr = BspTree::build(s, r), ti = BspTree::build(s, i),
            th2 = BspTree::build(s, h2);
    auto pts = random_points(bbox(s), 30000, 3);
    auto on = surface_points(s, 5000, 4, false);
    auto near = surface_points(s, 5000, 8, true);
    pts.insert(pts.end(), on.begin(), on.end());
    pts.insert(pts.end(), near.begin(), near.end());
    std::size_t diff = 0;
    for (const Vec3& p : pts) {
      Side a = th.side(p);
      diff += a != tr.side(p) || a != ti.side(p) || a != th2.side(p);
    }
    INFO(s.name);
    CHECK(diff == 0);
    CHECK(th2.stats().free_splits > 0);
  }
}

TEST_CASE("tree statistics and degenerate triangles", "[bsp]") {
  TriangleSoup s = make_layer(20, 10.0, 1.5);
  // A zero-area sliver glued onto a corner changes nothing.
  s.triangles.push_back({s.triangles[0][0], s.triangles[0][0], s.triangles[0][1]});
  BspTree t = BspTree::build(s);
  const auto& st = t.stats();
  CHECK(st.dropped_degenerate == 1);
  CHECK(st.triangles == s.triangles.size() - 1);
  CHECK(st.plane_classes < st.triangles);  // plateaus and walls merge into classes
  CHECK(st.leaves == st.nodes + 1);
  CHECK(st.max_depth >= st.mean_leaf_depth);
  CHECK(st.memory_bytes > 0);
  CHECK(t.query_nodes_visited({5, 5, 3}) >= 1);
  CHECK(t.bounds() == bbox(s));
  BspTree moved = std::move(t);
  CHECK(moved.side({5, 5, 3}) == Side::Inside);
  TriangleSoup empty;
  BspTree e = BspTree::build(empty);
  CHECK(e.side({0, 0, 0}) == Side::Outside);
}
