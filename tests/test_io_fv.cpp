// Finite-volume outputs (PFLOTRAN .uge + materials, TOUGH MESH): parsed back here and checked
// against the forest's own geometry: volumes tile the box, connection areas balance the total
// cell surface, every cell appears once, every connection joins two face neighbours.
#include <catch2/catch.hpp>

#include <map>
#include <set>

#include "hulk/common/error.hpp"
#include "hulk/io/pflotran.hpp"
#include "hulk/io/tough.hpp"
#include "hulk/io/writer.hpp"
#include "io_test_common.hpp"

using namespace hulk;
using namespace iotest;

namespace {

// Area of faces of kept cells not shared with another kept cell (box sides + dropped contacts),
// from cell boxes alone.
double open_surface(const HexMesh& m) {
  double s = 0;
  const Forest& f = m.forest();
  for (std::size_t c = 0; c < m.num_cells(); ++c)
    for (int face = 0; face < 6; ++face) {
      auto nb = f.face_neighbors(m.cell_leaf()[c], face);
      if (nb.empty()) {
        s += m.face_area(c, face);
        continue;
      }
      for (std::uint32_t l : nb) {
        if (m.leaf_cell()[l] != HexMesh::kNoCell) continue;
        // dropped neighbour: the contact is the smaller of the two faces
        s += std::min(m.face_area(c, face), f.volume(l) / (f.cell_box(l).hi[face / 2] - f.cell_box(l).lo[face / 2]));
      }
    }
  return s;
}

bool face_neighbours(const HexMesh& m, std::size_t a, std::size_t b) {
  for (int face = 0; face < 6; ++face)
    for (std::uint32_t l : m.forest().face_neighbors(m.cell_leaf()[a], face))
      if (m.leaf_cell()[l] == b) return true;
  return false;
}

}  // namespace

TEST_CASE("PFLOTRAN .uge and material file parse back and balance", "[io][pflotran]") {
  for (bool drop : {false, true}) {
    HexMesh m = sample_mesh(drop);
    const fs::path dir = work_dir("test_io_fv");
    const fs::path file = dir / (drop ? "drop.uge" : "full.uge");
    io::write_mesh(file.string(), m);
    std::istringstream in(slurp(file));
    std::string kw;
    std::size_t n;
    in >> kw >> n;
    REQUIRE(kw == "CELLS");
    REQUIRE(n == m.num_cells());
    double vol = 0;
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t id;
      double x, y, z, v;
      in >> id >> x >> y >> z >> v;
      REQUIRE(id == i + 1);
      REQUIRE(Vec3{x, y, z} == m.cell_centre(i));
      REQUIRE(v == m.cell_volume(i));
      vol += v;
    }
    if (!drop) REQUIRE(vol == Approx(m.forest().box().volume()).epsilon(1e-12));
    std::size_t nconn;
    in >> kw >> nconn;
    REQUIRE(kw == "CONNECTIONS");
    double area = 0;
    std::set<std::pair<std::size_t, std::size_t>> pairs;
    std::size_t coarse_fine = 0;
    for (std::size_t i = 0; i < nconn; ++i) {
      std::size_t a, b;
      double x, y, z, ar;
      in >> a >> b >> x >> y >> z >> ar;
      REQUIRE(a >= 1);
      REQUIRE(b <= n);
      REQUIRE(face_neighbours(m, a - 1, b - 1));
      REQUIRE(pairs.insert({std::min(a, b), std::max(a, b)}).second);
      // The face centre lies on both cells' boxes.
      REQUIRE(m.cell_box(a - 1).contains({x, y, z}));
      REQUIRE(m.cell_box(b - 1).contains({x, y, z}));
      coarse_fine += m.level()[a - 1] != m.level()[b - 1];
      area += ar;
    }
    REQUIRE(bool(in));
    REQUIRE(coarse_fine > 100);
    REQUIRE(2 * area + open_surface(m) == Approx(total_cell_surface(m)).epsilon(1e-12));
    // Material file: every cell once with its material.
    std::istringstream mat(slurp(io::pflotran_material_path(file.string())));
    std::size_t id, count = 0;
    int mid;
    while (mat >> id >> mid) {
      REQUIRE(id == count + 1);
      REQUIRE(mid == m.material()[count]);
      ++count;
    }
    REQUIRE(count == m.num_cells());
  }
}

TEST_CASE("TOUGH MESH fixed columns parse back and balance", "[io][tough]") {
  for (bool drop : {false, true}) {
    HexMesh m = sample_mesh(drop);
    const fs::path dir = work_dir("test_io_fv");
    const fs::path file = dir / (drop ? "drop_MESH" : "MESH");
    io::WriteOptions o;
    o.format = io::Format::Tough;
    io::write_mesh(file.string(), m, o);
    std::istringstream in(slurp(file));
    std::string line;
    std::getline(in, line);
    REQUIRE(line.substr(0, 5) == "ELEME");
    std::map<std::string, std::size_t> cell_of;
    double vol = 0;
    // Materials: names longer than 5 characters -> ROCKS number = material id (all >= 1 here).
    REQUIRE(line.rfind("ELEME -- MAT = material id (ROCKS number)", 0) == 0);
    REQUIRE(m.materials().front().id >= 1);
    while (std::getline(in, line) && !line.empty()) {
      REQUIRE(line.size() == 80);
      const std::size_t c = cell_of.size();
      const std::string name = line.substr(0, 5);
      REQUIRE(name == io::tough_name(c));
      REQUIRE(std::isdigit(static_cast<unsigned char>(name[3])));
      REQUIRE(std::isdigit(static_cast<unsigned char>(name[4])));
      REQUIRE(cell_of.emplace(name, c).second);
      REQUIRE(line.substr(15, 3) == "   ");
      REQUIRE(std::stoi(line.substr(18, 2)) == m.material()[c]);
      const std::string v = line.substr(20, 10);
      REQUIRE(v.find('.') != std::string::npos);
      const double volx = std::stod(v);
      REQUIRE(volx == Approx(m.cell_volume(c)).epsilon(1e-7));
      vol += volx;
      const Vec3 p = m.cell_centre(c);
      REQUIRE(std::stod(line.substr(50, 10)) == Approx(p.x).epsilon(1e-7).margin(1e-7));
      REQUIRE(std::stod(line.substr(60, 10)) == Approx(p.y).epsilon(1e-7).margin(1e-7));
      REQUIRE(std::stod(line.substr(70, 10)) == Approx(p.z).epsilon(1e-7).margin(1e-7));
    }
    REQUIRE(cell_of.size() == m.num_cells());
    if (!drop) REQUIRE(vol == Approx(m.forest().box().volume()).epsilon(1e-6));
    std::getline(in, line);
    REQUIRE(line.substr(0, 5) == "CONNE");
    double area = 0;
    std::size_t nconn = 0;
    while (std::getline(in, line) && !line.empty()) {
      REQUIRE(line.size() == 70);
      const std::size_t a = cell_of.at(line.substr(0, 5)), b = cell_of.at(line.substr(5, 5));
      REQUIRE(face_neighbours(m, a, b));
      const int isot = std::stoi(line.substr(25, 5));
      const int axis = isot - 1;
      REQUIRE((axis >= 0 && axis < 3));
      const double d1 = std::stod(line.substr(30, 10)), d2 = std::stod(line.substr(40, 10));
      // Centres lie on either side along ISOT's axis, d1 + d2 apart.
      REQUIRE(d1 + d2 == Approx(m.cell_centre(b)[axis] - m.cell_centre(a)[axis]).epsilon(1e-7));
      REQUIRE(d1 == Approx(0.5 * (m.cell_box(a).hi[axis] - m.cell_box(a).lo[axis])).epsilon(1e-7));
      REQUIRE(std::stod(line.substr(60, 10)) == (axis == 2 ? -1.0 : 0.0));
      area += std::stod(line.substr(50, 10));
      ++nconn;
    }
    REQUIRE(nconn == m.face_connections().size());
    REQUIRE(2 * area + open_surface(m) == Approx(total_cell_surface(m)).epsilon(1e-6));
  }
}

TEST_CASE("TOUGH material names, PFLOTRAN bad ids, atomic pairs", "[io][tough][pflotran]") {
  HexMesh m = structured_mesh(2, 2, 2, 1);  // materials "sand", "clay": names fit 5 columns
  const fs::path dir = work_dir("test_io_fv") / "small";
  fs::remove_all(dir);
  fs::create_directories(dir);
  io::write_mesh((dir / "MESH").string(), m);
  std::istringstream in(slurp(dir / "MESH"));
  std::string line;
  std::getline(in, line);
  std::size_t c = 0;
  while (std::getline(in, line) && !line.empty()) {
    const std::string want = m.material_name(m.material()[c++]);
    REQUIRE(line.substr(15, 5) == want + std::string(5 - want.size(), ' '));
  }
  REQUIRE(c == m.num_cells());
  REQUIRE(io::tough_name(0) == "A0000");
  REQUIRE(io::tough_name(3369599) == "ZZZ99");
  // A failed write leaves neither the .uge nor its material file.
  io::WriteOptions bad;
  bad.fail_after_bytes = 100;
  REQUIRE_THROWS_AS(io::write_mesh((dir / "g.uge").string(), m, bad), OutputError);
  REQUIRE(!fs::exists(dir / "g.uge"));
  REQUIRE(!fs::exists(dir / "g_materials.txt"));
  REQUIRE(temp_files(dir) == 0);
  Forest f(Box3{{0, 0, 0}, {1, 1, 1}}, 2, 1, 1, 2);
  std::vector<std::int32_t> mat{-1, 2};
  REQUIRE_THROWS_AS(io::write_mesh((dir / "neg.uge").string(), HexMesh(f, mat)), ModelError);
}
