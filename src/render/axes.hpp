// A plot frame inside a canvas: a pixel rectangle, data ranges (linear or logarithmic y), ticks,
// labels and a legend box in its top-right corner.
#pragma once
#include <string>
#include <vector>

#include "canvas.hpp"

namespace hulk::render::detail {

struct LegendItem {
  std::string label;
  Rgb colour;
  bool dashed = false;
};

struct Axes {
  double x = 0, y = 0, w = 0, h = 0;  // plot area in pixels
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  bool log_y = false;
  bool integer_x = true;  // ticks only at whole numbers (cycles, levels)

  Point2 at(double X, double Y) const;
  // Frame, ticks, tick labels, axis labels and the title above.
  void draw(Canvas& cv, const std::string& title, const std::string& xlabel, const std::string& ylabel,
            double font) const;
  // Legend entries as filled swatches (not lines, so a curve is the only stroke of its colour).
  void legend(Canvas& cv, const std::vector<LegendItem>& items, double font) const;
};

// Range [lo, hi] of the values widened by a margin (and to a non-empty interval).
void padded_range(const std::vector<double>& values, double& lo, double& hi, bool include_zero);

}  // namespace hulk::render::detail
