// HexMesh tests: node counts worked out by hand, tet-decomposition volumes, surface balance.
#include <catch2/catch.hpp>
#include <map>
#include <random>
#include <set>

#include "hulk/hexmesh/hexmesh.hpp"

using namespace hulk;

namespace {

double tet_volume(Vec3 a, Vec3 b, Vec3 c, Vec3 d) { return dot(b - a, cross(c - a, d - a)) / 6.0; }

// Six tets around the 0-6 diagonal of a hex in VTK order; all positive iff the order is right.
std::array<double, 6> hex_tets(const HexMesh& m, std::size_t c) {
  auto h = m.hex(c);
  auto p = [&](int k) { return m.nodes()[h[k]]; };
  const int t[6][2] = {{1, 2}, {2, 3}, {3, 7}, {7, 4}, {4, 5}, {5, 1}};
  std::array<double, 6> v;
  for (int i = 0; i < 6; ++i) v[i] = tet_volume(p(0), p(t[i][0]), p(t[i][1]), p(6));
  return v;
}

Forest random_forest(std::uint32_t seed, int cycles) {
  std::mt19937 rng(seed);
  Forest f = Forest(Box3{{-2, 0, 1}, {1, 2, 2.5}}, 3, 2, 1, 6).refined_all(1);
  std::uniform_real_distribution<double> u(0, 1);
  for (int c = 0; c < cycles; ++c) {
    std::vector<std::int8_t> flags(f.size(), kKeep);
    for (auto& fl : flags) fl = u(rng) < 0.2 ? kRefine : (u(rng) < 0.3 ? kCoarsen : kKeep);
    f = f.adapt(flags);
  }
  return f;
}

}  // namespace

TEST_CASE("one refined cell in a 2x2x2 grid", "[hexmesh]") {
  Forest f(Box3{{0, 0, 0}, {2, 2, 2}}, 2, 2, 2, 3);
  std::vector<std::int8_t> flags(8, kKeep);
  flags[0] = kRefine;
  f = f.adapt(flags);
  std::vector<std::int32_t> mat(f.size(), 1);
  HexMesh m(f, mat);
  REQUIRE(m.num_cells() == 15);
  // 3x3x3 grid nodes plus the 19 new lattice points inside the refined cell's 3x3x3 block.
  REQUIRE(m.num_nodes() == 27 + 19);
  // First-use order: the first cell (child 0 of the refined root) numbers its corners 0..7.
  for (int k = 0; k < 8; ++k) REQUIRE(m.hex(0)[k] == std::uint32_t(k));
  REQUIRE(m.nodes()[m.hex(0)[6]] == Vec3{0.5, 0.5, 0.5});
  // Hanging node at the centre of the refined cell's +x face belongs to fine cells only.
  std::size_t users = 0, hanging = HexMesh::kNoCell;
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    if (m.nodes()[i] == Vec3{1, 0.5, 0.5}) hanging = i;
  REQUIRE(hanging != HexMesh::kNoCell);
  for (std::size_t c = 0; c < m.num_cells(); ++c)
    for (auto v : m.hex(c)) users += v == hanging;
  REQUIRE(users == 4);
}

TEST_CASE("hexes have positive volume, corners match boxes, nodes are unique", "[hexmesh]") {
  Forest f = random_forest(3, 4);
  std::vector<std::int32_t> mat(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) mat[i] = f.centre(i).x < -0.3 ? 2 : 1;
  HexMesh m(f, mat, {}, {{1, "granite"}, {2, "shale"}});
  REQUIRE(m.num_cells() == f.size());
  double total = 0;
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    auto t = hex_tets(m, c);
    double v = 0;
    for (double x : t) {
      REQUIRE(x > 0);
      v += x;
    }
    const Box3 b = m.cell_box(c);
    REQUIRE(v == Approx(b.volume()).epsilon(1e-12));
    total += v;
    for (int k = 0; k < 8; ++k) {
      Vec3 p = m.nodes()[m.hex(c)[k]];
      for (int a = 0; a < 3; ++a) REQUIRE(p[a] == (kHexCorner[k][a] ? b.hi[a] : b.lo[a]));
    }
    // Outward face normals: the face centroid lies on the named side of the cell.
    for (int face = 0; face < 6; ++face) {
      auto h = m.hex(c);
      Vec3 a = m.nodes()[h[kHexFace[face][0]]], b1 = m.nodes()[h[kHexFace[face][1]]],
           c1 = m.nodes()[h[kHexFace[face][2]]];
      Vec3 nrm = cross(b1 - a, c1 - a);
      const double sgn = (face & 1) ? 1 : -1;
      REQUIRE(nrm[face / 2] * sgn > 0);
    }
  }
  REQUIRE(total == Approx(f.box().volume()).epsilon(1e-12));
  std::set<std::array<double, 3>> seen;
  for (const Vec3& p : m.nodes()) REQUIRE(seen.insert({p.x, p.y, p.z}).second);
  // Every node is used.
  std::vector<int> used(m.num_nodes(), 0);
  for (auto v : m.connectivity()) used[v] = 1;
  REQUIRE(std::count(used.begin(), used.end(), 0) == 0);
  REQUIRE(m.material_name(1) == "granite");
  REQUIRE(m.material_name(2) == "shale");
}

TEST_CASE("boundary faces and connections balance the cell surface", "[hexmesh]") {
  Forest f = random_forest(5, 4);
  std::vector<std::int32_t> mat(f.size());
  std::vector<std::uint8_t> keep(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    Vec3 c = f.centre(i);
    mat[i] = c.z > 1.8 ? 0 : 1;
    keep[i] = mat[i] != 0;
  }
  for (int drop = 0; drop < 2; ++drop) {
    HexMesh m(f, mat, drop ? std::span<const std::uint8_t>(keep) : std::span<const std::uint8_t>());
    double surface = 0;
    for (std::size_t c = 0; c < m.num_cells(); ++c)
      for (int face = 0; face < 6; ++face) surface += m.face_area(c, face);
    double side_area[6] = {0, 0, 0, 0, 0, 0}, bnd = 0;
    for (const BoundaryFace& b : m.boundary()) {
      side_area[b.face] += m.face_area(b.cell, b.face);
      bnd += m.face_area(b.cell, b.face);
      const Box3 cb = m.cell_box(b.cell);
      const int a = b.face / 2;
      REQUIRE(((b.face & 1) ? cb.hi[a] == f.box().hi[a] : cb.lo[a] == f.box().lo[a]));
    }
    if (!drop) {
      const Vec3 e = f.box().extent();
      for (int s = 0; s < 6; ++s) {
        const int a = s / 2;
        REQUIRE(side_area[s] == Approx(e[(a + 1) % 3] * e[(a + 2) % 3]).epsilon(1e-12));
      }
    }
    double inner = 0, exposed = 0;
    std::size_t count = 0;
    m.for_each_face_connection(
        [&](const FaceConnection& fc) {
          ++count;
          if (fc.low == FaceConnection::kNone || fc.high == FaceConnection::kNone) {
            exposed += fc.area;
            return;
          }
          inner += fc.area;
          const Box3 lo = m.cell_box(fc.low), hi = m.cell_box(fc.high);
          REQUIRE(lo.hi[fc.axis] == fc.centre[fc.axis]);
          REQUIRE(hi.lo[fc.axis] == fc.centre[fc.axis]);
          REQUIRE(lo.contains(fc.centre));
          REQUIRE(hi.contains(fc.centre));
        },
        true);
    REQUIRE(count == m.face_connections(true).size());
    REQUIRE(2 * inner + exposed + bnd == Approx(surface).epsilon(1e-12));
    if (drop) {
      REQUIRE(exposed > 0);
      REQUIRE(m.num_cells() < f.size());
    } else {
      REQUIRE(exposed == 0);
    }
  }
}

TEST_CASE("hexmesh is deterministic", "[hexmesh]") {
  Forest f1 = random_forest(9, 3), f2 = random_forest(9, 3);
  std::vector<std::int32_t> mat(f1.size(), 4);
  HexMesh a(f1, mat), b(std::move(f2), mat);
  REQUIRE(a.connectivity() == b.connectivity());
  REQUIRE(a.nodes() == b.nodes());
  REQUIRE(a.material() == b.material());
  REQUIRE(a.level() == b.level());
  REQUIRE(a.materials().size() == 1);
  REQUIRE(a.materials()[0].name == "material_4");
}

TEST_CASE("the node numbering is first use in leaf order, for any thread count", "[hexmesh]") {
  // Big enough for four ranges of leaves, with hanging nodes and dropped leaves.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  Forest f = Forest(Box3{{0, 0, 0}, {4, 4, 2}}, 8, 8, 4, 7).refined_all(3);
  std::vector<std::int8_t> flags(f.size(), kKeep);
  for (auto& fl : flags) fl = u(rng) < 0.2 ? kRefine : kKeep;
  f = f.adapt(flags);
  REQUIRE(f.size() > 4 * 65536);
  std::vector<std::int32_t> mat(f.size());
  std::vector<std::uint8_t> keep(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    mat[i] = 1 + static_cast<std::int32_t>(rng() % 3);
    keep[i] = u(rng) < 0.8;
  }
  // The oracle: corners in cell order, a new number at each first sight.
  std::map<std::array<std::uint32_t, 3>, std::uint32_t> seen;
  std::vector<std::uint32_t> want_conn;
  std::vector<std::array<std::uint32_t, 3>> want_nodes;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!keep[i]) continue;
    const Octant& o = f[i];
    const std::uint32_t s = f.edge(o.level);
    for (int k = 0; k < 8; ++k) {
      const std::array<std::uint32_t, 3> p{o.x + kHexCorner[k][0] * s, o.y + kHexCorner[k][1] * s,
                                           o.z + kHexCorner[k][2] * s};
      auto [it, fresh] = seen.emplace(p, static_cast<std::uint32_t>(want_nodes.size()));
      if (fresh) want_nodes.push_back(p);
      want_conn.push_back(it->second);
    }
  }
  const HexMesh one(f, mat, keep, {}, 1);
  REQUIRE(one.connectivity() == want_conn);
  REQUIRE(one.node_lattice() == want_nodes);
  for (unsigned threads : {2u, 3u, 4u}) {
    INFO(threads << " threads");
    const HexMesh m(f, mat, keep, {}, threads);
    REQUIRE(m.connectivity() == want_conn);
    REQUIRE(m.node_lattice() == want_nodes);
    REQUIRE(m.nodes() == one.nodes());
    REQUIRE(m.material() == one.material());
    REQUIRE(m.level() == one.level());
    REQUIRE(m.cell_leaf() == one.cell_leaf());
    REQUIRE(m.boundary().size() == one.boundary().size());
    for (std::size_t b = 0; b < m.boundary().size(); ++b) {
      REQUIRE(m.boundary()[b].cell == one.boundary()[b].cell);
      REQUIRE(m.boundary()[b].face == one.boundary()[b].face);
    }
  }
}
