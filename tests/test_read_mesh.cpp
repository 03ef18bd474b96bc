// Mesh readers: our own VTU/VTK files read back exactly; files rewritten by meshio (shuffled
// cells, renumbered points, ascii / base64 / zlib / float32 / legacy 4.2 and 5.1) give the same
// cells; hand-made VTU variants (inline binary, big endian, UInt32 headers, voxels); errors.
#include <catch2/catch.hpp>

#include <map>
#include <tuple>

#include "hulk/compare/compare.hpp"
#include "hulk/common/error.hpp"
#include "hulk/io/read_mesh.hpp"
#include "hulk/io/vtk.hpp"
#include "hulk/io/vtu.hpp"
#include "io_test_common.hpp"

using namespace hulk;
using iotest::fs::path;

namespace {

path dir() { return iotest::work_dir("test_read_mesh"); }

using Key = std::tuple<double, double, double, double, double, double>;
Key key(const Box3& b) { return {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z}; }
float f32(double v) { return static_cast<float>(v); }
Key key32(const Box3& b) {
  return {f32(b.lo.x), f32(b.lo.y), f32(b.lo.z), f32(b.hi.x), f32(b.hi.y), f32(b.hi.z)};
}

// Material of every cell of the mesh, by its box (the oracle for reordered files).
std::map<Key, std::int32_t> by_box(const HexMesh& m, bool single = false) {
  std::map<Key, std::int32_t> out;
  for (std::size_t c = 0; c < m.num_cells(); ++c) out[single ? key32(m.cell_box(c)) : key(m.cell_box(c))] = m.material()[c];
  return out;
}

// Every cell of the file is a cell of the mesh with the same material, and the counts agree.
void same_cells(const io::ReadMesh& r, const HexMesh& m, bool single = false) {
  const CellBoxes cb = cell_boxes(r);
  const auto want = by_box(m, single);
  REQUIRE(cb.size() == m.num_cells());
  std::size_t missing = 0, wrong = 0;
  for (std::size_t c = 0; c < cb.size(); ++c) {
    auto it = want.find(key(cb.box[c]));
    if (it == want.end()) ++missing;
    else wrong += it->second != cb.material[c];
  }
  CHECK(missing == 0);
  CHECK(wrong == 0);
}

const char* kRewrite = R"PY(
import sys
import numpy as np
import meshio
from meshio.vtk import _vtk_42
src, outdir = sys.argv[1], sys.argv[2]
m = meshio.read(src)
h = m.cells_dict["hexahedron"]
mat = np.asarray(m.cell_data_dict["MaterialIDs"]["hexahedron"])
rng = np.random.default_rng(5)
perm = rng.permutation(len(h))
pp = rng.permutation(len(m.points))
inv = np.empty_like(pp)
inv[pp] = np.arange(len(pp))
pts = m.points[pp]
hh = inv[h[perm]]
d = {"MaterialIDs": [mat[perm].astype(np.int64)], "other": [np.arange(len(h), dtype=np.float64)]}
out = meshio.Mesh(pts, [("hexahedron", hh)], cell_data=d)
meshio.write(outdir + "/zlib.vtu", out)
meshio.write(outdir + "/raw.vtu", out, compression=None)
meshio.write(outdir + "/ascii.vtu", out, binary=False)
meshio.write(outdir + "/v51.vtk", out)
meshio.write(outdir + "/v51a.vtk", out, binary=False)
_vtk_42.write(outdir + "/v42.vtk", out)
_vtk_42.write(outdir + "/v42a.vtk", out, binary=False)
o32 = meshio.Mesh(pts.astype(np.float32), [("hexahedron", hh)],
                  cell_data={"gmsh:physical": [mat[perm].astype(np.float64)]})
meshio.write(outdir + "/f32.vtu", o32)
open(sys.argv[3], "w").write("{}")
)PY";

std::string b64(const std::string& s) {
  static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  std::size_t i = 0;
  for (; i + 2 < s.size(); i += 3) {
    const unsigned v = (unsigned char)s[i] << 16 | (unsigned char)s[i + 1] << 8 | (unsigned char)s[i + 2];
    o += a[v >> 18], o += a[(v >> 12) & 63], o += a[(v >> 6) & 63], o += a[v & 63];
  }
  if (s.size() - i == 1) {
    const unsigned v = (unsigned char)s[i] << 16;
    o += a[v >> 18], o += a[(v >> 12) & 63], o += "==";
  } else if (s.size() - i == 2) {
    const unsigned v = (unsigned char)s[i] << 16 | (unsigned char)s[i + 1] << 8;
    o += a[v >> 18], o += a[(v >> 12) & 63], o += a[(v >> 6) & 63], o += '=';
  }
  return o;
}

template <class T>
std::string be_bytes(const std::vector<T>& v) {
  std::string s;
  for (T x : v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &x, sizeof(T));
    for (int k = sizeof(T) - 1; k >= 0; --k) s += static_cast<char>(b[k]);
  }
  return s;
}

// A VTU another program might write: inline base64 binary, big-endian, UInt32 headers (header
// and data encoded apart, as VTK does), voxels, Int64 connectivity, an Int16 material array.
void write_voxel_vtu(const path& p, const HexMesh& m) {
  std::vector<double> pts;
  for (auto& n : m.nodes()) pts.insert(pts.end(), {n.x, n.y, n.z});
  static constexpr int kHexToVoxel[8] = {0, 1, 3, 2, 4, 5, 7, 6};
  std::vector<std::int64_t> conn, offs;
  std::vector<std::uint8_t> types;
  std::vector<std::int16_t> mat;
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    for (int k = 0; k < 8; ++k) conn.push_back(m.hex(c)[kHexToVoxel[k]]);
    offs.push_back(static_cast<std::int64_t>(8 * (c + 1)));
    types.push_back(11);
    mat.push_back(static_cast<std::int16_t>(m.material()[c]));
  }
  auto arr = [](const char* type, const char* name, int comps, const std::string& data) {
    const std::uint32_t n = static_cast<std::uint32_t>(data.size());
    return std::string("<DataArray type=\"") + type + "\" Name=\"" + name + "\" NumberOfComponents=\"" +
           std::to_string(comps) + "\" format=\"binary\">\n" + b64(be_bytes(std::vector<std::uint32_t>{n})) +
           b64(data) + "\n</DataArray>\n";
  };
  std::ofstream o(p);
  o << "<?xml version=\"1.0\"?>\n<!-- written by a test -->\n"
    << "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"BigEndian\">\n<UnstructuredGrid>\n"
    << "<Piece NumberOfPoints=\"" << m.num_nodes() << "\" NumberOfCells=\"" << m.num_cells() << "\">\n"
    << "<PointData><DataArray type=\"Float32\" Name=\"t\" format=\"ascii\">"
    << std::string(m.num_nodes() * 2, ' ') << "</DataArray></PointData>\n"
    << "<Points>" << arr("Float64", "Points", 3, be_bytes(pts)) << "</Points>\n<Cells>\n"
    << arr("Int64", "connectivity", 1, be_bytes(conn)) << arr("Int64", "offsets", 1, be_bytes(offs))
    << arr("UInt8", "types", 1, be_bytes(types)) << "</Cells>\n<CellData>\n"
    << arr("Int16", "Material", 1, be_bytes(mat)) << "</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
}

}  // namespace

TEST_CASE("our VTU (raw and zlib) and legacy VTK read back exactly") {
  for (bool drop : {false, true}) {
    HexMesh m = iotest::sample_mesh(drop);
    io::WriteOptions zo;
    zo.compress = true;
    io::write_vtu((dir() / "raw.vtu").string(), m);
    io::write_vtu((dir() / "z.vtu").string(), m, zo);
    io::write_vtk((dir() / "b.vtk").string(), m);
    for (const char* f : {"raw.vtu", "z.vtu", "b.vtk"}) {
      INFO(f << " drop " << drop);
      io::ReadMesh r = io::read_mesh((dir() / f).string());
      CHECK(r.material_array == "MaterialIDs");
      CHECK(std::find(r.cell_arrays.begin(), r.cell_arrays.end(), "level") != r.cell_arrays.end());
      CHECK_FALSE(r.float32_points);
      REQUIRE(r.points.size() == m.num_nodes());
      CHECK(r.points == m.nodes());
      CHECK(r.material == m.material());
      REQUIRE(r.hex.size() == m.connectivity().size());
      CHECK(std::equal(r.hex.begin(), r.hex.end(), m.connectivity().begin()));
      CHECK(r.skipped.empty());
    }
    // The level array can serve as the "material" when asked for by name.
    io::ReadMeshOptions lo;
    lo.material_array = "level";
    io::ReadMesh r = io::read_mesh((dir() / "z.vtu").string(), lo);
    CHECK(std::equal(r.material.begin(), r.material.end(), m.level().begin()));
  }
}

TEST_CASE("files rewritten by meshio with shuffled cells and points hold the same cells") {
  HexMesh m = iotest::sample_mesh(false);
  io::write_vtu((dir() / "src.vtu").string(), m);
  const path out = dir() / "meshio";
  iotest::fs::create_directories(out);
  iotest::run_python(dir(), "rewrite.py", kRewrite, (dir() / "src.vtu").string() + " " + out.string(),
                     dir() / "rewrite.json");
  for (const char* f : {"zlib.vtu", "raw.vtu", "ascii.vtu", "v51.vtk", "v51a.vtk", "v42.vtk", "v42a.vtk"}) {
    INFO(f);
    io::ReadMesh r = io::read_mesh((out / f).string());
    CHECK(r.material_array == "MaterialIDs");
    CHECK(r.points.size() == m.num_nodes());
    same_cells(r, m);
  }
  io::ReadMesh r = io::read_mesh((out / "f32.vtu").string());
  CHECK(r.float32_points);
  CHECK(r.material_array == "gmsh:physical");  // the fallback name
  same_cells(r, m, true);
}

TEST_CASE("inline base64, big-endian, UInt32-header VTU with voxels") {
  HexMesh m = iotest::sample_mesh(true);
  write_voxel_vtu(dir() / "voxel.vtu", m);
  io::ReadMesh r = io::read_mesh((dir() / "voxel.vtu").string());
  CHECK(r.material_array == "Material");
  // Voxel corners are put back into hexahedron order.
  REQUIRE(r.hex.size() == m.connectivity().size());
  CHECK(std::equal(r.hex.begin(), r.hex.end(), m.connectivity().begin()));
  same_cells(r, m);
}

TEST_CASE("unreadable meshes throw InputError naming the file") {
  HexMesh m = iotest::sample_mesh(false);
  io::WriteOptions zo;
  zo.compress = true;
  const std::string raw = (dir() / "e_raw.vtu").string(), z = (dir() / "e_z.vtu").string(),
                    vtk = (dir() / "e.vtk").string();
  io::write_vtu(raw, m);
  io::write_vtu(z, m, zo);
  io::write_vtk(vtk, m);
  auto write = [&](const char* name, const std::string& data) {
    const std::string p = (dir() / name).string();
    std::ofstream(p, std::ios::binary) << data;
    return p;
  };
  auto fails = [](const std::string& p, const std::string& mat = "") {
    io::ReadMeshOptions o;
    o.material_array = mat;
    try {
      io::read_mesh(p, o);
    } catch (const InputError& e) {
      return std::string(e.what()).find(p) != std::string::npos;
    }
    return false;
  };
  CHECK(fails((dir() / "missing.vtu").string()));
  CHECK(fails(write("empty.vtu", "")));
  CHECK(fails(write("garbage.vtu", "hello world\n")));
  CHECK(fails(write("garbage.vtk", "# vtk DataFile Version 4.2\nx\nBINARY\nDATASET POLYDATA\n")));
  CHECK(fails(write("noext", "\x01\x02 binary junk")));
  const std::string sr = iotest::slurp(raw), sz = iotest::slurp(z), sv = iotest::slurp(vtk);
  for (double cut : {0.2, 0.6, 0.95}) {
    CHECK(fails(write("cut_raw.vtu", sr.substr(0, static_cast<std::size_t>(cut * sr.size())))));
    CHECK(fails(write("cut_z.vtu", sz.substr(0, static_cast<std::size_t>(cut * sz.size())))));
    CHECK(fails(write("cut.vtk", sv.substr(0, static_cast<std::size_t>(cut * sv.size())))));
  }
  // Corrupt compressed bytes in the middle of the appended data.
  std::string bad = sz;
  const std::size_t at = bad.find("_", bad.find("<AppendedData")) + 200;
  for (std::size_t k = 0; k < 64; ++k) bad[at + k] = static_cast<char>(bad[at + k] ^ 0x5a);
  CHECK(fails(write("corrupt_z.vtu", bad)));
  // A named material array that is not there.
  CHECK(fails(raw, "no_such_array"));
  // A point moved so that a hexahedron is no longer a box: read, but rejected as a cell box.
  std::string moved = sr;
  const std::size_t p0 = moved.find("_", moved.find("<AppendedData")) + 1 + 8;  // first point
  double x;
  std::memcpy(&x, moved.data() + p0, 8);
  x += 1e-3;
  std::memcpy(moved.data() + p0, &x, 8);
  const std::string mp = write("moved.vtu", moved);
  io::ReadMesh r = io::read_mesh(mp);
  CHECK_THROWS_AS(cell_boxes(r), InputError);
}
