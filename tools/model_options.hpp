// Options shared by the commands that take a model (mesh, classify): the manifest or --solid
// list, material ids, background id, BSP splitter order.
#pragma once
#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hulk/bsp.hpp"
#include "hulk/solid_spec.hpp"

namespace hulk::cli {

struct ModelArgs {
  std::vector<std::string> solids;
  std::vector<int> material_ids;
  std::optional<int> background;
  std::string bsp_order = "hybrid";

  void add_to(CLI::App& app) {
    app.add_option("--solid", solids,
                   "[NAME=]FILE[,FILE...]: one formation (several files may form it), in priority order")
        ->take_all()->allow_extra_args(false);
    app.add_option("--material-id", material_ids, "material id of each --solid, in order (default 1..n)")
        ->delimiter(',');
    app.add_option("--background-material", background, "material of points in no solid (default 0)");
    app.add_option("--bsp-order", bsp_order, "BSP splitter order: hybrid, random or input (the paper's)")
        ->check(CLI::IsMember({"hybrid", "random", "input"}));
  }
  ModelSpec spec(const std::string& manifest) const {
    return spec_from_command_line(manifest, solids, material_ids, background);
  }
};

}  // namespace hulk::cli
