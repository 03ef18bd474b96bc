// hulk-robust check: validate solids and the set of solids. Exit 0 when all are valid and none
// overlap, 1 on defects, 2 when a file or manifest cannot be read (the others are still checked).
#include <chrono>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "hulk/check/check.hpp"
#include "hulk/common/error.hpp"
#include "hulk/model/solid_spec.hpp"
#include "hulk/surface_io/surface_io.hpp"

namespace {

struct CheckArgs {
  std::vector<std::string> inputs;  // STL files (one solid each) or model.json manifests
  std::vector<std::string> solids;  // --solid NAME=FILE[,FILE...]
  bool json = false;
  bool no_self_intersections = false;
  std::size_t examples = hulk::CheckOptions{}.examples;
};

struct ReadError {
  std::string solid;
  std::vector<std::string> files;
  std::string message;
};

int run_check(const CheckArgs& args) {
  std::vector<hulk::SolidSpec> specs;
  std::vector<ReadError> errors;
  std::vector<std::string> notes;
  for (const std::string& in : args.inputs) {
    if (hulk::is_model_source(in)) {
      try {
        hulk::ModelSpec m = hulk::load_model_source(in);
        for (auto& s : m.solids) specs.push_back(s);
        for (auto& n : m.notes) notes.push_back(in + ": " + n);
      } catch (const hulk::InputError& e) {
        errors.push_back({"", {in}, e.what()});
      }
    } else {
      hulk::SolidSpec s;
      s.files = {in};
      s.name = std::filesystem::path(in).stem().string();
      specs.push_back(s);
    }
  }
  for (const std::string& text : args.solids) {
    try {
      specs.push_back(hulk::parse_solid_option(text));
    } catch (const hulk::InputError& e) {
      errors.push_back({"", {}, e.what()});
    }
  }
  if (specs.empty() && errors.empty()) throw hulk::InputError("check: no input files given");

  hulk::CheckOptions opt;
  opt.examples = args.examples;
  opt.self_intersections = !args.no_self_intersections;
  std::vector<hulk::TriangleSoup> soups;
  std::vector<hulk::SolidCheck> checks;
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& spec : specs) {
    try {
      soups.push_back(hulk::read_solid(spec));
    } catch (const hulk::InputError& e) {
      errors.push_back({spec.name, spec.files, e.what()});
      continue;
    }
    checks.push_back(hulk::check_solid(soups.back(), opt));
  }
  hulk::OverlapReport overlaps = hulk::check_overlaps(soups, checks, opt);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  bool all_valid = true;
  for (auto& c : checks) all_valid = all_valid && c.valid();
  all_valid = all_valid && overlaps.overlaps.empty();
  const int code = !errors.empty() ? 2 : all_valid ? 0 : 1;

  for (const auto& e : errors) std::cerr << "hulk-robust: error: " << e.message << "\n";
  if (args.json) {
    nlohmann::json j;
    j["solids"] = nlohmann::json::array();
    for (auto& c : checks) j["solids"].push_back(hulk::to_json(c));
    nlohmann::json o = hulk::to_json(overlaps, checks);
    j["overlaps"] = o["overlaps"];
    j["overlap_pairs_checked"] = o["pairs_checked"];
    j["overlap_skipped"] = o["skipped"];
    j["notes"] = notes;
    j["errors"] = nlohmann::json::array();
    for (auto& e : errors) j["errors"].push_back({{"solid", e.solid}, {"files", e.files}, {"message", e.message}});
    j["valid"] = all_valid && errors.empty();
    j["exit_code"] = code;
    j["seconds"] = seconds;
    std::cout << j.dump(2) << "\n";
  } else {
    for (const auto& n : notes) std::cout << "note: " << n << "\n";
    if (!notes.empty()) std::cout << "\n";
    for (auto& c : checks) std::cout << hulk::to_text(c) << "\n";
    if (checks.size() > 1 || !overlaps.skipped.empty()) std::cout << hulk::to_text(overlaps, checks);
    for (const auto& e : errors) std::cout << "unreadable: " << e.message << "\n";
    std::cout << (code == 0 ? "result: all solids valid, no overlaps"
                  : code == 1 ? "result: DEFECTS FOUND"
                              : "result: some input could not be read")
              << " (" << checks.size() << " solid(s) checked in " << seconds << " s)\n";
  }
  return code;
}

hulk::cli::Registrar reg("check", 10, [](CLI::App& app) {
  app.description(
      "Validate solids: welding, degenerate/duplicate triangles, holes, non-manifold edges and "
      "vertices, orientation, volume sign, self-intersections, shells; and overlaps between solids");
  auto args = std::make_shared<CheckArgs>();
  app.add_option("files", args->inputs, "surface files (.stl .off .obj .ply .ts: one solid each, named by file stem) or models "
                 "(model.json, GOCAD .ml, a directory of surface files)");
  app.add_option("--solid", args->solids, "NAME=FILE[,FILE...]: several files forming one solid")
      ->allow_extra_args(false);
  app.add_flag("--json", args->json, "machine-readable report on stdout");
  app.add_option("--examples", args->examples, "offending triangle indices shown per defect kind")
      ->capture_default_str();
  app.add_flag("--no-self-intersections", args->no_self_intersections,
               "skip the self-intersection test (the solid is then not reported valid)");
  return [args] { return run_check(*args); };
});

}  // namespace
