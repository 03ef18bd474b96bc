// The RINGMesh models in ../shared/realdata (not part of the project; skipped when absent): every
// region assembled from the .ml holds exactly the triangles, with the same orientation, of the
// STL an independent converter made of it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <set>

#include "hulk/check/check.hpp"
#include "hulk/surface_io/gocad.hpp"

using namespace hulk;
namespace fs = std::filesystem;

namespace {

fs::path realdata() { return fs::path(HULK_SOURCE_DIR) / ".." / "shared" / "realdata"; }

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

}  // namespace

TEST_CASE("RINGMesh A1, A2, A4: .ml regions are the converter's STLs", "[gocad][realdata]") {
  if (!fs::is_directory(realdata())) {
    WARN("skipped: " << realdata().string() << " not present");
    return;
  }
  struct Expect {
    const char* dir;
    const char* ml;
    std::size_t regions, dropping;  // regions, and how many drop internal parts
  };
  for (const Expect& e : {Expect{"ring_A1", "modelA1.ml", 4, 0}, Expect{"ring_A2", "modelA2.ml", 12, 0},
                          Expect{"ring_A4", "modelA4.ml", 8, 4}}) {
    INFO(e.dir);
    const fs::path dir = realdata() / e.dir;
    GocadModel m = read_gocad_model((dir / e.ml).string());
    REQUIRE(m.regions.size() == e.regions);
    std::size_t dropping = 0;
    for (const GocadRegion& r : m.regions) {
      INFO(r.name);
      dropping += !r.dropped_parts.empty();
      const fs::path stl = dir / ("region_" + std::to_string(r.id) + "_" + r.name + ".stl");
      REQUIRE(fs::exists(stl));
      CHECK(triangles_of(r.soup) == triangles_of(read_stl(stl.string())));
      CHECK(check_solid(r.soup).valid());
    }
    CHECK(dropping == e.dropping);
  }
}
