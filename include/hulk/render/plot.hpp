// The paper's figures for one meshing run, drawn from its report JSON (mesh --report): cells per
// cycle against uniform refinement from the same start, the refinement-level histogram per
// cycle, volume deviation per formation per cycle, interface distance per cycle, and any
// per-formation misassigned-volume figures the report holds. Fields a report lacks are left
// out (with a note), so reports of older or newer versions still plot.
#pragma once
#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hulk/render/image.hpp"

namespace hulk::render {

struct PlotOptions {
  ImageOptions image{1600, 1200, ImageFormat::Png};
  bool one_file_per_plot = false;  // OUT-cells.png, OUT-levels.png, ... instead of one grid
  ImageOptions each_image{800, 600, ImageFormat::Png};  // the default size of each of those files
};

struct PlotCurve {
  std::string label;
  Rgb colour;
  bool dashed = false;
  std::vector<std::array<double, 2>> points;  // data (x, y)
};

struct PlotPanel {
  std::string name;   // cells, levels, volume, distance, or the misassigned field's name
  std::string title;
  std::string file;   // where it was written
  std::array<double, 4> pixels{};  // plot area x, y, width, height in its image
  std::vector<PlotCurve> curves;   // the lines drawn (bars of the histogram are not curves)
};

struct PlotSet {
  std::vector<PlotPanel> panels;
  std::vector<std::string> notes;  // figures left out and why
  std::vector<std::string> files;
};

// Throws InputError when the report has no cycles to plot.
PlotSet render_plots(const nlohmann::json& report, const PlotOptions& opts, const std::string& path);

// The uniform-refinement reference of Fig. 20: the cycle-0 mesh with every cell split into 8 at
// each further cycle, so cycle k has cells(0) * 8^k cells.
std::vector<double> uniform_refinement_cells(const nlohmann::json& report);

}  // namespace hulk::render
