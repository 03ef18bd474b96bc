// GOCAD Model3d (.ml): regions assembled from signed TFACE parts on a hand-made two-box model
// (shared interface, a dangling fault, a part stored against its key triangle), checked by exact
// volumes and classification; defects refused with file and line; hulk-gen's .ml/.ts round trip
// to the very triangles of its STL parts; directories of surfaces as models.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "hulk/check/check.hpp"
#include "hulk/common/error.hpp"
#include "hulk/generate/generate.hpp"
#include "hulk/model/model.hpp"
#include "hulk/surface_io/gocad.hpp"
#include "hulk/surface_io/surface_io.hpp"
#include "scratch_files.hpp"

using namespace hulk;
namespace fs = std::filesystem;

namespace {

fs::path scratch() { return test::scratch_dir("test_gocad"); }
std::string write_file(const std::string& name, const std::string& bytes) {
  return test::write_scratch("test_gocad", name, bytes);
}

using Triangle = std::array<Vec3, 3>;
using Quad = std::array<Vec3, 4>;

// Two triangles per quad (corners counter-clockwise seen from the normal's side).
std::vector<Triangle> tris(const std::vector<Quad>& quads) {
  std::vector<Triangle> out;
  for (const Quad& q : quads) {
    out.push_back({q[0], q[1], q[2]});
    out.push_back({q[0], q[2], q[3]});
  }
  return out;
}

// The outward sides and one cap of the box [0,1]^2 x [z0,z0+1]: bottom cap (z0) or top cap.
std::vector<Triangle> shell(double z0, bool bottom) {
  const double z1 = z0 + 1;
  std::vector<Quad> q = {
      {{{0, 0, z0}, {0, 0, z1}, {0, 1, z1}, {0, 1, z0}}},  // x = 0
      {{{1, 0, z0}, {1, 1, z0}, {1, 1, z1}, {1, 0, z1}}},  // x = 1
      {{{0, 0, z0}, {1, 0, z0}, {1, 0, z1}, {0, 0, z1}}},  // y = 0
      {{{0, 1, z0}, {0, 1, z1}, {1, 1, z1}, {1, 1, z0}}},  // y = 1
  };
  if (bottom)
    q.push_back({{{0, 0, z0}, {0, 1, z0}, {1, 1, z0}, {1, 0, z0}}});
  else
    q.push_back({{{0, 0, z1}, {1, 0, z1}, {1, 1, z1}, {0, 1, z1}}});
  return tris(q);
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// A TSurf object with one TFACE per entry; `stored_reversed` writes a part's triangles in the
// opposite order to its key triangle (allowed: the key vertices carry the orientation).
struct PartText {
  std::vector<Triangle> tris;
  bool stored_reversed = false;
};
std::string tsurf(const std::string& name, const std::vector<PartText>& parts) {
  std::string s = "GOCAD TSurf 1\nHEADER {\nname:" + name + "\n}\nGEOLOGICAL_FEATURE " + name + "\n";
  int id = 0;
  for (const auto& p : parts) {
    s += "TFACE\n";
    const int base = id + 1;
    for (const Triangle& t : p.tris)
      for (const Vec3& v : t) s += "PVRTX " + std::to_string(++id) + " " + num(v.x) + " " + num(v.y) + " " + num(v.z) + " 0.5\n";
    for (std::size_t t = 0; t < p.tris.size(); ++t) {
      int a = base + 3 * static_cast<int>(t);
      s += p.stored_reversed ? "TRGL " + std::to_string(a) + " " + std::to_string(a + 2) + " " + std::to_string(a + 1) + "\n"
                             : "TRGL " + std::to_string(a) + " " + std::to_string(a + 1) + " " + std::to_string(a + 2) + "\n";
    }
    s += "BSTONE " + std::to_string(base) + "\n";
  }
  return s + "END\n";
}

std::string key(const Triangle& t) {
  std::string s;
  for (const Vec3& v : t) s += "  " + num(v.x) + " " + num(v.y) + " " + num(v.z) + "\n";
  return s;
}

// lower: z in [0,1] (TFACE 1 + interface), upper: z in [1,2] (TFACE 2 + interface), interface
// TFACE 3 with normal +z (out of lower: '+' for lower, '-' for upper), fault TFACE 4 inside
// lower, listed with both signs. '+': the key triangle's normal points out of the region.
struct TwoBoxes {
  std::vector<Triangle> lower = shell(0, true), upper = shell(1, false);
  std::vector<Triangle> interface = tris({{{{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}}});
  std::vector<Triangle> fault = {{{{0.5, 0.25, 0.25}, {0.5, 0.75, 0.25}, {0.5, 0.5, 0.75}}}};
  std::string lower_regions = "REGION 6 lower\n  +1 +3 +4\n  -4 0\n";
  std::string text(const std::string& regions_override = "", const std::string& extra_tsurf = "") const {
    std::string s = "GOCAD Model3d 1\nHEADER {\nname:two_boxes\n}\nGOCAD_ORIGINAL_COORDINATE_SYSTEM\nNAME Default\n"
                    "ZPOSITIVE Elevation\nEND_ORIGINAL_COORDINATE_SYSTEM\n"
                    "TSURF lower_shell\nTSURF upper_shell\nTSURF contact\nTSURF fault\n";
    s += "TFACE 1 boundary lower_shell\n" + key(lower[0]);
    s += "TFACE 2 boundary upper_shell\n" + key(upper[0]);
    s += "TFACE 3 boundary contact\n" + key(interface[0]);
    s += "TFACE 4 fault fault\n" + key(fault[0]);
    s += regions_override.empty()
             ? "REGION 5 Universe\n  -1 -2 0\n" + lower_regions + "REGION 7 upper\n  +2 -3 0\nLAYER sediments\n  6 7 0\n"
             : regions_override;
    s += "SURFACE contact\n  3 0\nEND\n";
    s += tsurf("lower_shell", {{lower}}) + tsurf("upper_shell", {{upper, true}}) + tsurf("contact", {{interface}}) +
         tsurf("fault", {{fault}}) + extra_tsurf;
    return s;
  }
};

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

std::string error_of(const std::string& text, const std::string& file = "bad.ml") {
  try {
    read_gocad_model(write_file(file, text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("Model3d: regions from signed parts, outward, internal fault dropped", "[gocad]") {
  TwoBoxes m;
  std::string path = write_file("two_boxes.ml", m.text());
  GocadModel g = read_gocad_model(path);
  REQUIRE(g.name == "two_boxes");
  REQUIRE(g.regions.size() == 2);
  const GocadRegion& lower = g.regions[0];
  const GocadRegion& upper = g.regions[1];
  CHECK(lower.name == "lower");
  CHECK(upper.name == "upper");
  CHECK(lower.layer == "sediments");
  CHECK(upper.layer == "sediments");
  CHECK(lower.dropped_parts == std::vector<int>{4});
  CHECK(upper.dropped_parts.empty());
  REQUIRE(lower.soup.size() == 12);
  REQUIRE(upper.soup.size() == 12);
  // Exact oracles: each box closed and valid, volume exactly 1 (divergence theorem on a lattice).
  for (const auto* r : {&lower, &upper}) {
    INFO(r->name);
    SolidCheck c = check_solid(r->soup);
    CHECK(c.valid());
    CHECK(soup_volume(r->soup) == 1.0);
  }
  // The interface is in both, with opposite orientations; the upper shell, stored against its
  // key triangle, comes out as the key says.
  std::multiset<Corners> lo = triangles_of(lower.soup), up = triangles_of(upper.soup);
  std::size_t shared_reversed = 0;
  for (const Corners& c : lo) {
    Corners r = {c[0], c[2], c[1]};
    std::rotate(r.begin(), std::min_element(r.begin(), r.end()), r.end());
    shared_reversed += up.count(r);
  }
  CHECK(shared_reversed == 2);
  REQUIRE(g.notes.size() == 2);
  CHECK(g.notes[0].find("region 'lower': dropped 1 internal part(s) listed with both signs (TFACE 4)") != std::string::npos);
  CHECK(g.notes[1].find("Universe") != std::string::npos);

  // As a model source: one solid per region in file order, or as --priority says.
  ModelSpec spec = load_model_source(path);
  REQUIRE(spec.solids.size() == 2);
  CHECK(spec.notes == g.notes);
  ModelOptions mo;
  mo.build_surfaces = false;
  Model model = Model::load(spec, mo);
  CHECK(model.material_at({0.5, 0.5, 0.5}) == 1);
  CHECK(model.material_at({0.5, 0.5, 1.5}) == 2);
  CHECK(model.material_at({0.5, 0.5, 1.0}) == 1);  // on the interface: the first solid
  CHECK(model.material_at({0.5, 0.5, 2.5}) == 0);
  CHECK(model.material_names().at(1) == "lower");
  apply_priority(spec, {"upper"});
  assign_materials(spec);
  Model swapped = Model::load(spec, mo);
  CHECK(swapped.material_names().at(1) == "upper");
  CHECK(swapped.material_at({0.5, 0.5, 1.0}) == 1);  // now the upper box wins the tie
  CHECK(swapped.material_at({0.5, 0.5, 0.5}) == 2);
  REQUIRE_THROWS_WITH(apply_priority(spec, {"middle"}), Catch::Contains("no solid named 'middle'") && Catch::Contains("upper, lower"));
}

TEST_CASE("Model3d defects are refused with file, line and what is wrong", "[gocad]") {
  TwoBoxes m;
  CHECK_THAT(error_of(m.text("REGION 6 lower\n  -1 -3 -9 0\n")), Catch::Contains("REGION lower lists TFACE 9"));
  CHECK_THAT(error_of(m.text("REGION 6 lower\n  -1 -3\n")), Catch::Contains("not terminated by 0"));
  CHECK_THAT(error_of(m.text("REGION 6 lower\n  +4 -4 0\n")), Catch::Contains("has no surface parts left"));
  CHECK_THAT(error_of(m.text("REGION 5 Universe\n  -1 0\n")), Catch::Contains("no REGION besides the Universe"));
  const std::string word = m.text("REGION 6 lower\n  -1 x 0\n");
  const auto word_line = std::count(word.begin(), word.begin() + word.find("  -1 x 0"), '\n') + 1;
  CHECK_THAT(error_of(word), Catch::Contains("bad.ml:" + std::to_string(word_line) + ": REGION lower: not an integer: 'x'"));
  // The TSurf the model names is missing, or has fewer TFACE blocks than the model says.
  std::string t = m.text();
  std::string no_fault = t.substr(0, t.rfind("GOCAD TSurf 1"));
  CHECK_THAT(error_of(no_fault), Catch::Contains("TFACE 4: its surface 'fault' is not in the file"));
  std::string extra = t;
  extra.insert(extra.find("REGION 5"), "TFACE 8 boundary contact\n" + key(m.interface[0]));
  CHECK_THAT(error_of(extra), Catch::Contains("is part 2 of 'contact', whose TSurf has only 1 TFACE block(s)"));
  // Key vertices that are not a triangle of the part.
  std::string badkey = t;
  badkey.replace(badkey.find(key(m.fault[0])), key(m.fault[0]).size(), key(m.interface[0]));
  CHECK_THAT(error_of(badkey), Catch::Contains("TFACE 4: its three key vertices are not a triangle"));
  CHECK_THAT(error_of(t.substr(0, t.size() - 4)), Catch::Contains("no END"));
  CHECK_THAT(error_of(""), Catch::Contains("empty file"));
  CHECK_THAT(error_of("GOCAD TSurf 1\nEND\n"), Catch::Contains("where a Model3d (.ml) was expected"));
  CHECK_THAT(error_of(t + "GOCAD TSurf 1\nHEADER {\nname:fault\n}\nTFACE\nEND\n"), Catch::Contains("a second TSurf named 'fault'"));
}

TEST_CASE("hulk-gen models as .ml and .ts give back the STL parts' triangles", "[gocad][generate]") {
  GeneratedModel g = make_model("faulted", 3, 12);
  fs::path dir = scratch() / "faulted";
  write_model(g, dir.string(), StlFormat::Binary);
  std::string ml = write_model_gocad(g, dir.string());
  GocadModel m = read_gocad_model(ml);
  std::size_t r = 0;
  for (const auto& s : g.solids)
    for (std::size_t p = 0; p < s.parts.size(); ++p, ++r) {
      REQUIRE(r < m.regions.size());
      INFO(m.regions[r].name);
      CHECK(m.regions[r].name == s.name + "_" + std::to_string(p + 1));
      CHECK(m.regions[r].layer == s.name);
      CHECK(triangles_of(m.regions[r].soup) == triangles_of(s.parts[p].soup));
      TriangleSoup ts = read_surface((dir / fs::path(s.parts[p].file).replace_extension(".ts")).string());
      CHECK(triangles_of(ts) == triangles_of(s.parts[p].soup));
      CHECK(triangles_of(read_stl((dir / s.parts[p].file).string())) == triangles_of(ts));
    }
  CHECK(r == m.regions.size());
  // model_ts.json: the same solids, materials and volumes as model.json.
  ModelSpec a = load_model_source((dir / "model.json").string()), b = load_model_source((dir / "model_ts.json").string());
  REQUIRE(a.solids.size() == b.solids.size());
  for (std::size_t i = 0; i < a.solids.size(); ++i) {
    CHECK(a.solids[i].name == b.solids[i].name);
    CHECK(a.solids[i].volume == b.solids[i].volume);
    CHECK(a.solids[i].files.size() == b.solids[i].files.size());
  }
}

TEST_CASE("a directory of surface files is a model: one solid per file, in name order", "[gocad]") {
  fs::path dir = scratch() / "gempy";
  fs::remove_all(dir);
  fs::create_directories(dir);
  GeneratedModel g = make_model("basin", 2, 8);
  write_tsurf((dir / "b_top.ts").string(), g.solids[1].parts[0].soup);
  write_stl((dir / "a_bottom.stl").string(), g.solids[0].parts[0].soup);
  std::ofstream(dir / "README.txt") << "not a surface\n";
  ModelSpec spec = load_model_source(dir.string());
  REQUIRE(spec.solids.size() == 2);
  CHECK(spec.solids[0].name == "a_bottom");
  CHECK(spec.solids[1].name == "b_top");
  Model model = Model::load(spec);
  CHECK(model.solids()[0].volume == Approx(g.solids[0].volume).epsilon(1e-12));
  CHECK(model.solids()[1].volume == Approx(g.solids[1].volume).epsilon(1e-12));
  fs::path empty = scratch() / "empty_dir";
  fs::create_directories(empty);
  REQUIRE_THROWS_WITH(load_model_source(empty.string()), Catch::Contains("holds no surface file"));
  REQUIRE_THROWS_WITH(load_model_source((dir / "b_top.ts").string()), Catch::Contains("a surface file, not a model"));
}
