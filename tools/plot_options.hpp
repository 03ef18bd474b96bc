// Plot options shared by `plot` and `mesh --plot`, and the printed summary of what was drawn.
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include <nlohmann/json.hpp>

#include "hulk/render/plot.hpp"

namespace hulk::cli {

struct PlotArgs {
  std::string size, format;
  bool each = false;

  void add_to(CLI::App& app, const std::string& prefix = "") {
    const render::PlotOptions defaults;
    app.add_option("--" + prefix + "size", size,
                   "image size WxH in pixels (default " + render::size_text(defaults.image) + ", or " +
                       render::size_text(defaults.each_image) + " for each file of --" + prefix + "each)");
    app.add_option("--" + prefix + "format", format, "png or svg (default: from the extension)")
        ->check(CLI::IsMember({"png", "svg"}));
    app.add_flag("--" + prefix + "each", each, "one file per plot: OUT-cells.png, OUT-levels.png, OUT-volume.png, ...");
  }
  render::PlotSet render(const nlohmann::json& report, const std::string& path) const {
    render::PlotOptions po;
    po.one_file_per_plot = each;
    if (each) po.image = po.each_image;
    if (!size.empty()) render::parse_size(size, po.image);
    po.image.format = render::resolve_format(path, format);
    return render::render_plots(report, po, path);
  }
  static nlohmann::json json(const render::PlotSet& set) {
    nlohmann::json j = {{"files", set.files}, {"notes", set.notes}, {"panels", nlohmann::json::array()}};
    for (const auto& p : set.panels) {
      nlohmann::json curves = nlohmann::json::array();
      for (const auto& c : p.curves)
        curves.push_back({{"label", c.label}, {"colour", c.colour.hex()}, {"dashed", c.dashed}, {"points", c.points}});
      j["panels"].push_back({{"name", p.name}, {"title", p.title}, {"file", p.file}, {"plot_pixels", p.pixels},
                             {"curves", curves}});
    }
    return j;
  }
  static std::string summary(const render::PlotSet& set) {
    std::string out;
    for (const auto& p : set.panels) {
      out += p.name + ": " + p.title + " (" + p.file + ")";
      if (!p.curves.empty()) out += ", " + std::to_string(p.curves.size()) + " curve(s)";
      out += "\n";
    }
    out += "uniform refinement = the cycle-0 mesh with every cell split into 8 each cycle (cells(0) x 8^cycle)\n";
    for (const auto& n : set.notes) out += "note: " + n + "\n";
    for (const auto& f : set.files) out += "wrote " + f + "\n";
    return out;
  }
};

}  // namespace hulk::cli
