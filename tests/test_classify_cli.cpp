// `hulk-robust classify` end to end: its output against CGAL Side_of_triangle_mesh (exact
// predicates) on random points and on points exactly on the basin's interfaces, with the
// first-solid-wins rule applied by the test itself.
#include <catch2/catch.hpp>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "hulk/generate/generate.hpp"

using namespace hulk;
namespace fs = std::filesystem;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

namespace {

struct Row {
  double x, y, z;
  int material;
  std::string where;
};

std::vector<Row> run_classify(const std::string& args, const std::vector<Vec3>& pts, const fs::path& dir) {
  fs::path in = dir / "points.csv", out = dir / "out.csv";
  {
    std::ofstream f(in);
    f << "x,y,z\n";
    f.precision(17);
    for (auto& p : pts) f << p.x << "," << p.y << "," << p.z << "\n";
  }
  std::string cmd = std::string(HULK_CLI) + " classify " + args + " " + in.string() + " > " + out.string();
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::vector<Row> rows;
  std::ifstream f(out);
  std::string line;
  while (std::getline(f, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    Row r;
    ss >> r.x >> r.y >> r.z >> r.material >> r.where;
    rows.push_back(r);
  }
  return rows;
}

Mesh to_mesh(const TriangleSoup& s) {
  Mesh m;
  std::vector<Mesh::Vertex_index> v;
  for (auto& p : s.points) v.push_back(m.add_vertex({p.x, p.y, p.z}));
  for (auto& t : s.triangles) m.add_face(v[t[0]], v[t[1]], v[t[2]]);
  return m;
}

}  // namespace

TEST_CASE("classify CLI agrees with Side_of_triangle_mesh on the basin, boundary points included") {
  fs::path dir = fs::path(HULK_BINARY_DIR) / "test_classify_cli";
  fs::create_directories(dir);
  GeneratedModel g = make_basin(3, 12);
  std::string manifest = write_model(g, (dir / "basin").string(), StlFormat::Binary);

  std::vector<Mesh> meshes;
  for (auto& s : g.solids) meshes.push_back(to_mesh(s.parts.at(0).soup));
  std::vector<std::unique_ptr<CGAL::Side_of_triangle_mesh<Mesh, K>>> sides;
  for (auto& m : meshes) sides.push_back(std::make_unique<CGAL::Side_of_triangle_mesh<Mesh, K>>(m));

  std::vector<Vec3> pts;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(g.box.lo.x - 100, g.box.hi.x + 100),
      uy(g.box.lo.y - 100, g.box.hi.y + 100), uz(g.box.lo.z - 100, g.box.hi.z + 100);
  for (int i = 0; i < 20000; ++i) pts.push_back({ux(rng), uy(rng), uz(rng)});
  // Exactly on interfaces: vertices of the shared surfaces and midpoints of their edges.
  const TriangleSoup& mid = g.solids[1].parts[0].soup;
  for (std::size_t t = 0; t < mid.triangles.size(); ++t) {
    Vec3 a = mid.corner(t, 0), b = mid.corner(t, 1);
    pts.push_back(a);
    pts.push_back(0.5 * (a + b));
  }

  auto rows = run_classify(manifest, pts, dir);
  REQUIRE(rows.size() == pts.size());
  std::size_t wrong = 0, boundary = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    CHECK(rows[i].x == pts[i].x);  // echoed exactly (shortest round-trip form)
    int material = 0;
    std::string where = "outside";
    for (std::size_t s = 0; s < sides.size(); ++s) {
      auto r = (*sides[s])(K::Point_3(pts[i].x, pts[i].y, pts[i].z));
      if (r != CGAL::ON_UNBOUNDED_SIDE) {
        material = g.solids[s].material;
        where = r == CGAL::ON_BOUNDARY ? "boundary" : "inside";
        break;
      }
    }
    boundary += where == "boundary";
    wrong += rows[i].material != material || rows[i].where != where;
  }
  CHECK(wrong == 0);
  CHECK(boundary == 2 * mid.triangles.size());  // every on-surface point (midpoints are exact)
}

TEST_CASE("classify CLI reports bad points input with the line number") {
  fs::path dir = fs::path(HULK_BINARY_DIR) / "test_classify_cli";
  fs::create_directories(dir);
  GeneratedModel g = make_dike(8);
  std::string manifest = write_model(g, (dir / "dike").string(), StlFormat::Binary);
  fs::path bad = dir / "bad.csv";
  std::ofstream(bad) << "1,2,3\n4,five,6\n";
  std::string cmd = std::string(HULK_CLI) + " classify " + manifest + " " + bad.string() + " > " +
                    (dir / "bad.out").string() + " 2> " + (dir / "bad.err").string();
  int rc = std::system(cmd.c_str());
  CHECK(WEXITSTATUS(rc) == 2);
  std::ifstream err(dir / "bad.err");
  std::string msg((std::istreambuf_iterator<char>(err)), {});
  CHECK_THAT(msg, Catch::Contains("bad.csv:2"));
}
