// Synthetic models: checked against CGAL (closedness, orientation, self-intersection, volume,
// point containment), exact rational volumes, and an STL round trip.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/Gmpq.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "hulk/error.hpp"
#include "hulk/generate.hpp"

namespace PMP = CGAL::Polygon_mesh_processing;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using Q = CGAL::Gmpq;  // exact rationals

namespace {

Mesh to_mesh(const hulk::TriangleSoup& soup) {
  Mesh m;
  std::vector<Mesh::Vertex_index> v;
  for (const auto& p : soup.points) v.push_back(m.add_vertex(K::Point_3(p.x, p.y, p.z)));
  for (const auto& t : soup.triangles) {
    auto f = m.add_face(v[t[0]], v[t[1]], v[t[2]]);
    REQUIRE(f != Mesh::null_face());  // add_face refuses non-manifold / inconsistent input
  }
  return m;
}

// Exact divergence-theorem volume over the soup's doubles, independent of the generator's
// integer arithmetic.
Q exact_volume(const hulk::TriangleSoup& soup) {
  Q sum = 0;
  for (const auto& t : soup.triangles) {
    Q a[3], b[3], c[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = soup.points[t[0]][k];
      b[k] = soup.points[t[1]][k];
      c[k] = soup.points[t[2]][k];
    }
    sum += a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return sum / 6;
}

// True when d is the double nearest to q (ties either way).
bool nearest_double(double d, const Q& q) {
  Q err = CGAL::abs(Q(d) - q);
  return err <= CGAL::abs(Q(std::nextafter(d, HUGE_VAL)) - q) &&
         err <= CGAL::abs(Q(std::nextafter(d, -HUGE_VAL)) - q);
}

// Every check on one closed part that CGAL can make.
void check_part(const hulk::GeneratedPart& part, double stored_volume, const hulk::Box3& box) {
  INFO(part.file);
  const auto& soup = part.soup;
  for (const auto& p : soup.points)
    for (int c = 0; c < 3; ++c) REQUIRE(static_cast<double>(static_cast<float>(p[c])) == p[c]);
  for (const auto& p : soup.points) REQUIRE(box.contains(p));
  Mesh m = to_mesh(soup);
  REQUIRE(CGAL::is_closed(m));
  REQUIRE(CGAL::is_triangle_mesh(m));
  REQUIRE(PMP::is_outward_oriented(m));
  REQUIRE_FALSE(PMP::does_self_intersect(m));
  for (auto f : faces(m)) REQUIRE_FALSE(PMP::is_degenerate_triangle_face(f, m));
  double v = PMP::volume(m);
  REQUIRE(v > 0);
  REQUIRE(std::abs(v - stored_volume) <= 1e-12 * std::abs(stored_volume));
  REQUIRE(nearest_double(stored_volume, exact_volume(soup)));
}

void check_model(const hulk::GeneratedModel& model) {
  for (const auto& s : model.solids) {
    REQUIRE(s.parts.size() == s.part_volumes.size());
    Q total = 0;
    for (std::size_t i = 0; i < s.parts.size(); ++i) {
      check_part(s.parts[i], s.part_volumes[i], model.box);
      total += exact_volume(s.parts[i].soup);
    }
    REQUIRE(nearest_double(s.volume, total));
  }
}

Q box_volume(const hulk::Box3& b) {
  return (Q(b.hi.x) - b.lo.x) * (Q(b.hi.y) - b.lo.y) * (Q(b.hi.z) - b.lo.z);
}

using Key = std::array<double, 9>;
// A triangle as its sorted corner coordinates (orientation-free).
Key key_of(const hulk::TriangleSoup& s, std::size_t t) {
  std::array<std::array<double, 3>, 3> c;
  for (int k = 0; k < 3; ++k) c[k] = {s.corner(t, k).x, s.corner(t, k).y, s.corner(t, k).z};
  std::sort(c.begin(), c.end());
  Key k;
  for (int i = 0; i < 9; ++i) k[i] = c[i / 3][i % 3];
  return k;
}
double normal_z(const hulk::TriangleSoup& s, std::size_t t) {
  return hulk::cross(s.corner(t, 1) - s.corner(t, 0), s.corner(t, 2) - s.corner(t, 0)).z;
}

// Layer k's upward faces (its roof) and layer k+1's downward faces (its floor) must be the same
// triangles: neighbours share the interface exactly. Box walls are vertical (normal z exactly 0);
// faces on the faulted model's fault plane x = 2000 + (z + 1000) / 2 are left out.
bool on_fault(const hulk::TriangleSoup& s, std::size_t t) {
  for (int k = 0; k < 3; ++k) {
    auto p = s.corner(t, k);
    if (p.x != 2000 + 0.5 * (p.z + 1000)) return false;
  }
  return true;
}
void check_shared_interface(const hulk::TriangleSoup& below, const hulk::TriangleSoup& above) {
  std::set<Key> roof, floor;
  for (std::size_t t = 0; t < below.size(); ++t)
    if (normal_z(below, t) > 0 && !on_fault(below, t)) roof.insert(key_of(below, t));
  for (std::size_t t = 0; t < above.size(); ++t)
    if (normal_z(above, t) < 0 && !on_fault(above, t)) floor.insert(key_of(above, t));
  REQUIRE(!roof.empty());
  REQUIRE(roof == floor);
}

// Random points in the box fall in exactly one part of all the solids (tiling), checked with
// CGAL's Side_of_triangle_mesh.
void check_tiling(const hulk::GeneratedModel& model, int samples) {
  std::vector<Mesh> meshes;
  for (const auto& s : model.solids)
    for (const auto& p : s.parts) meshes.push_back(to_mesh(p.soup));
  std::vector<std::unique_ptr<CGAL::Side_of_triangle_mesh<Mesh, K>>> sides;
  for (auto& m : meshes) sides.push_back(std::make_unique<CGAL::Side_of_triangle_mesh<Mesh, K>>(m));
  std::mt19937_64 rng(7);
  const auto& b = model.box;
  std::uniform_real_distribution<double> ux(b.lo.x, b.hi.x), uy(b.lo.y, b.hi.y), uz(b.lo.z, b.hi.z);
  for (int i = 0; i < samples; ++i) {
    K::Point_3 q(ux(rng), uy(rng), uz(rng));
    int inside = 0, boundary = 0;
    for (auto& side : sides) {
      auto r = (*side)(q);
      inside += r == CGAL::ON_BOUNDED_SIDE;
      boundary += r == CGAL::ON_BOUNDARY;
    }
    INFO(q);
    REQUIRE(boundary == 0);
    REQUIRE(inside == 1);
  }
}

}  // namespace

TEST_CASE("dike: one closed, outward, non-self-intersecting body inside the box", "[generate]") {
  for (int r : {10, 40}) {
    auto model = hulk::make_dike(r);
    INFO("resolution " << r);
    REQUIRE(model.kind == "dike");
    REQUIRE(model.solids.size() == 1);
    REQUIRE(model.solids[0].parts.size() == 1);
    REQUIRE(model.solids[0].material == 1);
    check_model(model);
    // Strictly inside the box: host rock all around.
    auto bb = model.solids[0].parts[0].soup.bbox();
    for (int c = 0; c < 3; ++c) {
      REQUIRE(bb.lo[c] > model.box.lo[c]);
      REQUIRE(bb.hi[c] < model.box.hi[c]);
    }
    // A narrow peak: the top 30% of the body's height occupies under 1% of its plan area.
    const auto& soup = model.solids[0].parts[0].soup;
    double zcut = bb.lo.z + 0.7 * (bb.hi.z - bb.lo.z);
    double plan_above = 0, plan_all = 0;
    for (std::size_t t = 0; t < soup.size(); ++t) {
      double a = 0.5 * normal_z(soup, t);
      if (a <= 0) continue;
      plan_all += a;
      if (soup.corner(t, 0).z > zcut && soup.corner(t, 1).z > zcut && soup.corner(t, 2).z > zcut)
        plan_above += a;
    }
    if (r == 40) {
      REQUIRE(plan_above > 0);
      REQUIRE(plan_above < 0.01 * plan_all);
    }
  }
}

TEST_CASE("basin: formations tile the box and share interface vertices", "[generate]") {
  for (int layers : {1, 3, 5}) {
    int r = layers == 5 ? 24 : 10;
    auto model = hulk::make_basin(layers, r);
    INFO("layers " << layers << " resolution " << r);
    REQUIRE(model.solids.size() == std::size_t(layers));
    check_model(model);
    Q sum = 0;
    for (std::size_t k = 0; k < model.solids.size(); ++k) {
      REQUIRE(model.solids[k].material == int(k) + 1);
      REQUIRE(model.solids[k].parts.size() == 1);
      sum += exact_volume(model.solids[k].parts[0].soup);
    }
    REQUIRE(sum == box_volume(model.box));  // exactly, in rationals
    double dsum = 0;
    for (const auto& s : model.solids) dsum += s.volume;
    REQUIRE(std::abs(dsum - model.box.volume()) <= 1e-12 * model.box.volume());
    for (std::size_t k = 0; k + 1 < model.solids.size(); ++k)
      check_shared_interface(model.solids[k].parts[0].soup, model.solids[k + 1].parts[0].soup);
    if (layers == 5) check_tiling(model, 300);
  }
}

TEST_CASE("faulted: every formation has two closed parts; blocks tile the box", "[generate]") {
  for (int r : {8, 24}) {
    auto model = hulk::make_faulted(4, r);
    INFO("resolution " << r);
    REQUIRE(model.solids.size() == 4);
    check_model(model);
    Q sum = 0;
    for (const auto& s : model.solids) {
      REQUIRE(s.parts.size() == 2);
      for (const auto& p : s.parts) sum += exact_volume(p.soup);
    }
    REQUIRE(sum == box_volume(model.box));
    for (int side = 0; side < 2; ++side)
      for (std::size_t k = 0; k + 1 < model.solids.size(); ++k)
        check_shared_interface(model.solids[k].parts[side].soup, model.solids[k + 1].parts[side].soup);
    // The fault offsets the layers: a formation's two parts have different volumes, and its
    // east part reaches higher at the fault than the west part (normal fault, west side down).
    const auto& w = model.solids[1].parts[0].soup;
    const auto& e = model.solids[1].parts[1].soup;
    double wmax = -1e9, emax = -1e9;
    for (const auto& p : w.points)
      if (p.x == 2000 + 0.5 * (p.z + 1000)) wmax = std::max(wmax, p.z);  // points on the fault
    for (const auto& p : e.points)
      if (p.x == 2000 + 0.5 * (p.z + 1000)) emax = std::max(emax, p.z);
    REQUIRE(wmax > -2000);
    REQUIRE(emax > wmax + 50);
    if (r == 24) check_tiling(model, 300);
  }
}

TEST_CASE("triangle counts: formula matches, target picks the nearest resolution", "[generate]") {
  for (const char* kind : {"dike", "basin", "faulted"})
    for (int r : {4, 7, 16, 33}) {
      INFO(kind << " " << r);
      auto model = hulk::make_model(kind, 3, r);
      REQUIRE(model.triangle_count() == hulk::generated_triangle_count(kind, 3, r));
    }
  for (const char* kind : {"dike", "basin", "faulted"}) {
    std::size_t target = 12'000'000;
    int r = hulk::resolution_for_triangles(kind, 5, target);
    auto dist = [&](int q) {
      auto n = hulk::generated_triangle_count(kind, 5, q);
      return n > target ? n - target : target - n;
    };
    REQUIRE(dist(r) <= dist(r - 1));
    REQUIRE(dist(r) <= dist(r + 1));
    REQUIRE(dist(r) < target / 100);
  }
  REQUIRE_THROWS_AS(hulk::make_basin(0, 10), hulk::InputError);
  REQUIRE_THROWS_AS(hulk::make_dike(2), hulk::InputError);
  REQUIRE_THROWS_AS(hulk::make_model("volcano", 3, 10), hulk::InputError);
}

TEST_CASE("write_model: manifest and STL round trip without loss", "[generate]") {
  namespace fs = std::filesystem;
  auto model = hulk::make_faulted(3, 10);
  for (auto format : {hulk::StlFormat::Binary, hulk::StlFormat::Ascii}) {
    fs::path dir = fs::path(HULK_BINARY_DIR) / "test_generate_out" /
                   (format == hulk::StlFormat::Binary ? "bin" : "ascii");
    fs::remove_all(dir);
    std::string manifest = hulk::write_model(model, dir.string(), format);
    REQUIRE(fs::path(manifest) == dir / "model.json");
    std::ifstream in(manifest);
    auto j = nlohmann::json::parse(in);
    REQUIRE(j["hulk_model"] == 1);
    REQUIRE(j["kind"] == "faulted");
    REQUIRE(j["background_material"] == 0);
    REQUIRE(j["box"].size() == 6);
    REQUIRE(j["box"][2].get<double>() == model.box.lo.z);
    REQUIRE(j["box"][3].get<double>() == model.box.hi.x);
    REQUIRE(j["solids"].size() == model.solids.size());
    for (std::size_t i = 0; i < model.solids.size(); ++i) {
      const auto& s = model.solids[i];
      const auto& js = j["solids"][i];
      REQUIRE(js["name"] == s.name);
      REQUIRE(js["material"] == s.material);
      REQUIRE(js["volume"].get<double>() == s.volume);  // full precision
      REQUIRE(js["files"].size() == s.parts.size());
      for (std::size_t p = 0; p < s.parts.size(); ++p) {
        std::string file = js["files"][p];
        REQUIRE(fs::path(file).filename() == file);  // relative to the manifest
        auto back = hulk::read_stl((dir / file).string());
        const auto& orig = s.parts[p].soup;
        REQUIRE(back.size() == orig.size());
        REQUIRE(back.points.size() == orig.points.size());
        for (std::size_t t = 0; t < orig.size(); ++t)
          for (int k = 0; k < 3; ++k) REQUIRE(back.corner(t, k) == orig.corner(t, k));
      }
    }
  }
}
