// BSP side() on the utm model (UTM float32 coordinates, slivers, pinch-outs, wedges, nearly flat
// interfaces) against CGAL's Side_of_triangle_mesh, and the parallel build's tree against the
// serial one on a part large enough to be built as subtree tasks.
#include <catch2/catch.hpp>

#include "hulk/generate/generate.hpp"
#include "test_bsp_common.hpp"

using namespace bsptest;
using hulk::BspOptions;
using hulk::BspTree;

TEST_CASE("generated utm model: every closed part agrees with the oracle", "[bsp][models][utm]") {
  hulk::GeneratedModel m = hulk::make_model("utm", 0, 24);
  std::size_t bad = 0, in = 0, on = 0, parts = 0;
  for (const auto& s : m.solids)
    for (const auto& p : s.parts) {
      const TriangleSoup& part = p.soup;
      BspTree tree = BspTree::build(part);
      Oracle oracle(part);
      // Points in the part's box (a 2.5 m sliver is a tiny share of the model box), on its
      // triangles, and just off them.
      std::vector<Vec3> pts = random_points(bbox(part), 4000, 31);
      for (bool jitter : {false, true}) {
        auto q = surface_points(part, 2000, jitter ? 33 : 32, jitter);
        pts.insert(pts.end(), q.begin(), q.end());
      }
      std::size_t b = 0;
      for (const Vec3& x : pts) {
        Side want = oracle(x);
        b += tree.side(x) != want;
        in += want == Side::Inside;
        on += want == Side::OnBoundary;
      }
      INFO(part.name << ": " << b << " disagreements");
      CHECK(b == 0);
      bad += b;
      ++parts;
    }
  CHECK(parts == 35);  // 20 formations, 5 of them in the hanging wall only
  CHECK(bad == 0);
  CHECK(in > 1000);
  CHECK(on > 35 * 2000);
}

TEST_CASE("utm part: the same tree for any thread count", "[bsp][models][utm]") {
  hulk::GeneratedModel m = hulk::make_model("utm", 0, 300);
  const TriangleSoup& part = m.solids.back().parts.at(1).soup;  // the top formation, footwall
  REQUIRE(part.size() >= 20000);  // built as a top part and subtree tasks
  BspOptions one, two, three;
  two.threads = 2;
  three.threads = 3;
  BspTree t1 = BspTree::build(part, one), t2 = BspTree::build(part, two), t3 = BspTree::build(part, three);
  const hulk::BspStats& s1 = t1.stats();
  CHECK(s1.subtree_tasks > 4);
  for (const hulk::BspStats* s : {&t2.stats(), &t3.stats()}) {
    CHECK(s->nodes == s1.nodes);
    CHECK(s->leaves == s1.leaves);
    CHECK(s->free_splits == s1.free_splits);
    CHECK(s->split_fragments == s1.split_fragments);
    CHECK(s->split_vertices == s1.split_vertices);
    CHECK(s->max_depth == s1.max_depth);
    CHECK(s->point_predicates.calls == s1.point_predicates.calls);
    CHECK(s->edge_predicates.calls == s1.edge_predicates.calls);
    CHECK(s->three_plane_predicates.calls == s1.three_plane_predicates.calls);
  }
  Oracle oracle(part);
  auto pts = random_points(bbox(part), 20000, 41);
  auto q = surface_points(part, 5000, 42, false);
  pts.insert(pts.end(), q.begin(), q.end());
  std::size_t diff = 0, shape = 0, bad = 0;
  for (const Vec3& p : pts) {
    Side a = t1.side(p);
    diff += a != t2.side(p) || a != t3.side(p);
    // The same nodes on every descent: the trees have the same shape and planes.
    shape += t1.query_nodes_visited(p) != t2.query_nodes_visited(p) ||
             t1.query_nodes_visited(p) != t3.query_nodes_visited(p);
    bad += a != oracle(p);
  }
  CHECK(diff == 0);
  CHECK(shape == 0);
  CHECK(bad == 0);
}
