// VTU / legacy VTK writers, read back with Debian's meshio (/usr/bin/python3) as the oracle.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "hulk/common/error.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/vtk.hpp"
#include "hulk/io/vtu.hpp"
#include "hulk/io/writer.hpp"
#include "io_test_common.hpp"

using namespace hulk;
namespace fs = std::filesystem;

namespace {

fs::path work_dir() {
  fs::path d = fs::path(HULK_BINARY_DIR) / "test_vtu";
  fs::create_directories(d);
  return d;
}

// meshio reads the file; python computes per-material volumes from the points alone.
const char* kReader = R"PY(
import json, sys
import numpy as np
import meshio
m = meshio.read(sys.argv[1])
hexes = [c.data for c in m.cells if c.type == "hexahedron"]
other = [c.type for c in m.cells if c.type != "hexahedron"]
conn = np.concatenate(hexes) if hexes else np.zeros((0, 8), dtype=int)
def cell(name):
    return np.concatenate([np.asarray(a).reshape(-1) for a in m.cell_data[name]])
mat = cell("MaterialIDs")
lev = cell("level")
p = m.points[conn]                    # (n, 8, 3)
vol = np.prod(p.max(axis=1) - p.min(axis=1), axis=1)
per = {}
for k in np.unique(mat):
    per[str(int(k))] = float(vol[mat == k].sum())
out = {
    "points": m.points.tolist(),
    "conn": conn.tolist(),
    "other_cell_types": other,
    "material": mat.astype(int).tolist(),
    "level": lev.astype(int).tolist(),
    "volume": per,
    "field": {k: np.asarray(v).astype(int).reshape(-1).tolist() for k, v in m.field_data.items()},
}
json.dump(out, open(sys.argv[2], "w"))
)PY";

nlohmann::json read_with_meshio(const fs::path& file) {
  fs::path script = work_dir() / "read_meshio.py";
  {
    std::ofstream s(script);
    s << kReader;
  }
  fs::path out = file.string() + ".json";
  fs::remove(out);
  std::string cmd = "/usr/bin/python3 " + script.string() + " " + file.string() + " " +
                    out.string() + " 2>" + file.string() + ".err";
  int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::ifstream e(file.string() + ".err");
    std::stringstream ss;
    ss << e.rdbuf();
    FAIL("meshio could not read " << file << ": " << ss.str());
  }
  std::ifstream in(out);
  return nlohmann::json::parse(in);
}

HexMesh sample_mesh(bool drop) {
  Forest f = iotest::sample_forest();
  std::vector<std::int32_t> mat(f.size());
  std::vector<std::uint8_t> keep(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    Vec3 p = f.centre(i);
    mat[i] = std::hypot(p.x - 3, p.y - 14, p.z - 1) < 6 ? 2 : (p.z < 0 ? 1 : 0);
    keep[i] = mat[i] != 0;
  }
  return HexMesh(f, mat, drop ? std::span<const std::uint8_t>(keep) : std::span<const std::uint8_t>(),
                 {{0, "background"}, {1, "lower layer"}, {2, "sphere<&>"}});
}

void compare(const HexMesh& m, const nlohmann::json& j, bool legacy) {
  REQUIRE(j["other_cell_types"].empty());
  REQUIRE(j["conn"].size() == m.num_cells());
  REQUIRE(j["points"].size() == m.num_nodes());
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    for (int a = 0; a < 3; ++a) REQUIRE(j["points"][i][a].get<double>() == m.nodes()[i][a]);
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    for (int k = 0; k < 8; ++k) REQUIRE(j["conn"][c][k].get<std::uint32_t>() == m.hex(c)[k]);
    REQUIRE(j["material"][c].get<int>() == m.material()[c]);
    REQUIRE(j["level"][c].get<int>() == m.level()[c]);
  }
  std::map<int, double> vol;
  for (std::size_t c = 0; c < m.num_cells(); ++c) vol[m.material()[c]] += m.cell_volume(c);
  REQUIRE(j["volume"].size() == vol.size());
  for (auto& [id, v] : vol) REQUIRE(j["volume"][std::to_string(id)].get<double>() == Approx(v).epsilon(1e-12));
  // Material names as field data: name -> [id].
  REQUIRE(j["field"].size() == m.materials().size());
  for (const Material& mt : m.materials()) {
    std::string key = mt.name;
    if (legacy) {
      std::string enc;
      for (unsigned char c : key) {
        if (std::isalnum(c) || c == '_' || c == '-' || c == '.') enc += char(c);
        else {
          char b[4];
          std::snprintf(b, sizeof b, "%%%02X", c);
          enc += b;
        }
      }
      key = enc;
    }
    REQUIRE(j["field"].contains(key));
    REQUIRE(j["field"][key] == nlohmann::json::array({mt.id}));
  }
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::size_t temp_files(const fs::path& dir) {
  std::size_t n = 0;
  for (auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++n;
  return n;
}

}  // namespace

TEST_CASE("VTU raw, VTU zlib and legacy VTK read back with meshio", "[io]") {
  for (bool drop : {false, true}) {
    HexMesh m = sample_mesh(drop);
    REQUIRE(m.num_cells() > 1000);
    const std::string tag = drop ? "_drop" : "";
    fs::path raw = work_dir() / ("raw" + tag + ".vtu"), zip = work_dir() / ("zip" + tag + ".vtu"),
             vtk = work_dir() / ("legacy" + tag + ".vtk");
    io::write_mesh(raw.string(), m);
    io::WriteOptions z;
    z.compress = true;
    z.threads = 2;
    io::write_mesh(zip.string(), m, z);
    io::write_mesh(vtk.string(), m);
    REQUIRE(fs::file_size(zip) < fs::file_size(raw));
    compare(m, read_with_meshio(raw), false);
    compare(m, read_with_meshio(zip), false);
    compare(m, read_with_meshio(vtk), true);
  }
}

TEST_CASE("writers are deterministic", "[io]") {
  HexMesh a = sample_mesh(false), b = sample_mesh(false);
  const fs::path d = work_dir();
  io::WriteOptions z1, z2;
  z1.compress = z2.compress = true;
  z1.threads = 1;
  z2.threads = 3;
  io::write_mesh((d / "det1.vtu").string(), a, z1);
  io::write_mesh((d / "det2.vtu").string(), b, z2);
  REQUIRE(slurp(d / "det1.vtu") == slurp(d / "det2.vtu"));
  io::write_mesh((d / "det1.vtk").string(), a);
  io::write_mesh((d / "det2.vtk").string(), b);
  REQUIRE(slurp(d / "det1.vtk") == slurp(d / "det2.vtk"));
  io::write_mesh((d / "det3.vtu").string(), a);
  io::write_mesh((d / "det4.vtu").string(), b);
  REQUIRE(slurp(d / "det3.vtu") == slurp(d / "det4.vtu"));
}

TEST_CASE("a failed write leaves no file and keeps an old one", "[io]") {
  HexMesh m = sample_mesh(false);
  const fs::path d = work_dir() / "fail";
  fs::remove_all(d);
  fs::create_directories(d);
  for (const char* name : {"out.vtu", "out.vtk"}) {
    const fs::path p = d / name;
    io::WriteOptions bad;
    bad.fail_after_bytes = 5000;
    REQUIRE_THROWS_AS(io::write_mesh(p.string(), m, bad), OutputError);
    REQUIRE(!fs::exists(p));
    REQUIRE(temp_files(d) == 0);
    // An existing file survives a failed overwrite untouched.
    io::write_mesh(p.string(), m);
    const std::string before = slurp(p);
    bad.compress = true;
    REQUIRE_THROWS(io::write_mesh(p.string(), m, bad));
    REQUIRE(slurp(p) == before);
    REQUIRE(temp_files(d) == 0);
  }
  REQUIRE_THROWS_AS(io::write_mesh((d / "out.xyz").string(), m), InputError);
  REQUIRE_THROWS_AS(io::write_mesh((d / "noext").string(), m), InputError);
  REQUIRE(!fs::exists(d / "out.xyz"));
  REQUIRE_THROWS(io::write_mesh((d / "missing_dir" / "x.vtu").string(), m));
  REQUIRE(io::format_from_path("A.VTU") == io::Format::Vtu);
  // AtomicFile on its own: nothing visible before commit, removed when abandoned.
  {
    io::AtomicFile f((d / "plain.txt").string());
    f.write("hello");
    REQUIRE(!fs::exists(d / "plain.txt"));
    REQUIRE(fs::exists(f.temp_path()));
  }
  REQUIRE(!fs::exists(d / "plain.txt"));
  REQUIRE(temp_files(d) == 0);
  {
    io::AtomicFile f((d / "plain.txt").string());
    f.write("hello");
    f.commit();
  }
  REQUIRE(slurp(d / "plain.txt") == "hello");
}
