// STL reader: formats, welding, and every error path (empty, truncated, bad count, garbage, NaN/Inf).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "hulk/common/error.hpp"
#include "hulk/surface_io/surface_io.hpp"
#include "scratch_files.hpp"

using namespace hulk;
namespace fs = std::filesystem;

namespace {

fs::path scratch() { return test::scratch_dir("test_stl"); }
std::string write_file(const std::string& name, const std::string& bytes) {
  return test::write_scratch("test_stl", name, bytes);
}

// A unit tetrahedron, outward oriented, as raw corner floats.
const float kTet[4][9] = {{0, 0, 0, 0, 1, 0, 1, 0, 0},
                          {0, 0, 0, 1, 0, 0, 0, 0, 1},
                          {0, 0, 0, 0, 0, 1, 0, 1, 0},
                          {1, 0, 0, 0, 1, 0, 0, 0, 1}};

std::string binary_stl(std::uint32_t count_in_header, int records, const char* header_text = "") {
  std::string s(80, '\0');
  std::memcpy(s.data(), header_text, std::min<std::size_t>(80, std::strlen(header_text)));
  s.append(reinterpret_cast<const char*>(&count_in_header), 4);
  for (int r = 0; r < records; ++r) {
    float rec[12] = {0, 0, 0};
    std::memcpy(rec + 3, kTet[r % 4], sizeof(float) * 9);
    s.append(reinterpret_cast<const char*>(rec), 48);
    s.append(2, '\0');
  }
  return s;
}

std::string ascii_facet(const float* v, const char* nl = "\n") {
  std::string s = std::string("facet normal 0 0 0") + nl + " outer loop" + nl;
  for (int k = 0; k < 3; ++k)
    s += "  vertex " + std::to_string(v[3 * k]) + " " + std::to_string(v[3 * k + 1]) + " " +
         std::to_string(v[3 * k + 2]) + nl;
  return s + " endloop" + nl + "endfacet" + nl;
}

std::string error_of(const std::string& path) {
  try {
    read_stl(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("binary STL is read and welded on exact coordinates") {
  StlReadInfo info;
  auto soup = read_stl(write_file("tet.stl", binary_stl(4, 4)), &info);
  CHECK(info.format == StlFormat::Binary);
  CHECK(soup.triangles.size() == 4);
  CHECK(soup.points.size() == 4);  // 12 corners weld to 4 vertices
  CHECK(soup.name == "tet");
  CHECK(soup.bbox() == Box3{{0, 0, 0}, {1, 1, 1}});
}

TEST_CASE("binary STL whose header starts with 'solid' is still binary") {
  StlReadInfo info;
  auto soup = read_stl(write_file("solidheader.stl", binary_stl(4, 4, "solid exported by CAD")), &info);
  CHECK(info.format == StlFormat::Binary);
  CHECK(soup.triangles.size() == 4);
}

TEST_CASE("ASCII STL: several blocks, CRLF, mixed case keywords") {
  std::string s = "SOLID top\r\n" + ascii_facet(kTet[0], "\r\n") + ascii_facet(kTet[1], "\r\n") +
                  "ENDSOLID top\r\n";
  s += "solid sides\n" + ascii_facet(kTet[2]) + ascii_facet(kTet[3]) + "endsolid sides\n";
  // upper-case a keyword inside a facet too
  auto pos = s.find("outer loop", s.find("solid sides"));
  s.replace(pos, 10, "OUTER LOOP");
  StlReadInfo info;
  auto soup = read_stl(write_file("blocks.stl", s), &info);
  CHECK(info.format == StlFormat::Ascii);
  CHECK(soup.triangles.size() == 4);
  CHECK(soup.points.size() == 4);  // welded across blocks
  REQUIRE(soup.patch_names.size() == 2);
  CHECK(soup.patch_names[0] == "top");
  CHECK(soup.patch_names[1] == "sides");
  CHECK(soup.patch == std::vector<std::uint32_t>{0, 0, 1, 1});
}

TEST_CASE("negative zero welds with positive zero") {
  float a[9] = {-0.0f, 0, 0, 1, 0, 0, 0, 1, 0};
  float b[9] = {0.0f, 0, 0, 0, 1, 0, 0, 0, 1};
  std::string s = "solid z\n" + ascii_facet(a) + ascii_facet(b) + "endsolid z\n";
  auto soup = read_stl(write_file("negzero.stl", s));
  CHECK(soup.points.size() == 4);
}

TEST_CASE("write then read round-trips binary and ASCII exactly") {
  TriangleSoup soup;
  soup.name = "rt";
  std::vector<Vec3> corners;
  for (auto& t : kTet)
    for (int k = 0; k < 3; ++k) corners.push_back({t[3 * k] + 0.1f, t[3 * k + 1] * 3.3f, t[3 * k + 2] - 7.7f});
  weld_into(soup, corners);
  for (auto fmt : {StlFormat::Binary, StlFormat::Ascii}) {
    std::string p = (scratch() / (fmt == StlFormat::Binary ? "rt_b.stl" : "rt_a.stl")).string();
    write_stl(p, soup, fmt);
    auto back = read_stl(p);
    CHECK(back.points == soup.points);
    CHECK(back.triangles == soup.triangles);
  }
}

TEST_CASE("read_solid welds several files into one solid") {
  std::string a = write_file("part_a.stl", binary_stl(2, 2));
  std::string s = "solid b\n" + ascii_facet(kTet[2]) + ascii_facet(kTet[3]) + "endsolid b\n";
  std::string b = write_file("part_b.stl", s);
  auto soup = read_solid("tet", {a, b});
  CHECK(soup.name == "tet");
  CHECK(soup.triangles.size() == 4);
  CHECK(soup.points.size() == 4);
  CHECK(soup.files.size() == 2);
  CHECK(soup.patch_names.size() == 2);
  CHECK(soup.file_of_patch == std::vector<std::uint32_t>{0, 1});
}

TEST_CASE("reader errors name the file and the place") {
  SECTION("empty file") {
    auto p = write_file("empty.stl", "");
    CHECK_THAT(error_of(p), Catch::Contains("empty.stl") && Catch::Contains("empty file"));
  }
  SECTION("missing file") {
    CHECK_THAT(error_of((scratch() / "nope.stl").string()), Catch::Contains("cannot open"));
  }
  SECTION("truncated binary record") {
    std::string s = binary_stl(4, 4);
    s.resize(s.size() - 20);
    auto msg = error_of(write_file("trunc.stl", s));
    CHECK_THAT(msg, Catch::Contains("trunc.stl") && Catch::Contains("truncated") &&
                        Catch::Contains("record 3") && Catch::Contains("byte offset 234"));
  }
  SECTION("lying header count does not allocate") {
    auto msg = error_of(write_file("liar.stl", binary_stl(0xfffffff0u, 4)));
    CHECK_THAT(msg, Catch::Contains("truncated") && Catch::Contains("4294967280"));
  }
  SECTION("count smaller than the data") {
    auto msg = error_of(write_file("extra.stl", binary_stl(3, 4)));
    CHECK_THAT(msg, Catch::Contains("disagrees with the file size"));
  }
  SECTION("zero triangles, binary and ASCII") {
    CHECK_THAT(error_of(write_file("zero.stl", binary_stl(0, 0))), Catch::Contains("zero triangles"));
    CHECK_THAT(error_of(write_file("zero_a.stl", "solid x\nendsolid x\n")), Catch::Contains("zero triangles"));
  }
  SECTION("too short to be binary, not ASCII") {
    CHECK_THAT(error_of(write_file("short.stl", "hello")), Catch::Contains("not an STL file"));
  }
  SECTION("NaN and Inf in binary") {
    std::string s = binary_stl(4, 4);
    float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(s.data() + 84 + 50 * 2 + 12 + 4, &nan, 4);
    CHECK_THAT(error_of(write_file("nan.stl", s)),
               Catch::Contains("triangle 2") && Catch::Contains("byte offset 184") && Catch::Contains("NaN"));
    float inf = std::numeric_limits<float>::infinity();
    s = binary_stl(4, 4);
    std::memcpy(s.data() + 84 + 12, &inf, 4);
    CHECK_THAT(error_of(write_file("inf.stl", s)), Catch::Contains("triangle 0") && Catch::Contains("infinite"));
  }
  SECTION("NaN and Inf in ASCII, with line numbers") {
    std::string s = "solid n\n" + ascii_facet(kTet[0]);
    s += "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 1 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid n\n";
    CHECK_THAT(error_of(write_file("nan_a.stl", s)), Catch::Contains("nan_a.stl:12") && Catch::Contains("NaN"));
    s = "solid n\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 inf 0\nendloop\nendfacet\nendsolid\n";
    CHECK_THAT(error_of(write_file("inf_a.stl", s)), Catch::Contains("inf_a.stl:6"));
  }
  SECTION("non-numeric token") {
    std::string s = "solid n\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0x 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n";
    CHECK_THAT(error_of(write_file("nonnum.stl", s)), Catch::Contains("nonnum.stl:5") && Catch::Contains("not a number: '0x'"));
  }
  SECTION("missing endsolid and broken structure") {
    std::string s = "solid n\n" + ascii_facet(kTet[0]);
    CHECK_THAT(error_of(write_file("noend.stl", s)), Catch::Contains("missing 'endsolid'"));
    s = "solid n\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n";
    CHECK_THAT(error_of(write_file("twov.stl", s)), Catch::Contains("twov.stl:6") && Catch::Contains("expected 'vertex'"));
  }
  SECTION("garbage text") {
    CHECK_THAT(error_of(write_file("garbage.stl", std::string(200, 'x'))), Catch::Contains("garbage.stl"));
  }
}
