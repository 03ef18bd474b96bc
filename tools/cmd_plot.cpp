// hulk-robust plot: the paper's figures for one run, from its mesh --report JSON.
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "hulk/common/error.hpp"
#include "plot_options.hpp"

namespace {

hulk::cli::Registrar reg("plot", 65, [](CLI::App& app) {
  app.description("Plot the quality figures of a run (mesh --report JSON) as PNG or SVG");
  struct Args {
    std::string report, output;
    hulk::cli::PlotArgs plot;
    bool json = false, quiet = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("report", a->report, "report JSON written by mesh --report")->required();
  app.add_option("-o,--output", a->output, "picture to write (.png or .svg)")->required();
  a->plot.add_to(app);
  app.add_flag("--json", a->json, "print what was drawn as JSON (panels, their pixel areas and curves)");
  app.add_flag("-q,--quiet", a->quiet, "print nothing");
  return [a]() {
    std::ifstream in(a->report);
    if (!in) throw hulk::InputError(a->report + ": cannot open");
    nlohmann::json report;
    try {
      report = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw hulk::InputError(a->report + ": not JSON: " + e.what());
    }
    hulk::render::PlotSet set;
    try {
      set = a->plot.render(report, a->output);
    } catch (const hulk::InputError& e) {
      throw hulk::InputError(a->report + ": " + e.what());
    }
    if (a->json) std::cout << hulk::cli::PlotArgs::json(set).dump(2) << "\n";
    else if (!a->quiet) std::cout << hulk::cli::PlotArgs::summary(set);
    return 0;
  };
});

}  // namespace
