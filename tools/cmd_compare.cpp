// hulk-robust compare A B: cell-by-cell comparison of two meshes (or of a mesh and a digest);
// hulk-robust digest MESH: the canonical digest of a mesh file.
#include <iostream>

#include "commands.hpp"
#include "hulk/compare/compare.hpp"
#include "hulk/compare/digest.hpp"
#include "hulk/common/atomic_file.hpp"
#include "hulk/common/error.hpp"
#include "hulk/common/read_file.hpp"

namespace {

bool is_json(const std::string& p) {
  return p.size() > 5 && p.compare(p.size() - 5, 5, ".json") == 0;
}

nlohmann::json load_digest(const std::string& path) {
  const std::string text = hulk::read_regular_file(path, "digest file", std::size_t(64) << 20);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw hulk::InputError(path + ": not a JSON file: " + e.what());
  }
  // A reference file of tests/reference holds its digest under "digest".
  if (j.is_object() && j.contains("digest") && j["digest"].is_object()) j = j["digest"];
  if (!j.is_object() || !j.contains("hulk_digest")) throw hulk::InputError(path + ": not a hulk-robust digest");
  return j;
}

struct CompareArgs {
  std::string a, b, material, material_a, material_b;
  bool json = false, exact = false;
  double tolerance = hulk::CompareOptions{}.tolerance;
  std::size_t examples = hulk::CompareOptions{}.examples;
};

int run_compare(const CompareArgs& o) {
  const std::string ma = o.material_a.empty() ? o.material : o.material_a;
  const std::string mb = o.material_b.empty() ? o.material : o.material_b;
  if (is_json(o.a) || is_json(o.b)) {
    const nlohmann::json da = is_json(o.a) ? load_digest(o.a) : hulk::file_digest(o.a, ma);
    const nlohmann::json db = is_json(o.b) ? load_digest(o.b) : hulk::file_digest(o.b, mb);
    std::vector<std::string> diffs;
    try {
      diffs = hulk::digest_differences(da, db);
    } catch (const nlohmann::json::exception& e) {  // a digest with missing or mistyped fields
      throw hulk::InputError((is_json(o.a) ? o.a : o.b) + ": malformed digest: " + e.what());
    }
    if (o.json) {
      std::cout << nlohmann::json{{"identical", diffs.empty()}, {"mode", "digest"}, {"differences", diffs},
                                  {"a", da}, {"b", db}}.dump(2) << "\n";
    } else {
      std::cout << "digest comparison: " << (diffs.empty() ? "IDENTICAL" : "DIFFERENT") << "\n";
      for (const auto& d : diffs) std::cout << "  " << d << "\n";
    }
    return diffs.empty() ? 0 : 1;
  }
  const hulk::CellBoxes a = hulk::read_cell_boxes(o.a, ma);
  const hulk::CellBoxes b = hulk::read_cell_boxes(o.b, mb);
  hulk::CompareOptions co;
  co.tolerance = o.tolerance;
  co.exact = o.exact;
  co.examples = o.examples;
  const hulk::CompareResult r = hulk::compare_cells(a, b, co);
  if (o.json) std::cout << hulk::to_json(r, a, b).dump(2) << "\n";
  else std::cout << hulk::format_compare(r, a, b);
  return r.identical ? 0 : 1;
}

hulk::cli::Registrar reg_compare("compare", 60, [](CLI::App& app) {
  app.description(
      "Compare two hexahedral meshes cell by cell (VTU or legacy VTK, from any program), or a mesh "
      "and a digest (.json). Exit 0 identical, 1 different, 2 unreadable");
  auto a = std::make_shared<CompareArgs>();
  app.add_option("a", a->a, "first mesh (.vtu, .vtk) or digest (.json)")->required();
  app.add_option("b", a->b, "second mesh (.vtu, .vtk) or digest (.json)")->required();
  app.add_flag("--json", a->json, "machine-readable report on stdout");
  app.add_option("--material-array", a->material,
                 "cell array holding the material (default MaterialIDs, then material, gmsh:physical, "
                 "CellEntityIds, ...)");
  app.add_option("--material-array-a", a->material_a, "material array of A only");
  app.add_option("--material-array-b", a->material_b, "material array of B only");
  app.add_option("--tolerance", a->tolerance,
                 "lattice rounding tolerance in units of the smallest cell")
      ->check(CLI::Range(0.0, 0.45))
      ->capture_default_str();
  app.add_flag("--exact", a->exact, "match corners as exact doubles (no lattice recovery)");
  app.add_option("--examples", a->examples, "differences listed one by one")->capture_default_str();
  return [a]() { return run_compare(*a); };
});

struct DigestArgs {
  std::vector<std::string> inputs;
  std::string output, material;
};

hulk::cli::Registrar reg_digest("digest", 61, [](CLI::App& app) {
  app.description("Canonical digest of a mesh file (cell count, per-material cells and volume, hash of "
                  "the sorted cell list), the same for any node numbering and cell order");
  auto a = std::make_shared<DigestArgs>();
  app.add_option("mesh", a->inputs, "mesh files (.vtu, .vtk)")->required();
  app.add_option("-o,--output", a->output, "write the digest JSON here (one mesh) instead of stdout");
  app.add_option("--material-array", a->material, "cell array holding the material");
  return [a]() {
    if (!a->output.empty() && a->inputs.size() != 1)
      throw hulk::InputError("--output takes one mesh");
    for (const auto& in : a->inputs) {
      nlohmann::json d = hulk::file_digest(in, a->material);
      if (a->output.empty()) {
        if (a->inputs.size() > 1) d["file"] = in;
        std::cout << d.dump(2) << "\n";
      } else {
        hulk::write_file_atomically(a->output, d.dump(2) + "\n");
      }
    }
    return 0;
  };
});

}  // namespace
