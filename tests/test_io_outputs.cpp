// Output checks before meshing, positive material numbers, the deal.II hierarchy file and the
// legacy VTK 3.0 variant, each parsed back here.
#include <catch2/catch.hpp>
#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "hulk/common/error.hpp"
#include "hulk/io/material_numbering.hpp"
#include "hulk/io/output_check.hpp"
#include "hulk/io/writer.hpp"
#include "io_test_common.hpp"

using namespace hulk;
using namespace iotest;

namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("output checks refuse bad targets and folders before meshing", "[io][outputs]") {
  const fs::path dir = work_dir("test_io_outputs") / "check";
  fs::remove_all(dir);
  fs::create_directories(dir / "sub.vtu");
  const std::string fifo = (dir / "pipe.vtu").string();
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  io::WriteOptions o;
  io::MeshKind adaptive;
  auto refuses = [&](const std::string& path, const std::string& words, const io::MeshKind& k) {
    const std::string msg = message_of([&] { io::check_output(path, o, k); });
    INFO(path << ": " << msg);
    REQUIRE(msg.find(words) != std::string::npos);
    REQUIRE(msg.find(path) != std::string::npos);
  };
  refuses((dir / "missing" / "a.vtu").string(), "does not exist", adaptive);
  refuses((dir / "sub.vtu").string(), "is a directory", adaptive);
  refuses(fifo, "is a FIFO", adaptive);
  refuses((dir / "a.xyz").string(), "unknown extension", adaptive);
  refuses((dir / "a.grdecl").string(), "structured grid", adaptive);
  io::MeshKind dropped;
  dropped.structured = true;
  dropped.all_leaves = false;
  refuses((dir / "a.grdecl").string(), "structured grid", dropped);
  refuses((dir / "a.dealii").string(), "needs every leaf", dropped);
  io::MeshKind face;
  face.balance = Balance::Face;
  refuses((dir / "a.mfem").string(), "--balance vertex", face);
  {
    io::WriteOptions as_vtu;
    as_vtu.format = io::Format::Vtu;
    const std::string msg = message_of([&] { io::check_output("/dev/null", as_vtu, adaptive); });
    REQUIRE(msg.find("is a device") != std::string::npos);
  }
  // PFLOTRAN's material file is checked too.
  fs::create_directories(dir / "p_materials.txt");
  refuses((dir / "p.uge").string(), "p_materials.txt' is a directory", adaptive);
  // Accepted: absent targets, existing regular files, structured GRDECL; the probe leaves nothing.
  io::MeshKind structured;
  structured.structured = true;
  io::check_output((dir / "new.vtu").string(), o, adaptive);
  std::ofstream(dir / "old.vtu") << "x";
  io::check_output((dir / "old.vtu").string(), o, adaptive);
  io::check_output((dir / "s.grdecl").string(), o, structured);
  io::check_output((dir / "a.mfem").string(), o, adaptive);
  REQUIRE(temp_files(dir) == 0);
  // One file twice in one run.
  const std::string twice = message_of([&] {
    io::check_outputs({(dir / "a.vtu").string(), (dir / "a.exo").string(), (dir / "a.vtu").string()}, o, adaptive);
  });
  REQUIRE(twice.find("written twice") != std::string::npos);
  REQUIRE_THROWS_AS(io::check_output_file((dir / "sub.vtu").string()), InputError);
}

TEST_CASE("positive material numbers keep ids >= 1 and move the others past the largest", "[io][outputs]") {
  Forest f(Box3{{0, 0, 0}, {4, 1, 1}}, 4, 1, 1, 2);
  std::vector<std::int32_t> mat{0, 3, -1, 7};
  HexMesh m(f, mat, {}, {{0, "background"}, {3, "sand"}, {-1, "air"}, {7, "clay"}});
  const io::PositiveMaterialIds n(m);
  REQUIRE(n(3) == 3);
  REQUIRE(n(7) == 7);
  REQUIRE(n(-1) == 8);
  REQUIRE(n(0) == 9);
  REQUIRE(n.describe(m) == std::vector<std::string>{"material -1 (air) -> 8", "material 0 (background) -> 9"});
  HexMesh plain(f, std::vector<std::int32_t>{1, 2, 2, 1});
  REQUIRE(io::PositiveMaterialIds(plain).moved().empty());
}

TEST_CASE("deal.II hierarchy: every leaf's box and material from LEVEL I J K", "[io][dealii]") {
  for (Balance bal : {Balance::Vertex, Balance::Face}) {
    // A single deep refinement at a corner: with face balance the diagonal neighbours may differ
    // by two levels, which the file must then state as "face".
    Forest f(Box3{{-10, 5, -3}, {20, 25, 7}}, 3, 2, 1, 6);
    AdaptOptions ao;
    ao.balance = bal;
    for (int c = 0; c < 4; ++c) {
      std::vector<std::int8_t> flags(f.size(), kKeep);
      for (std::size_t i = 0; i < f.size(); ++i) {
        const Box3 b = f.cell_box(i);
        if (b.lo.x <= 0 && b.hi.x >= 0 && b.lo.y <= 15 && b.hi.y >= 15 && b.lo.z <= 2 && b.hi.z >= 2) flags[i] = kRefine;
      }
      f = f.adapt(flags, ao);
    }
    std::vector<std::int32_t> mat(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) mat[i] = f.centre(i).x < 0 ? 1 : 4;
    HexMesh m(f, mat, {}, {{1, "west side"}, {4, "east"}});
    const fs::path file = work_dir("test_io_outputs") / (bal == Balance::Vertex ? "v.dealii" : "f.dealii");
    io::write_mesh(file.string(), m);
    std::istringstream in(slurp(file));
    std::string line, word;
    double lo[3], hi[3];
    int roots[3];
    std::string balance;
    std::map<int, std::string> names;
    std::size_t leaves = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream s(line);
      s >> word;
      if (word == "box") s >> lo[0] >> lo[1] >> lo[2] >> hi[0] >> hi[1] >> hi[2];
      else if (word == "roots") s >> roots[0] >> roots[1] >> roots[2];
      else if (word == "balance") s >> balance;
      else if (word == "materials") {
        int k;
        s >> k;
        for (int i = 0; i < k; ++i) {
          std::getline(in, line);
          const auto sp = line.find(' ');
          names[std::stoi(line.substr(0, sp))] = line.substr(sp + 1);
        }
      } else if (word == "leaves") s >> leaves;
      if (word == "leaves") break;
    }
    REQUIRE(roots[0] == 3);
    REQUIRE(roots[1] == 2);
    REQUIRE(roots[2] == 1);
    REQUIRE(names == std::map<int, std::string>{{1, "west side"}, {4, "east"}});
    REQUIRE(leaves == m.num_cells());
    REQUIRE(balance == (f.is_balanced(Balance::Vertex) ? "vertex" : "face"));
    if (bal == Balance::Vertex) REQUIRE(balance == "vertex");
    for (std::size_t c = 0; c < leaves; ++c) {
      unsigned l, ijk[3];
      int mid;
      REQUIRE(in >> l >> ijk[0] >> ijk[1] >> ijk[2] >> mid);
      REQUIRE(mid == m.material()[c]);
      REQUIRE(int(l) == m.level()[c]);
      const Box3 b = m.cell_box(c);
      for (int a = 0; a < 3; ++a) {
        const double h = (hi[a] - lo[a]) / (roots[a] * std::ldexp(1.0, int(l)));
        REQUIRE(lo[a] + ijk[a] * h == Approx(b.lo[a]).margin(1e-9));
        REQUIRE(lo[a] + (ijk[a] + 1) * h == Approx(b.hi[a]).margin(1e-9));
      }
    }
    std::string rest;
    REQUIRE(!(in >> rest));
  }
  // Negative ids and dropped cells cannot go to deal.II.
  Forest f(Box3{{0, 0, 0}, {2, 1, 1}}, 2, 1, 1, 2);
  const fs::path dir = work_dir("test_io_outputs");
  REQUIRE_THROWS_AS(io::write_mesh((dir / "neg.dealii").string(), HexMesh(f, std::vector<std::int32_t>{-1, 2})), ModelError);
  const std::vector<std::uint8_t> keep{1, 0};
  REQUIRE_THROWS_AS(io::write_mesh((dir / "drop.dealii").string(), HexMesh(f, std::vector<std::int32_t>{1, 2}, keep)),
                    ModelError);
  REQUIRE(!fs::exists(dir / "neg.dealii"));
}

TEST_CASE("legacy VTK 3.0 ASCII: MaterialID first, no FIELD, same cells as 4.2", "[io][vtk]") {
  HexMesh m = sample_mesh(false, 2);
  const fs::path file = work_dir("test_io_outputs") / "ascii3.vtk";
  io::WriteOptions o;
  o.vtk_ascii_3 = true;
  io::write_mesh(file.string(), m, o);
  std::istringstream in(slurp(file));
  std::string line;
  std::getline(in, line);
  REQUIRE(line == "# vtk DataFile Version 3.0");
  std::getline(in, line);
  std::getline(in, line);
  REQUIRE(line == "ASCII");
  const std::string text = slurp(file);
  REQUIRE(text.find("FIELD") == std::string::npos);
  const auto md = text.find("SCALARS MaterialID int 1\n");
  REQUIRE(md != std::string::npos);
  REQUIRE(md < text.find("SCALARS MaterialIDs int 1\n"));
  // Points, cells and both material arrays parse back to the mesh.
  std::string word;
  std::size_t n;
  std::istringstream t(text.substr(text.find("POINTS")));
  t >> word >> n >> word;
  REQUIRE(n == m.num_nodes());
  for (std::size_t v = 0; v < n; ++v) {
    double x, y, z;
    t >> x >> y >> z;
    REQUIRE(Vec3{x, y, z} == m.nodes()[v]);
  }
  std::size_t nc, total;
  t >> word >> nc >> total;
  REQUIRE(word == "CELLS");
  REQUIRE(nc == m.num_cells());
  for (std::size_t c = 0; c < nc; ++c) {
    int k;
    t >> k;
    REQUIRE(k == 8);
    for (int i = 0; i < 8; ++i) {
      std::uint32_t v;
      t >> v;
      REQUIRE(v == m.hex(c)[i]);
    }
  }
  for (const char* name : {"MaterialID", "MaterialIDs"}) {
    std::istringstream s(text.substr(text.find(std::string("SCALARS ") + name + " int")));
    std::getline(s, line);
    std::getline(s, line);
    for (std::size_t c = 0; c < nc; ++c) {
      int id;
      s >> id;
      REQUIRE(id == m.material()[c]);
    }
  }
}
