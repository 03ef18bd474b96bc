// Options shared by the commands that take a model (mesh, classify): the manifest or --solid
// list, material ids, background id, BSP splitter order.
#pragma once
#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <iostream>

#include "hulk/bsp/bsp.hpp"
#include "hulk/model/model.hpp"
#include "hulk/model/solid_spec.hpp"

namespace hulk::cli {

struct ModelArgs {
  std::vector<std::string> solids;
  std::vector<int> material_ids;
  std::vector<std::string> priority;
  std::optional<int> background;
  std::string bsp_order = to_string(BspOptions{}.order);
  bool no_repair = false;
  std::optional<double> weld_tol;
  std::size_t max_hole_edges = RepairOptions{}.max_hole_edges;

  void add_to(CLI::App& app) {
    app.add_option("--solid", solids,
                   "[NAME=]FILE[,FILE...]: one formation (several files may form it), in priority order")
        ->take_all()->allow_extra_args(false);
    app.add_option("--material-id", material_ids, "material id of each --solid, in order (default 1..n)")
        ->delimiter(',');
    app.add_option("--priority", priority,
                   "NAME,NAME,...: these solids first, in this order (the first containing solid wins); "
                   "the others follow in model order")
        ->delimiter(',');
    app.add_option("--background-material", background, "material of points in no solid (default " + std::to_string(ModelSpec{}.background_material) + ")");
    app.add_option("--bsp-order", bsp_order, "BSP splitter order: hybrid, random or input (the paper's)")
        ->check(CLI::IsMember({"hybrid", "random", "input"}))
        ->capture_default_str();
    app.add_flag("--no-repair", no_repair, "skip the repair pre-pass (solids must then be valid as given)");
    app.add_option("--weld-tol", weld_tol, "repair: also weld vertices closer than this distance (model units)");
    app.add_option("--max-hole-edges", max_hole_edges, "repair: close holes with at most this many edges")
        ->capture_default_str();
  }
  // Model options from these arguments.
  ModelOptions model_options(unsigned threads, bool surfaces) const {
    ModelOptions mo;
    mo.bsp.order = parse_bsp_order(bsp_order);
    mo.build_surfaces = surfaces;
    mo.threads = threads;
    mo.repair = !no_repair;
    mo.repair_options.weld_tol = weld_tol;
    mo.repair_options.max_hole_edges = max_hole_edges;
    return mo;
  }
  // What reading the model source decided (dropped parts, ...), on standard error.
  static void print_notes(const ModelSpec& spec) {
    for (const auto& n : spec.notes) std::cerr << spec.source << ": " << n << "\n";
  }
  // One line per solid the repair changed, on standard error.
  static void print_repairs(const Model& model) {
    for (const Solid& s : model.solids())
      if (s.repair && s.repair->changed()) std::cerr << "repaired " << s.repair->summary() << "\n";
  }
  ModelSpec spec(const std::string& manifest) const {
    return spec_from_command_line(manifest, solids, material_ids, background, priority);
  }
};

}  // namespace hulk::cli
