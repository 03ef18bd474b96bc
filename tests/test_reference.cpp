// Reference suite: every tests/reference/*.json names a model (generator kind or lattice-aligned
// slabs) and mesh options, and stores the digest of the expected mesh. The mesh is rebuilt via
// the library, digested in memory and through a VTU file, and checked against the stored digest.
//
// Results changed on purpose? Regenerate the stored digests (and review the git diff):
//   HULK_UPDATE_REFERENCE=1 ./tests/test_reference      (from the build directory)
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "hulk/compare/digest.hpp"
#include "hulk/generate/model_of.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/vtu.hpp"
#include "hulk/mesh/mesh_options.hpp"
#include "hulk/mesh/mesher.hpp"
#include "hulk/model/model.hpp"
#include "slab_model.hpp"

using namespace hulk;
namespace fs = std::filesystem;
using nlohmann::json;

using test::slabs;

namespace {

Box3 box_of(const json& a) { return Box3{{a[0], a[1], a[2]}, {a[3], a[4], a[5]}}; }

Model build_model(const json& spec) {
  const std::string kind = spec.at("kind");
  if (kind == "slabs") return slabs(box_of(spec.at("box")), spec.at("cuts").get<std::vector<double>>());
  return model_of(make_model(kind, spec.value("layers", 1), spec.at("resolution").get<int>()));
}

// The manifest "options" path of `hulk-robust mesh`: the same parser, the same defaults.
HexMesh build_mesh(const Model& model, const json& o, const std::string& source) {
  MeshOptions opt = mesh_options_from_json(o, source);
  opt.threads = 2;
  MeshResult r = run_mesher(model, opt);
  return make_hexmesh(std::move(r.forest), r.material, model, opt);
}

std::vector<fs::path> reference_files() {
  std::vector<fs::path> v;
  for (auto& e : fs::directory_iterator(fs::path(HULK_SOURCE_DIR) / "tests" / "reference"))
    if (e.path().extension() == ".json") v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

TEST_CASE("reference suite: meshes match their stored digests") {
  const char* env = std::getenv("HULK_UPDATE_REFERENCE");
  const bool update = env && std::string(env) == "1";
  const auto files = reference_files();
  REQUIRE(files.size() >= 4);
  std::vector<std::string> hashes;
  for (const fs::path& file : files) {
    INFO(file.filename().string());
    {
      json ref;
      {
        std::ifstream in(file);
        ref = json::parse(in);
      }
      const Model model = build_model(ref.at("model"));
      const HexMesh mesh = build_mesh(model, ref.at("mesh"), file.string());
      const json digest = mesh_digest(mesh);
      // The same digest through a file, as a user would compute it from another program's output.
      const fs::path vtu = fs::path(HULK_BINARY_DIR) / ("reference_" + file.stem().string() + ".vtu");
      io::write_vtu(vtu.string(), mesh);
      CHECK(file_digest(vtu.string()) == digest);
      CHECK(digest["key"] == "lattice");
      CHECK(std::find(hashes.begin(), hashes.end(), digest["hash"]) == hashes.end());
      hashes.push_back(digest["hash"]);
      if (update) {
        ref["digest"] = digest;
        std::ofstream(file) << ref.dump(2) << "\n";
        WARN("updated " << file.string());
      } else {
        REQUIRE(ref.contains("digest"));
        const auto diffs = digest_differences(ref["digest"], digest);
        for (const auto& d : diffs) UNSCOPED_INFO(d);
        CHECK(diffs.empty());
      }
      // Slabs: an independent oracle for centres exactly on interfaces (closed solids, first
      // in order wins, so a centre on a cut belongs to the slab below).
      if (ref["model"]["kind"] == "slabs") {
        const auto cuts = ref["model"]["cuts"].get<std::vector<double>>();
        std::size_t on_cut = 0, wrong = 0;
        for (std::size_t c = 0; c < mesh.num_cells(); ++c) {
          const double z = mesh.cell_centre(c).z;
          int want = 1;
          while (want <= int(cuts.size()) && z > cuts[want - 1]) ++want;
          for (double k : cuts) on_cut += z == k;
          wrong += mesh.material()[c] != want;
        }
        CHECK(on_cut > 0);
        CHECK(wrong == 0);
      }
    }
  }
}
