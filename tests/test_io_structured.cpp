// Eclipse GRDECL (structured grids only) and MFEM v1.1 (vertex_parents for hanging nodes),
// parsed back here and checked against cell boxes and node positions.
#include <catch2/catch.hpp>

#include <map>
#include <set>

#include "hulk/common/error.hpp"
#include "hulk/io/grdecl.hpp"
#include "hulk/io/mfem.hpp"
#include "hulk/io/writer.hpp"
#include "io_test_common.hpp"

using namespace hulk;
using namespace iotest;

namespace {

// Keyword -> expanded values (Eclipse N*value repeat counts resolved, comments dropped).
std::map<std::string, std::vector<std::string>> parse_grdecl(const std::string& text) {
  std::map<std::string, std::vector<std::string>> out;
  std::istringstream in(text);
  std::string line, kw;
  while (std::getline(in, line)) {
    if (line.rfind("--", 0) == 0) continue;
    std::istringstream l(line);
    std::string tok;
    while (l >> tok) {
      if (kw.empty()) {
        kw = tok;
        REQUIRE(out.count(kw) == 0);
        out[kw];
        continue;
      }
      if (tok == "/") {
        kw.clear();
        continue;
      }
      auto star = tok.find('*');
      if (star == std::string::npos) {
        out[kw].push_back(tok);
      } else {
        const std::size_t n = std::stoul(tok.substr(0, star));
        out[kw].insert(out[kw].end(), n, tok.substr(star + 1));
      }
    }
  }
  REQUIRE(kw.empty());
  return out;
}

}  // namespace

TEST_CASE("GRDECL of a structured grid parses back", "[io][grdecl]") {
  const Box3 box{{100, 200, -50}, {103, 202, -49}};
  HexMesh m = structured_mesh(3, 2, 2, 1, box);  // 6 x 4 x 4 cells
  const fs::path dir = work_dir("test_io_structured");
  io::WriteOptions o;
  o.grdecl_keyword = "ROCKTYPE";
  io::write_mesh((dir / "grid.GRDECL").string(), m, o);
  auto kw = parse_grdecl(slurp(dir / "grid.GRDECL"));
  REQUIRE(kw["SPECGRID"] == std::vector<std::string>{"6", "4", "4", "1", "F"});
  const std::size_t nx = 6, ny = 4, nz = 4;
  REQUIRE(kw["COORD"].size() == 6 * (nx + 1) * (ny + 1));
  REQUIRE(kw["ZCORN"].size() == 8 * nx * ny * nz);
  REQUIRE(kw["ACTNUM"] == std::vector<std::string>(nx * ny * nz, "1"));
  REQUIRE(kw["ROCKTYPE"].size() == nx * ny * nz);
  auto num = [](const std::string& s) { return std::stod(s); };
  // Pillar (i, j): x, y from the box, top depth -zmax, bottom depth -zmin.
  for (std::size_t j = 0; j <= ny; ++j)
    for (std::size_t i = 0; i <= nx; ++i) {
      const std::size_t p = 6 * (j * (nx + 1) + i);
      REQUIRE(num(kw["COORD"][p]) == Approx(box.lo.x + 0.5 * i));
      REQUIRE(num(kw["COORD"][p + 1]) == Approx(box.lo.y + 0.5 * j));
      REQUIRE(num(kw["COORD"][p + 2]) == -box.hi.z);
      REQUIRE(num(kw["COORD"][p + 5]) == -box.lo.z);
    }
  const Forest& f = m.forest();
  for (std::size_t k = 0; k < nz; ++k)
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) {
        // The cell holding the centre of grid cell (i, j, k), k counted from the top.
        const Vec3 c{box.lo.x + 0.5 * (i + 0.5), box.lo.y + 0.5 * (j + 0.5), box.hi.z - 0.25 * (k + 0.5)};
        std::size_t cell = HexMesh::kNoCell;
        for (std::size_t q = 0; q < m.num_cells(); ++q)
          if (m.cell_box(q).contains(c)) cell = q;
        REQUIRE(cell != HexMesh::kNoCell);
        REQUIRE(std::stoi(kw["ROCKTYPE"][(k * ny + j) * nx + i]) == m.material()[cell]);
        // ZCORN: top of layer k at index ((2k) * 2ny + 2j) * 2nx + 2i, bottom at (2k + 1).
        const std::size_t top = ((2 * k) * 2 * ny + 2 * j) * 2 * nx + 2 * i;
        const std::size_t bot = ((2 * k + 1) * 2 * ny + 2 * j) * 2 * nx + 2 * i;
        REQUIRE(num(kw["ZCORN"][top]) == Approx(-m.cell_box(cell).hi.z));
        REQUIRE(num(kw["ZCORN"][bot]) == Approx(-m.cell_box(cell).lo.z));
      }
  (void)f;
  // Only plain structured grids.
  REQUIRE_THROWS_AS(io::write_mesh((dir / "adaptive.grdecl").string(), sample_mesh(false, 1)), ModelError);
  REQUIRE_THROWS_AS(io::write_mesh((dir / "dropped.grdecl").string(), sample_mesh(true, 0)), ModelError);
  REQUIRE(!fs::exists(dir / "adaptive.grdecl"));
  o.grdecl_keyword = "bad name";
  REQUIRE_THROWS_AS(io::write_mesh((dir / "x.grdecl").string(), m, o), InputError);
}

TEST_CASE("MFEM v1.1: every hanging vertex has parents whose midpoint it is", "[io][mfem]") {
  for (bool drop : {false, true}) {
    HexMesh m = sample_mesh(drop, 2);
    const fs::path dir = work_dir("test_io_structured");
    const fs::path file = dir / (drop ? "drop.mesh" : "full.mesh");
    io::write_mesh(file.string(), m);
    std::istringstream in(slurp(file));
    std::string tok;
    auto section = [&](const std::string& name) {
      std::string line;
      while (std::getline(in, line))
        if (line == name) return;
      FAIL("section " << name << " missing");
    };
    std::getline(in, tok);
    REQUIRE(tok == "MFEM mesh v1.1");
    section("dimension");
    int dim;
    in >> dim;
    REQUIRE(dim == 3);
    section("elements");
    std::size_t ne;
    in >> ne;
    REQUIRE(ne == m.num_cells());
    for (std::size_t c = 0; c < ne; ++c) {
      int attr, geom;
      in >> attr >> geom;
      REQUIRE(geom == 5);
      REQUIRE(attr == m.material()[c]);  // ids 1..3 need no shift
      for (int k = 0; k < 8; ++k) {
        std::uint32_t v;
        in >> v;
        REQUIRE(v == m.hex(c)[k]);
      }
    }
    section("boundary");
    std::size_t nb;
    in >> nb;
    std::size_t per_attr[8] = {0};
    for (std::size_t b = 0; b < nb; ++b) {
      int attr, geom;
      std::uint32_t v[4];
      in >> attr >> geom >> v[0] >> v[1] >> v[2] >> v[3];
      REQUIRE(geom == 3);
      REQUIRE((attr >= 1 && attr <= 7));
      ++per_attr[attr];
    }
    for (int s = 0; s < 6; ++s) {
      std::size_t want = 0;
      for (auto& b : m.boundary()) want += b.face == s;
      REQUIRE(per_attr[s + 1] == want);
    }
    REQUIRE((per_attr[7] > 0) == drop);
    section("vertex_parents");
    std::size_t np;
    in >> np;
    std::map<std::uint32_t, std::pair<std::uint32_t, std::uint32_t>> parents;
    for (std::size_t i = 0; i < np; ++i) {
      std::uint32_t v, a, b;
      in >> v >> a >> b;
      REQUIRE(parents.emplace(v, std::pair(a, b)).second);
    }
    section("vertices");
    std::size_t nv;
    int sdim;
    in >> nv >> sdim;
    REQUIRE(nv == m.num_nodes());
    REQUIRE(sdim == 3);
    std::vector<Vec3> p(nv);
    for (auto& q : p) in >> q.x >> q.y >> q.z;
    REQUIRE(bool(in));
    for (std::size_t v = 0; v < nv; ++v) REQUIRE(p[v] == m.nodes()[v]);
    // Brute-force oracle: a node strictly inside an edge or face of some cell box is hanging.
    std::set<std::uint32_t> hanging;
    for (std::size_t c = 0; c < m.num_cells(); ++c) {
      const Box3 b = m.cell_box(c);
      for (std::uint32_t v = 0; v < nv; ++v) {
        if (!b.contains(p[v])) continue;
        int inner = 0, on = 0;
        for (int a = 0; a < 3; ++a) {
          if (p[v][a] > b.lo[a] && p[v][a] < b.hi[a]) ++inner;
          else ++on;
        }
        if (inner >= 1 && on >= 1) hanging.insert(v);
      }
    }
    REQUIRE(hanging.size() > 100);
    std::size_t mid_face = 0;
    for (std::uint32_t v : hanging) {
      auto it = parents.find(v);
      if (it == parents.end()) {
        REQUIRE(drop);  // only a face centre of a partly dropped face may lack parents
        continue;
      }
      const Vec3 a = p[it->second.first], b = p[it->second.second];
      REQUIRE(0.5 * (a.x + b.x) == p[v].x);
      REQUIRE(0.5 * (a.y + b.y) == p[v].y);
      REQUIRE(0.5 * (a.z + b.z) == p[v].z);
      mid_face += parents.count(it->second.first) && parents.count(it->second.second);
    }
    for (auto& [v, pr] : parents) REQUIRE(hanging.count(v) == 1);
    REQUIRE(mid_face > 10);
  }
}
