// Surface formats (OFF, OBJ, PLY, GOCAD TSurf): a tetrahedron read back in every format gives
// the STL reader's triangles; every hostile case measured against CGAL's readers (docs/INPUTS.md)
// is refused with the file, the line or element, and the defect.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include "hulk/check/check.hpp"
#include "hulk/common/error.hpp"
#include "hulk/model/model.hpp"
#include "hulk/surface_io/gocad.hpp"
#include "hulk/surface_io/surface_io.hpp"
#include "scratch_files.hpp"

using namespace hulk;
namespace fs = std::filesystem;

namespace {

fs::path scratch() { return test::scratch_dir("test_surface_io"); }
std::string write_file(const std::string& name, const std::string& bytes) {
  return test::write_scratch("test_surface_io", name, bytes);
}

// Triangles as corner triples, rotated so the smallest corner comes first (orientation kept).
using Corners = std::array<std::array<double, 3>, 3>;
std::multiset<Corners> triangles_of(const TriangleSoup& s) {
  std::multiset<Corners> out;
  for (std::size_t t = 0; t < s.size(); ++t) {
    Corners c;
    for (int k = 0; k < 3; ++k) c[k] = {s.corner(t, k).x, s.corner(t, k).y, s.corner(t, k).z};
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    out.insert(c);
  }
  return out;
}

// The unit tetrahedron (volume 1/6), outward: vertices 0..3, faces 0-based.
const char* kPts = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
const int kFaces[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};

std::string off_text(const std::string& counts = "4 4 0", const std::string& faces = "") {
  std::string s = "OFF\n" + counts + "\n" + kPts;
  if (!faces.empty()) return s + faces;
  for (auto& f : kFaces) s += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  return s;
}

std::string obj_text(const std::string& extra = "") {
  std::string s = "# tetrahedron\no tet\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
  for (auto& f : kFaces)
    s += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " + std::to_string(f[2] + 1) + "\n";
  return s + extra;
}

std::string ply_header(int vertices, int faces, const char* format = "ascii") {
  return std::string("ply\nformat ") + format + " 1.0\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(faces) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string ply_binary(float nan_at = 0, int bad_index = -1, std::size_t cut = 0, std::size_t extra = 0) {
  std::string s = ply_header(4, 4, "binary_little_endian");
  const float p[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c) {
      float v = (i == 1 && c == 0 && nan_at != 0) ? nan_at : p[i][c];
      s.append(reinterpret_cast<const char*>(&v), 4);
    }
  for (int f = 0; f < 4; ++f) {
    s.push_back(3);
    for (int k = 0; k < 3; ++k) {
      std::int32_t i = (f == 3 && k == 2 && bad_index >= 0) ? bad_index : kFaces[f][k];
      s.append(reinterpret_cast<const char*>(&i), 4);
    }
  }
  s.resize(s.size() - cut);
  return s + std::string(extra, '\0');
}

std::string ts_text(const std::string& vertices, const std::string& triangles = "TRGL 1 3 2\nTRGL 1 2 4\nTRGL 2 3 4\nTRGL 1 4 3\n",
                    const char* end = "END\n") {
  return "GOCAD TSurf 1\nHEADER {\nname:tet\n}\nTFACE\n" + vertices + triangles + end;
}
const char* kTsVertices = "VRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\nVRTX 4 0 0 1\n";

std::string error_of(const std::string& path) {
  try {
    read_surface(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// The tetrahedron every format must give: same triangles as the table, closed, volume 1/6.
void require_tetrahedron(const TriangleSoup& s) {
  TriangleSoup expected;
  std::vector<Vec3> corners;
  const Vec3 v[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (auto& f : kFaces)
    for (int k : f) corners.push_back(v[k]);
  weld_into(expected, corners);
  REQUIRE(s.points.size() == 4);
  REQUIRE(triangles_of(s) == triangles_of(expected));
  REQUIRE(check_solid(s).valid());
  REQUIRE(soup_volume(s) == Approx(1.0 / 6).epsilon(1e-15));
}

}  // namespace

TEST_CASE("every surface format reads the same tetrahedron", "[surface_io]") {
  require_tetrahedron(read_surface(write_file("tet.off", off_text())));
  require_tetrahedron(read_surface(write_file("tet.obj", obj_text())));
  require_tetrahedron(read_surface(write_file("tet_slashes.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\n"
                                                                 "f 1/1 3/1 2/1\nf 1//1 2//1 4//1\nf -3 -2 -1\nf 1 4 3\n")));
  std::string ply = ply_header(4, 4) + kPts;
  for (auto& f : kFaces) ply += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  require_tetrahedron(read_surface(write_file("tet.ply", ply)));
  require_tetrahedron(read_surface(write_file("tet_bin.ply", ply_binary())));
  require_tetrahedron(read_surface(write_file("tet.ts", ts_text(kTsVertices))));
  // What CGAL's GOCAD reader gets wrong: ids that are not 1..n, ATOMs (a vertex repeated under a
  // new id), PVRTX with properties, several TFACEs.
  require_tetrahedron(read_surface(write_file(
      "sparse.ts", ts_text("VRTX 10 0 0 0\nVRTX 20 1 0 0\nVRTX 30 0 1 0\nVRTX 40 0 0 1\n",
                           "TRGL 10 30 20\nTRGL 10 20 40\nTRGL 20 30 40\nTRGL 10 40 30\n"))));
  require_tetrahedron(read_surface(write_file(
      "atom.ts", ts_text("PVRTX 1 0 0 0 7.5\nPVRTX 2 1 0 0 7.5\nPVRTX 3 0 1 0 7.5\nATOM 4 1\nPVRTX 5 0 0 1 7.5\n",
                         "TRGL 1 3 2\nTRGL 4 2 5\nTFACE\nTRGL 2 3 5\nTRGL 4 5 3\n"))));
  // Upper-case extension, and the solid reader welds files of different formats.
  require_tetrahedron(read_surface(write_file("TET.OFF", off_text())));
  TriangleSoup two = read_solid("pair", {write_file("a.off", off_text()), write_file("b.ts", ts_text(kTsVertices))});
  REQUIRE(two.size() == 8);
  REQUIRE(two.points.size() == 4);
  REQUIRE(two.files.size() == 2);
}

TEST_CASE("hostile OFF, OBJ, PLY and TSurf files are refused with file, place and defect", "[surface_io]") {
  struct Case {
    const char* file;
    std::string bytes;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases = {
      {"empty.off", "", {"empty file"}},
      {"garbage.off", "hello world\nnot a mesh\n", {"not a valid OFF"}},
      {"trunc.off", off_text().substr(0, off_text().size() - 6), {"not a valid OFF"}},
      {"nan.off", off_text("4 4 0").replace(off_text().find("1 0 0"), 5, "nan 0 0"), {"not a valid OFF"}},
      {"more.off", off_text("4 9 0"), {"not a valid OFF", "4 vertices"}},
      // CGAL returns success and the first two faces only: the rest is trailing data.
      {"less.off", off_text("4 2 0"), {":9:", "continues after the elements its header counts"}},
      {"index.off", off_text("4 4 0", "3 0 2 1\n3 0 1 7\n3 1 2 3\n3 0 3 2\n"), {"OFF"}},
      {"quad.off", off_text("4 4 0", "3 0 2 1\n3 0 1 3\n4 1 2 3 0\n3 0 3 2\n"), {"face 2", "4 vertices", "only triangles"}},
      {"empty.obj", "", {"empty file"}},
      {"garbage.obj", "hello world\n", {":1:", "not an OBJ record"}},
      {"binary.obj", std::string("v 0 0 0\n\x7f" "ELF\x01\x02", 14), {":2:", "not an OBJ record"}},
      {"trunc.obj", obj_text().substr(0, obj_text().size() - 4), {":10:", "at least 3 vertices"}},
      {"nan.obj", "v 0 0 0\nv nan 0 0\n", {":2:", "NaN"}},
      {"inf.obj", "v 0 0 0\nv 1e999 0 0\n", {":2:", "not a number"}},
      {"shortv.obj", "v 0 0\n", {":1:", "x y z"}},
      // CGAL reads "f 1 2 x" as the face (1, 2) and returns success.
      {"facetok.obj", obj_text("f 1 2 x\n"), {":11:", "not a vertex reference: 'x'"}},
      {"zero.obj", obj_text("f 1 2 0\n"), {":11:", "not a vertex reference: '0'"}},
      {"badidx.obj", obj_text("f 1 2 9\n"), {"not a valid OBJ"}},
      {"quad.obj", obj_text("f 1 2 3 4\n"), {":11:", "face 4", "4 vertices"}},
      {"empty.ply", "", {"empty file"}},
      {"garbage.ply", "hello\n", {"not a valid PLY"}},
      {"trunc.ply", ply_header(4, 4) + kPts + "3 0 2 1\n3 0 1", {"not a valid PLY"}},
      {"more.ply", ply_header(4, 6) + kPts + "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n", {"not a valid PLY"}},
      {"less.ply", ply_header(4, 2) + kPts + "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n", {":16:", "continues after"}},
      // CGAL returns success for these three.
      {"index.ply", ply_header(4, 4) + kPts + "3 0 2 1\n3 0 1 9\n3 1 2 3\n3 0 3 2\n", {"face 1", "vertex 9", "4 vertices"}},
      {"nanbin.ply", ply_binary(std::nanf("")), {"vertex 1", "NaN"}},
      {"indexbin.ply", ply_binary(0, 99), {"face 3", "vertex 99"}},
      {"extrabin.ply", ply_binary(0, -1, 0, 20), {"continues after", "byte offset"}},
      {"truncbin.ply", ply_binary(0, -1, 7), {"not a valid PLY"}},
      {"hugecount.ply", ply_header(2000000000, 4) + kPts, {"not a valid PLY"}},
      {"empty.ts", "", {"empty file"}},
      {"garbage.ts", "hello\nEND\n", {":1:", "expected a 'GOCAD <type>' header"}},
      {"trunc.ts", ts_text(kTsVertices, "TRGL 1 3 2\nTRGL 1 2 4\n", ""), {"no END", "truncated"}},
      {"nan.ts", ts_text("VRTX 1 0 0 0\nVRTX 2 nan 0 0\n"), {":7:", "NaN"}},
      {"word.ts", ts_text("VRTX 1 0 0 0\nVRTX 2 1 zz 0\n"), {":7:", "not a number: 'zz'"}},
      {"badidx.ts", ts_text(kTsVertices, "TRGL 1 3 2\nTRGL 1 2 9\n"), {":11:", "vertex 9"}},
      {"dupid.ts", ts_text("VRTX 1 0 0 0\nVRTX 1 1 0 0\n"), {":7:", "defined twice"}},
      {"atom.ts", ts_text("VRTX 1 0 0 0\nATOM 2 5\n"), {":7:", "repeats vertex 5"}},
      {"junk.ts", ts_text(kTsVertices, "TRGL 1 3 2 junk\n"), {":10:", "exactly three"}},
      {"lower.ts", ts_text(kTsVertices, "TRGL 1 3 2\nhello there\n"), {":11:", "not a GOCAD record"}},
      {"noface.ts", ts_text(kTsVertices, ""), {"zero triangles"}},
      {"binary.ts", std::string("GOCAD TSurf 1\n\x01\x02\x03\n", 18), {":2:", "binary"}},
      {"header.ts", "GOCAD TSurf 1\nHEADER {\nname:x\n", {":2:", "never closed"}},
      {"model.ts", "GOCAD Model3d 1\nEND\n", {":1:", "Model3d", "where a TSurf was expected"}},
  };
  for (const auto& c : cases) {
    INFO(c.file);
    std::string msg = error_of(write_file(c.file, c.bytes));
    INFO(msg);
    CHECK(msg.find(c.file) != std::string::npos);
    for (const auto& s : c.says) CHECK(msg.find(s) != std::string::npos);
  }
  // In memory (the fuzzing entry) the same checks hold.
  REQUIRE_THROWS_AS(read_surface_bytes(ply_binary(0, 99), SurfaceFormat::Ply, "mem.ply"), InputError);
  REQUIRE_THROWS_AS(read_surface_bytes("", SurfaceFormat::Obj, "mem.obj"), InputError);
  require_tetrahedron(read_surface_bytes(obj_text(), SurfaceFormat::Obj, "mem.obj"));
}

TEST_CASE("file names: a model file or an unknown extension gets a clear message", "[surface_io]") {
  std::string ml = write_file("whole.ml", "GOCAD Model3d 1\nEND\n");
  CHECK(error_of(ml).find("whole model") != std::string::npos);
  // Without a known extension the file is read as STL, as before, and the message says so.
  std::string dat = write_file("tet.dat", off_text());
  CHECK(error_of(dat).find("read as STL") != std::string::npos);
  CHECK(error_of((scratch() / "missing.off").string()).find("cannot open") != std::string::npos);
  CHECK(error_of(scratch().string() + "/.").find("not a regular file") != std::string::npos);
}
