// hulk-robust repair: the STL repair pre-pass on one solid (one or more files), written out.
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "hulk/common/error.hpp"
#include "hulk/surface_io/surface_io.hpp"
#include "hulk/repair/repair.hpp"

namespace {

hulk::cli::Registrar reg("repair", 15, [](CLI::App& app) {
  app.description(
      "Repair one solid (weld, drop degenerate/duplicate triangles, orient outward, close small "
      "holes), re-check it and write it; nothing is written when the result is still invalid");
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto output = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto ascii = std::make_shared<bool>(false);
  auto weld_tol = std::make_shared<double>(0);
  auto max_hole = std::make_shared<std::size_t>(hulk::RepairOptions{}.max_hole_edges);
  auto name = std::make_shared<std::string>();
  auto sliver = std::make_shared<double>(0);
  app.add_option("inputs", *inputs, "STL files of one solid (welded together)")->required();
  app.add_option("-o,--output", *output, "repaired STL to write")->required();
  app.add_flag("--json", *json, "print the report as JSON");
  app.add_flag("--ascii", *ascii, "write ASCII STL (default binary, float32)");
  auto* tol_opt = app.add_option("--weld-tol", *weld_tol,
                                 "also weld vertices within this absolute distance (model units)");
  app.add_option("--max-hole-edges", *max_hole, "close holes with at most this many edges")
      ->capture_default_str();
  app.add_option("--sliver-ratio", *sliver,
                 "collapse needle edges shorter than this times their triangle's longest edge "
                 "(moves vertices; default off)");
  app.add_option("--name", *name, "solid name (default: the first file's name)");
  return [=]() {
    hulk::TriangleSoup solid = hulk::read_solid(*name, *inputs);
    hulk::RepairOptions opt;
    if (tol_opt->count()) opt.weld_tol = *weld_tol;
    opt.max_hole_edges = *max_hole;
    opt.sliver_ratio = *sliver;
    hulk::RepairReport report;
    try {
      report = hulk::repair_solid(solid, opt);
    } catch (const hulk::RepairError& e) {
      if (*json) {
        auto j = hulk::to_json(e.report);
        j["error"] = e.what();
        std::cout << j.dump(2) << "\n";
      } else {
        std::cout << e.report.to_text();
      }
      std::cerr << "hulk-robust: error: " << e.what() << "\nhulk-robust: nothing written\n";
      return 1;
    } catch (const hulk::ModelError& e) {
      if (*json) std::cout << nlohmann::json{{"name", solid.name}, {"ok", false}, {"error", e.what()}}.dump(2) << "\n";
      std::cerr << "hulk-robust: error: " << e.what() << "\nhulk-robust: nothing written\n";
      return 1;
    }
    // Binary STL stores float32: coordinates that are not floats (ASCII input, tolerance welds
    // onto such points) would be rounded and could reopen the solid, so they go out as ASCII.
    auto format = *ascii ? hulk::StlFormat::Ascii : hulk::StlFormat::Binary;
    bool forced_ascii = false;
    if (format == hulk::StlFormat::Binary && !report.float_exact) {
      format = hulk::StlFormat::Ascii;
      forced_ascii = true;
    }
    hulk::write_stl(*output, solid, format);
    if (*json) {
      auto j = hulk::to_json(report);
      j["output"] = *output;
      j["format"] = format == hulk::StlFormat::Ascii ? "ascii" : "binary";
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << report.to_text();
      std::cout << "wrote " << *output << " (" << (format == hulk::StlFormat::Ascii ? "ASCII" : "binary")
                << (forced_ascii ? ", since some coordinates are not float32-exact" : "") << ")\n";
    }
    return 0;
  };
});

}  // namespace
