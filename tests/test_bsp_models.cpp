// BSP side() on the generated geological models (dike, basin, faulted basin) against CGAL's
// Side_of_triangle_mesh: uniform points, surface points, and background-lattice points that lie
// exactly in the horizontal top/bottom planes and the vertical box walls.
#include <catch2/catch.hpp>

#include <filesystem>

#include "hulk/generate/generate.hpp"
#include "hulk/model/model.hpp"
#include "hulk/model/solid_spec.hpp"
#include "hulk/soup/topology.hpp"
#include "scratch_files.hpp"
#include "test_bsp_common.hpp"

using namespace bsptest;
using hulk::BspOptions;
using hulk::BspOrder;
using hulk::BspTree;

namespace {

struct Count {
  std::size_t bad = 0, in = 0, out = 0, on = 0;
  void add(Side ours, Side want) {
    bad += ours != want;
    in += want == Side::Inside;
    out += want == Side::Outside;
    on += want == Side::OnBoundary;
  }
};

// Lattice of a background grid over the model box: nodes and cell centres at spacing h.
std::vector<Vec3> lattice(const hulk::Box3& b, int nx, int ny, int nz) {
  std::vector<Vec3> p;
  Vec3 e = b.extent();
  for (int i = 0; i <= 2 * nx; ++i)
    for (int j = 0; j <= 2 * ny; ++j)
      for (int k = 0; k <= 2 * nz; ++k)
        p.push_back({b.lo.x + e.x * i / (2 * nx), b.lo.y + e.y * j / (2 * ny), b.lo.z + e.z * k / (2 * nz)});
  return p;
}

void check_part(const TriangleSoup& part, const hulk::Box3& box, std::size_t n_random, Count& total,
                const std::vector<Vec3>& extra) {
  BspTree tree = BspTree::build(part);
  Oracle oracle(part);
  Count c;
  for (const Vec3& p : random_points(box, n_random, 21)) c.add(tree.side(p), oracle(p));
  for (const Vec3& p : surface_points(part, 10000, 22, false)) c.add(tree.side(p), oracle(p));
  for (const Vec3& p : surface_points(part, 10000, 23, true)) c.add(tree.side(p), oracle(p));
  for (const Vec3& p : extra) c.add(tree.side(p), oracle(p));
  INFO(part.name << " (" << part.size() << " triangles, " << tree.stats().nodes << " nodes, mean leaf depth "
                 << tree.stats().mean_leaf_depth << "): " << c.bad << " disagreements");
  CHECK(c.bad == 0);
  CHECK(c.in > 0);
  CHECK(c.on >= 10000);
  total.bad += c.bad;
  total.in += c.in;
  total.out += c.out;
  total.on += c.on;
}

}  // namespace

TEST_CASE("generated dike: oracle agreement", "[bsp][models]") {
  hulk::GeneratedModel m = hulk::make_dike(100);  // 40,800 triangles
  const TriangleSoup& dike = m.solids.at(0).parts.at(0).soup;
  Count total;
  check_part(dike, m.box, 100000, total, lattice(m.box, 16, 16, 16));
  CHECK(total.bad == 0);
}

TEST_CASE("generated basin: oracle agreement and lattice points on interfaces", "[bsp][models]") {
  hulk::GeneratedModel m = hulk::make_basin(5, 40);  // 24,700 triangles in 5 formations
  auto grid = lattice(m.box, 20, 15, 10);  // z = 0 and z = -2000 are the top and bottom planes
  Count total;
  for (const auto& s : m.solids)
    for (const auto& p : s.parts) check_part(p.soup, m.box, 100000, total, grid);
  CHECK(total.bad == 0);
  CHECK(total.on > 5 * 10000 + 2 * 41 * 31);  // lattice nodes on the top and bottom planes count
}

TEST_CASE("generated faulted basin: every closed part agrees with the oracle", "[bsp][models]") {
  hulk::GeneratedModel m = hulk::make_faulted(3, 24);
  auto grid = lattice(m.box, 8, 6, 8);
  Count total;
  for (const auto& s : m.solids)
    for (const auto& p : s.parts) check_part(p.soup, m.box, 20000, total, grid);
  CHECK(total.bad == 0);
}

TEST_CASE("generated dike: every splitter order gives the same answers", "[bsp][models]") {
  hulk::GeneratedModel m = hulk::make_dike(24);
  const TriangleSoup& dike = m.solids.at(0).parts.at(0).soup;
  BspOptions h, r, i;
  r.order = BspOrder::Random;
  i.order = BspOrder::Input;
  BspTree th = BspTree::build(dike, h), tr = BspTree::build(dike, r), ti = BspTree::build(dike, i);
  Oracle oracle(dike);
  auto pts = random_points(m.box, 20000, 5);
  auto on = surface_points(dike, 5000, 6, false);
  pts.insert(pts.end(), on.begin(), on.end());
  std::size_t diff = 0, bad = 0;
  for (const Vec3& p : pts) {
    Side a = th.side(p);
    diff += a != tr.side(p) || a != ti.side(p);
    bad += a != oracle(p);
  }
  CHECK(diff == 0);
  CHECK(bad == 0);
  // The hybrid's point: the paper's input order chains on a convex-ish body.
  CHECK(th.stats().mean_leaf_depth < ti.stats().mean_leaf_depth);
}

TEST_CASE("parallel build: subtrees as tasks give the same tree for any thread count", "[bsp][models]") {
  hulk::GeneratedModel m = hulk::make_dike(100);  // 40,800 triangles: built as a top and tasks
  const TriangleSoup& dike = m.solids.at(0).parts.at(0).soup;
  BspOptions one, two, three;
  two.threads = 2;
  three.threads = 3;
  BspTree t1 = BspTree::build(dike, one), t2 = BspTree::build(dike, two), t3 = BspTree::build(dike, three);
  const hulk::BspStats &s1 = t1.stats(), &s2 = t2.stats(), &s3 = t3.stats();
  CHECK(s1.subtree_tasks > 4);
  for (const hulk::BspStats* s : {&s2, &s3}) {
    CHECK(s->nodes == s1.nodes);
    CHECK(s->leaves == s1.leaves);
    CHECK(s->split_fragments == s1.split_fragments);
    CHECK(s->split_vertices == s1.split_vertices);
    CHECK(s->point_predicates.calls == s1.point_predicates.calls);
    CHECK(s->subtree_tasks == s1.subtree_tasks);
  }
  // Every node is reached from the root exactly once: leaves = inner nodes + 1.
  CHECK(s1.leaves == s1.nodes + 1);
  Oracle oracle(dike);
  auto pts = random_points(m.box, 30000, 9);
  auto on = surface_points(dike, 5000, 10, false);
  pts.insert(pts.end(), on.begin(), on.end());
  std::size_t diff = 0, shape = 0, bad = 0;
  for (const Vec3& p : pts) {
    Side a = t1.side(p);
    diff += a != t2.side(p) || a != t3.side(p);
    shape += t1.query_nodes_visited(p) != t3.query_nodes_visited(p);
    bad += a != oracle(p);
  }
  CHECK(diff == 0);
  CHECK(shape == 0);
  CHECK(bad == 0);
}

TEST_CASE("edge uses handed over: taken only when they are the soup's, the same tree either way", "[bsp][models]") {
  // The mesher's pre-pass gives the BSP build the check's edge uses (soup numbering) instead of
  // sorting them again; the build verifies them and renumbers by its spatial order.
  hulk::GeneratedModel m = hulk::make_dike(60);
  const TriangleSoup& dike = m.solids.at(0).parts.at(0).soup;
  const std::vector<hulk::soup::EdgeUse> uses = hulk::soup::edge_uses(dike.triangles);
  CHECK(hulk::soup::are_manifold_edge_uses_of(uses, dike.triangles));
  BspOptions given;
  given.edge_uses = &uses;
  BspTree plain = BspTree::build(dike), taken = BspTree::build(dike, given);
  CHECK_FALSE(plain.stats().edge_uses_given);
  CHECK(taken.stats().edge_uses_given);
  CHECK(taken.stats().nodes == plain.stats().nodes);
  CHECK(taken.stats().plane_classes == plain.stats().plane_classes);
  CHECK(taken.stats().split_vertices == plain.stats().split_vertices);
  CHECK(taken.stats().point_predicates.calls == plain.stats().point_predicates.calls);
  Oracle oracle(dike);
  auto pts = random_points(m.box, 20000, 31);
  auto on = surface_points(dike, 5000, 32, false);
  pts.insert(pts.end(), on.begin(), on.end());
  std::size_t diff = 0, shape = 0, bad = 0;
  for (const Vec3& p : pts) {
    const Side a = plain.side(p);
    diff += a != taken.side(p);
    shape += plain.query_nodes_visited(p) != taken.query_nodes_visited(p);
    bad += a != oracle(p);
  }
  CHECK(diff == 0);
  CHECK(shape == 0);
  CHECK(bad == 0);

  // Lists that are not the soup's are refused (and the tree is still the same).
  auto refused = [&](std::vector<hulk::soup::EdgeUse> wrong) {
    CHECK_FALSE(hulk::soup::are_manifold_edge_uses_of(wrong, dike.triangles));
    BspOptions o;
    o.edge_uses = &wrong;
    BspTree t = BspTree::build(dike, o);
    CHECK_FALSE(t.stats().edge_uses_given);
    CHECK(t.stats().nodes == plain.stats().nodes);
  };
  std::vector<hulk::soup::EdgeUse> v = uses;
  v.pop_back();
  refused(v);  // one use short
  v = uses;
  std::swap(v[10], v[11 + v.size() / 2]);
  refused(v);  // out of order
  v = uses;
  v[7].c = static_cast<std::uint8_t>((v[7].c + 1) % 3);
  refused(v);  // a corner that does not run along its edge
  v = uses;
  v[5].forward = !v[5].forward;
  refused(v);
  TriangleSoup other = dike;
  std::swap(other.triangles[0], other.triangles[1]);
  refused(hulk::soup::edge_uses(other.triangles));  // another triangle order
}

TEST_CASE("a model's parts take the check's edge uses into their BSP builds", "[bsp][models]") {
  // Two-file solids (each file closed by itself) are checked part by part and split by file
  // again for meshing: each part's lists must reach its own build.
  hulk::GeneratedModel g = hulk::make_model("faulted", 3, 12);
  const std::filesystem::path dir = hulk::test::scratch_dir("test_bsp_models") / "faulted";
  hulk::write_model(g, dir.string(), hulk::StlFormat::Binary);
  const hulk::ModelSpec spec = hulk::load_model_source((dir / "model.json").string());
  for (bool repair : {true, false}) {
    INFO("repair " << repair);
    hulk::ModelOptions mo;
    mo.build_surfaces = false;
    mo.repair = repair;
    hulk::Model model = hulk::Model::load(spec, mo);
    std::size_t parts = 0, multi = 0;
    for (const hulk::Solid& s : model.solids()) {
      multi += s.parts.size() > 1;
      for (const hulk::SolidPart& p : s.parts) {
        ++parts;
        INFO(s.name << ": " << p.soup().size() << " triangles");
        CHECK(p.bsp().stats().edge_uses_given);
        CHECK(p.bsp().stats().nodes == BspTree::build(p.soup()).stats().nodes);
      }
    }
    CHECK(parts > model.solids().size());
    CHECK(multi > 0);
  }
}
