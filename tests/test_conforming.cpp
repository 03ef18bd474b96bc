// Conforming conversion against an oracle written here, independent of the converter: face
// matching by vertex sets, exact lattice volumes, positive orientation, materials, and coverage
// of every hanging-node pattern a face can show, in both balance modes.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "hulk/generate/generate.hpp"
#include "hulk/generate/model_of.hpp"
#include "hulk/hexmesh/conforming.hpp"
#include "hulk/mesh/mesher.hpp"
#include "hulk/model/model.hpp"

using namespace hulk;

namespace {

using P = std::array<std::uint32_t, 3>;

// Local faces by element type (written out again here, from VTK's corner orders).
std::vector<std::vector<int>> faces_of(ElementType t) {
  switch (t) {
    case ElementType::Hex8:
      return {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}};
    case ElementType::Pyramid5: return {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}, {0, 3, 2, 1}};
    case ElementType::Tet4: return {{0, 1, 3}, {1, 2, 3}, {0, 3, 2}, {0, 2, 1}};
  }
  return {};
}

// Tetrahedra (as local corner quadruples) that tile an element of each type.
std::vector<std::array<int, 4>> tets_of(ElementType t) {
  switch (t) {
    case ElementType::Hex8:  // six around the 0-6 diagonal
      return {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6}, {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
    case ElementType::Pyramid5: return {{0, 1, 2, 4}, {0, 2, 3, 4}};
    case ElementType::Tet4: return {{0, 1, 2, 3}};
  }
  return {};
}

struct OracleResult {
  std::size_t interior_faces = 0, box_faces = 0, dropped_faces = 0;
};

// Every check the issue lists; `hex` is the source mesh, `input_material` its per-leaf input.
OracleResult check_conforming(const HexMesh& hex, const ConformingMesh& m) {
  const Forest& f = hex.forest();
  OracleResult r;
  // Nodes: distinct lattice points inside the box, coordinates as the forest computes them.
  std::set<P> seen;
  for (std::size_t v = 0; v < m.num_nodes(); ++v) {
    const P& p = m.node_lattice()[v];
    for (int a = 0; a < 3; ++a) REQUIRE(p[a] <= f.lattice_extent(a));
    REQUIRE(m.nodes()[v] == f.lattice_point(p[0], p[1], p[2]));
    REQUIRE(seen.insert(p).second);
  }
  for (std::size_t v = 0; v < hex.num_nodes(); ++v) REQUIRE(m.node_lattice()[v] == hex.node_lattice()[v]);

  // Volumes (6x, lattice units) positive and summing to the kept cells' volume; each element
  // inside its source cell and carrying its material.
  __int128 total = 0, expected = 0;
  for (std::size_t c = 0; c < hex.num_cells(); ++c) {
    const __int128 s = f.edge(hex.level()[c]);
    expected += 6 * s * s * s;
  }
  for (std::size_t e = 0; e < m.num_cells(); ++e) {
    const auto el = m.element(e);
    REQUIRE(int(el.size()) == kElementNodes[int(m.type(e))]);
    std::set<std::uint32_t> distinct(el.begin(), el.end());
    REQUIRE(distinct.size() == el.size());
    for (const auto& t : tets_of(m.type(e))) {
      const __int128 v = orient_lattice(m.node_lattice()[el[t[0]]], m.node_lattice()[el[t[1]]],
                                        m.node_lattice()[el[t[2]]], m.node_lattice()[el[t[3]]]);
      REQUIRE(v > 0);
      total += v;
    }
    const std::uint32_t c = m.source_cell()[e];
    REQUIRE(m.material()[e] == hex.material()[c]);
    REQUIRE(m.level()[e] == hex.level()[c]);
    const Octant& o = f[hex.cell_leaf()[c]];
    const std::uint32_t s = f.edge(o.level);
    for (std::uint32_t v : el) {
      const P& p = m.node_lattice()[v];
      REQUIRE((p[0] >= o.x && p[0] <= o.x + s && p[1] >= o.y && p[1] <= o.y + s && p[2] >= o.z && p[2] <= o.z + s));
    }
  }
  REQUIRE(total == expected);

  // Faces: by sorted vertex set; interior ones exactly twice with opposite orientation.
  std::map<std::vector<std::uint32_t>, std::vector<std::pair<std::uint32_t, int>>> faces;
  for (std::size_t e = 0; e < m.num_cells(); ++e) {
    const auto el = m.element(e);
    const auto fl = faces_of(m.type(e));
    for (std::size_t k = 0; k < fl.size(); ++k) {
      std::vector<std::uint32_t> key;
      for (int i : fl[k]) key.push_back(el[i]);
      std::sort(key.begin(), key.end());
      faces[key].push_back({std::uint32_t(e), int(k)});
    }
  }
  std::set<std::pair<std::uint32_t, int>> listed;
  for (int s = 0; s < 6; ++s)
    for (const auto& x : m.box_sides(s)) REQUIRE(listed.insert({x.element, x.side}).second);
  for (const auto& x : m.dropped_sides()) REQUIRE(listed.insert({x.element, x.side}).second);
  std::size_t unmatched = 0;
  for (const auto& [key, users] : faces) {
    REQUIRE(users.size() <= 2);
    if (users.size() == 2) {
      ++r.interior_faces;
      REQUIRE((m.source_cell()[users[0].first] != m.source_cell()[users[1].first] ||
               m.type(users[0].first) != ElementType::Hex8));
      continue;
    }
    ++unmatched;
    REQUIRE(listed.count(users[0]) == 1);
    // On the box: all vertices share the extreme coordinate of one axis.
    bool on_box = false;
    for (int a = 0; a < 3; ++a) {
      bool lo = true, hi = true;
      for (std::uint32_t v : key) {
        lo &= m.node_lattice()[v][a] == 0;
        hi &= m.node_lattice()[v][a] == f.lattice_extent(a);
      }
      on_box |= lo || hi;
    }
    if (on_box) ++r.box_faces;
    else ++r.dropped_faces;
  }
  REQUIRE(unmatched == listed.size());
  std::size_t box_listed = 0;
  for (int s = 0; s < 6; ++s) box_listed += m.box_sides(s).size();
  REQUIRE(r.box_faces == box_listed);

  // Interface sides: on the lower material's element, the element across has the other one.
  for (const auto& x : m.interface_sides()) {
    REQUIRE(x.material < x.other);
    REQUIRE(m.material()[x.element] == x.material);
    const auto el = m.element(x.element);
    std::vector<std::uint32_t> key;
    const auto fl = faces_of(m.type(x.element));
    for (int i : fl[x.side]) key.push_back(el[i]);
    std::sort(key.begin(), key.end());
    const auto& users = faces.at(key);
    REQUIRE(users.size() == 2);
    const auto other = users[0].first == x.element ? users[1].first : users[0].first;
    REQUIRE(m.material()[other] == x.other);
  }
  // Stats agree with the elements.
  std::array<std::size_t, kElementTypes> count{};
  for (std::size_t e = 0; e < m.num_cells(); ++e) ++count[int(m.type(e))];
  REQUIRE(count == m.stats().count);
  REQUIRE(m.stats().added_nodes == m.num_nodes() - hex.num_nodes());
  REQUIRE(m.stats().min_scaled_jacobian > 0);
  REQUIRE(m.stats().max_scaled_jacobian <= 1);
  return r;
}

// Per face of every kept cell: which of its edge midpoints, and whether its centre, are nodes,
// as a 5-bit code (bit k: midpoint of edge k of the face; bit 4: centre); plus whether any
// edge carries a node at a quarter point.
struct Patterns {
  std::set<int> face_codes;
  bool quarter_points = false;
};
Patterns face_patterns(const HexMesh& hex) {
  std::set<P> nodes(hex.node_lattice().begin(), hex.node_lattice().end());
  const Forest& f = hex.forest();
  Patterns out;
  for (std::size_t c = 0; c < hex.num_cells(); ++c) {
    const Octant& o = f[hex.cell_leaf()[c]];
    const std::uint32_t s = f.edge(o.level);
    if (s < 4) continue;
    for (int face = 0; face < 6; ++face) {
      const int a = face / 2, u = (a + 1) % 3, v = (a + 2) % 3;
      auto at = [&](std::uint32_t du, std::uint32_t dv) {
        P p{o.x, o.y, o.z};
        p[a] += (face & 1) * s, p[u] += du, p[v] += dv;
        return nodes.count(p) > 0;
      };
      const std::uint32_t h = s / 2, q = s / 4;
      int code = (at(h, 0) << 0) | (at(s, h) << 1) | (at(h, s) << 2) | (at(0, h) << 3) | (at(h, h) << 4);
      out.face_codes.insert(code);
      out.quarter_points |= at(q, 0) || at(s - q, 0);
    }
  }
  return out;
}

// 3 x 2 x 2 roots over `box` (by default cells of aspect 1 : 1 : 0.75).
Forest random_forest(std::uint32_t seed, int rounds, Balance mode, Box3 box = Box3{{-2, 0, 1}, {1, 2, 2.5}}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Forest f(box, 3, 2, 2, 6);
  AdaptOptions opts;
  opts.balance = mode;
  for (int r = 0; r < rounds; ++r) {
    std::vector<std::int8_t> flags(f.size(), kKeep);
    for (auto& fl : flags) fl = u(rng) < 0.12 ? kRefine : (u(rng) < 0.3 ? kCoarsen : kKeep);
    f = f.adapt(flags, opts);
  }
  return f;
}

std::vector<std::int32_t> random_materials(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::int32_t> m(n);
  for (auto& x : m) x = std::int32_t(rng() % 3);
  return m;
}

// The conversion is split into ranges of cells whose size depends on the thread count; the
// result must not.
void require_same(const ConformingMesh& a, const ConformingMesh& b) {
  REQUIRE(a.node_lattice() == b.node_lattice());
  REQUIRE(a.nodes() == b.nodes());
  REQUIRE(a.types() == b.types());
  REQUIRE(a.offsets() == b.offsets());
  REQUIRE(a.connectivity() == b.connectivity());
  REQUIRE(a.material() == b.material());
  REQUIRE(a.level() == b.level());
  REQUIRE(a.source_cell() == b.source_cell());
  auto same_sides = [](const std::vector<ElementSide>& x, const std::vector<ElementSide>& y) {
    REQUIRE(x.size() == y.size());
    for (std::size_t i = 0; i < x.size(); ++i) REQUIRE((x[i].element == y[i].element && x[i].side == y[i].side));
  };
  for (int s = 0; s < 6; ++s) same_sides(a.box_sides(s), b.box_sides(s));
  same_sides(a.dropped_sides(), b.dropped_sides());
  REQUIRE(a.interface_sides().size() == b.interface_sides().size());
  for (std::size_t i = 0; i < a.interface_sides().size(); ++i) {
    const auto &x = a.interface_sides()[i], &y = b.interface_sides()[i];
    REQUIRE((x.material == y.material && x.other == y.other && x.element == y.element && x.side == y.side));
  }
  REQUIRE(a.stats().count == b.stats().count);
  REQUIRE(a.stats().added_nodes == b.stats().added_nodes);
  REQUIRE(a.stats().transition_cells == b.stats().transition_cells);
  REQUIRE(a.stats().min_scaled_jacobian == b.stats().min_scaled_jacobian);
  REQUIRE(a.stats().max_scaled_jacobian == b.stats().max_scaled_jacobian);
}

}  // namespace

TEST_CASE("uniform forest stays all hexes", "[conforming]") {
  Forest f(Box3{{0, 0, 0}, {3, 2, 1}}, 3, 2, 1, 4);
  f = f.refined_all(1);
  HexMesh hex(f, std::vector<std::int32_t>(f.size(), 7));
  ConformingMesh m = make_conforming(hex);
  REQUIRE(m.num_cells() == hex.num_cells());
  REQUIRE(m.stats().count[0] == hex.num_cells());
  REQUIRE(m.stats().added_nodes == 0);
  REQUIRE(m.connectivity() == hex.connectivity());
  check_conforming(hex, m);
}

TEST_CASE("one refined cell: counts worked out by hand", "[conforming]") {
  // 2x2x2 roots, root 0 refined. Its face neighbours see a centre + 4 midpoints on one face
  // (4 pyramids there), one midpoint on each of 4 faces (3 tets each) and a plain face
  // (1 pyramid). Edge neighbours see one midpoint on 2 faces (2 x 3 tets + 4 pyramids); the
  // vertex neighbour sees nothing and stays a hex. The only new nodes are the 6 cell centres.
  Forest f(Box3{{0, 0, 0}, {2, 2, 2}}, 2, 2, 2, 3);
  std::vector<std::int8_t> flags(8, kKeep);
  flags[0] = kRefine;
  f = f.adapt(flags);
  HexMesh hex(f, std::vector<std::int32_t>(f.size(), 1));
  ConformingMesh m = make_conforming(hex);
  REQUIRE(m.stats().transition_cells == 6);
  REQUIRE(m.stats().count[0] == 8 + 1);
  REQUIRE(m.stats().count[1] == 3 * 5 + 3 * 4);
  REQUIRE(m.stats().count[2] == 3 * 12 + 3 * 6);
  REQUIRE(m.stats().added_nodes == 6);
  auto r = check_conforming(hex, m);
  REQUIRE(r.dropped_faces == 0);
  REQUIRE(m.stats().min_scaled_jacobian > 0.35);  // the 3-triangle split of a one-midpoint face
}

TEST_CASE("two refined cells: opposite midpoints give two pyramids, adjacent ones a fan", "[conforming]") {
  // 3x1x1 roots along x, roots 0 and 2 refined: the middle root's faces y=0, y=1, z=0, z=1 each
  // carry the midpoints of their x=1 and x=2 edges (opposite), 2 pyramids each, plus 4 + 4
  // pyramids on its -x and +x faces; no tets, one new node (its centre).
  Forest f(Box3{{0, 0, 0}, {3, 1, 1}}, 3, 1, 1, 3);
  std::vector<std::int8_t> flags{kRefine, kKeep, kRefine};
  f = f.adapt(flags);
  HexMesh hex(f, std::vector<std::int32_t>(f.size(), 1));
  ConformingMesh m = make_conforming(hex);
  REQUIRE(m.stats().transition_cells == 1);
  REQUIRE(m.stats().count[1] == 4 * 2 + 2 * 4);
  REQUIRE(m.stats().count[2] == 0);
  REQUIRE(m.stats().added_nodes == 1);
  check_conforming(hex, m);
  // 2x2x1 roots, roots 0 and 3 refined: roots 1 and 2 each get two adjacent midpoints on their
  // -z and +z faces (fans of 6 tets around a new face centre), a centre on the two faces
  // against the refined roots (4 pyramids each) and one midpoint on the two box sides (3 tets).
  Forest g(Box3{{0, 0, 0}, {2, 2, 1}}, 2, 2, 1, 3);
  g = g.adapt(std::vector<std::int8_t>{kRefine, kKeep, kKeep, kRefine});
  HexMesh hex2(g, std::vector<std::int32_t>(g.size(), 1));
  ConformingMesh m2 = make_conforming(hex2);
  REQUIRE(m2.stats().transition_cells == 2);
  REQUIRE(m2.stats().count[2] == 2 * (2 * 6 + 2 * 3));
  REQUIRE(m2.stats().count[1] == 2 * 2 * 4);
  REQUIRE(m2.stats().added_nodes == 2 + 2 * 2);
  check_conforming(hex2, m2);
}

TEST_CASE("random forests, both balance modes, every face pattern", "[conforming]") {
  for (Balance mode : {Balance::Vertex, Balance::Face}) {
    std::set<int> codes;
    bool quarter = false;
    for (std::uint32_t seed = 1; seed <= 6; ++seed) {
      INFO("mode " << (mode == Balance::Vertex ? "vertex" : "face") << " seed " << seed);
      Forest f = random_forest(seed, 4, mode);
      REQUIRE(f.is_balanced(mode));
      HexMesh hex(f, random_materials(f.size(), seed));
      ConformingMesh m = make_conforming(hex, 2);
      auto r = check_conforming(hex, m);
      // Measured: 0.296 in vertex balance, 0.096 in face balance (fans over quarter points).
      CHECK(m.stats().min_scaled_jacobian > (mode == Balance::Vertex ? 0.25 : 0.05));
      REQUIRE(r.dropped_faces == 0);
      REQUIRE(m.stats().transition_cells > 0);
      REQUIRE(!m.interface_sides().empty());
      auto p = face_patterns(hex);
      codes.insert(p.face_codes.begin(), p.face_codes.end());
      quarter |= p.quarter_points;
      // Threads (and so the ranges the cells are converted in) do not change the result.
      require_same(make_conforming(hex, 1), m);
      require_same(make_conforming(hex, 1, 1), m);
      require_same(make_conforming(hex, 3, 7), m);
    }
    // All 16 subsets of edge midpoints without a centre, and the centre with all four.
    for (int code = 0; code < 16; ++code) CHECK(codes.count(code) == 1);
    CHECK(codes.count(31) == 1);
    // Nothing else can occur: a centre node implies all four midpoints.
    CHECK(codes.size() == 17);
    // Face balance lets an edge carry quarter points (a neighbour two levels finer across it).
    CHECK(quarter == (mode == Balance::Face));
  }
}

TEST_CASE("quality bound of the templates on cubic cells", "[conforming]") {
  // docs/CONFORMING.md works the worst element of every face pattern out: on cubic cells
  // sqrt(2/15) in vertex balance (the three triangles of a one-midpoint face) and 1/9 in face
  // balance (the fan over a quarter of a face whose outer edges carry quarter points). The
  // random forests show every pattern, so the bound is reached, never passed.
  for (auto [mode, bound] : {std::pair{Balance::Vertex, std::sqrt(2.0 / 15.0)}, std::pair{Balance::Face, 1.0 / 9.0}}) {
    double lo = 1;
    for (std::uint32_t seed = 1; seed <= 6; ++seed) {
      Forest f = random_forest(seed, 4, mode, Box3{{0, 0, 0}, {3, 2, 2}});
      HexMesh hex(f, random_materials(f.size(), seed));
      ConformingMesh m = make_conforming(hex, 2);
      REQUIRE(m.stats().min_scaled_jacobian >= bound - 1e-12);
      lo = std::min(lo, m.stats().min_scaled_jacobian);
    }
    REQUIRE(lo == Approx(bound).epsilon(1e-12));
  }
}

TEST_CASE("dropped cells: faces against them are listed, the rest conforms", "[conforming]") {
  for (Balance mode : {Balance::Vertex, Balance::Face}) {
    Forest f = random_forest(11, 4, mode);
    auto mat = random_materials(f.size(), 5);
    std::vector<std::uint8_t> keep(f.size());
    for (std::size_t n = 0; n < keep.size(); ++n) keep[n] = mat[n] != 0;
    HexMesh hex(f, mat, keep);
    ConformingMesh m = make_conforming(hex);
    auto r = check_conforming(hex, m);
    REQUIRE(r.dropped_faces > 0);
    REQUIRE(r.dropped_faces == m.dropped_sides().size());
    // Corners of dropped leaves that kept cells' splits use become new nodes, which cells
    // converted in different ranges share.
    std::set<P> dropped_corners;
    for (std::size_t n = 0; n < f.size(); ++n) {
      if (hex.leaf_cell()[n] != HexMesh::kNoCell) continue;
      const std::uint32_t s = f.edge(f[n].level);
      for (const auto& k : kHexCorner) dropped_corners.insert({f[n].x + k[0] * s, f[n].y + k[1] * s, f[n].z + k[2] * s});
    }
    std::size_t new_dropped_corners = 0;
    for (std::size_t v = m.original_nodes(); v < m.num_nodes(); ++v)
      new_dropped_corners += dropped_corners.count(m.node_lattice()[v]);
    REQUIRE(new_dropped_corners > 0);
    require_same(make_conforming(hex, 1, 1), m);
    require_same(make_conforming(hex, 2, 5), m);
  }
}

TEST_CASE("generated models meshed in both balance modes", "[conforming]") {
  for (Balance mode : {Balance::Vertex, Balance::Face}) {
    for (const char* kind : {"faulted", "dike"}) {
      INFO(kind << (mode == Balance::Vertex ? " vertex" : " face"));
      Model model = model_of(make_model(kind, 3, 16));
      MeshOptions opt;
      opt.cells = 512;
      opt.cycles = 3;
      opt.balance = mode;
      MeshResult res = run_mesher(model, opt);
      HexMesh hex(res.forest, res.material);
      ConformingMesh m = make_conforming(hex, 2);
      check_conforming(hex, m);
      require_same(make_conforming(hex, 1, 3), m);
      REQUIRE(m.stats().transition_cells > 0);
      REQUIRE(m.stats().count[1] > 0);
      REQUIRE(m.stats().count[2] > 0);
    }
  }
}

TEST_CASE("scaled Jacobian of reference elements", "[conforming]") {
  const Vec3 cube[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  REQUIRE(scaled_jacobian(ElementType::Hex8, cube) == Approx(1.0));
  const Vec3 regular[4] = {{1, 1, 1}, {-1, 1, -1}, {1, -1, -1}, {-1, -1, 1}};
  REQUIRE(scaled_jacobian(ElementType::Tet4, regular) == Approx(1.0));
  const Vec3 inverted[4] = {regular[1], regular[0], regular[2], regular[3]};
  REQUIRE(scaled_jacobian(ElementType::Tet4, inverted) < 0);
  // Half-height pyramid on a unit square (the transition pyramid): 1/sqrt(3) * sqrt(2).
  const Vec3 pyr[5] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 0.5}};
  REQUIRE(scaled_jacobian(ElementType::Pyramid5, pyr) == Approx(std::sqrt(2.0 / 3.0)));
  const Vec3 flat[5] = {pyr[0], pyr[1], pyr[2], pyr[3], {0.5, 0.5, 0}};
  REQUIRE(scaled_jacobian(ElementType::Pyramid5, flat) <= 0);
}
