#include "axes.hpp"

#include <algorithm>
#include <cmath>

namespace hulk::render::detail {

Point2 Axes::at(double X, double Y) const {
  const double fx = (X - x0) / (x1 - x0);
  const double fy = log_y ? (std::log10(Y) - std::log10(y0)) / (std::log10(y1) - std::log10(y0)) : (Y - y0) / (y1 - y0);
  return {x + fx * w, y + h - fy * h};
}

void Axes::draw(Canvas& cv, const std::string& title, const std::string& xlabel, const std::string& ylabel,
                double font) const {
  const Rgb black{0, 0, 0}, grid{225, 225, 225};
  std::vector<double> xt = nice_ticks(x0, x1, std::max(2, static_cast<int>(w / (5 * font))));
  if (integer_x) {
    std::erase_if(xt, [](double t) { return t != std::round(t); });
    if (xt.empty()) xt.push_back(std::ceil(x0));
  }
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1;
  for (double t : xt) {
    const double px = at(t, y0).x;
    cv.line(px, y, px, y + h, grid, 1);
    cv.line(px, y + h, px, y + h + 4, black, 1);
    cv.text(px, y + h + 6, tick_label(t, xstep), font, Align::Centre, VAlign::Top);
  }
  const std::vector<double> yt =
      log_y ? log_ticks(y0, y1) : nice_ticks(y0, y1, std::max(2, static_cast<int>(h / (3 * font))));
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double t : yt) {
    const double py = at(x0, t).y;
    cv.line(x, py, x + w, py, grid, 1);
    cv.line(x - 4, py, x, py, black, 1);
    cv.text(x - 6, py, log_y ? tick_label(t, t) : tick_label(t, ystep), font, Align::Right, VAlign::Middle);
  }
  cv.stroke_rect(x, y, w, h, black, 1);
  cv.text(x, y - 0.6 * font, title, font * 1.15);
  cv.text(x + w / 2, y + h + 2.2 * font, xlabel, font, Align::Centre, VAlign::Top);
  cv.text(x - 6.3 * font, y + h / 2, ylabel, font, Align::Centre, VAlign::Middle, true);
}

void Axes::legend(Canvas& cv, const std::vector<LegendItem>& items, double font) const {
  double tw = 0;
  for (const auto& i : items) tw = std::max(tw, cv.text_width(i.label, font));
  const double row = 1.4 * font, bw = tw + 3 * font, bh = row * items.size() + 0.6 * font;
  const double bx = x + w - bw - 6, by = y + 6;
  cv.fill_rect(bx, by, bw, bh, {255, 255, 255});
  double ly = by + 0.3 * font;
  for (const auto& i : items) {
    // Dashed entries get a split swatch so they read as dashed lines.
    if (i.dashed) {
      cv.fill_rect(bx + 0.4 * font, ly + 0.5 * font, 0.6 * font, 0.35 * font, i.colour);
      cv.fill_rect(bx + 1.3 * font, ly + 0.5 * font, 0.6 * font, 0.35 * font, i.colour);
    } else {
      cv.fill_rect(bx + 0.4 * font, ly + 0.45 * font, 1.5 * font, 0.45 * font, i.colour);
    }
    cv.text(bx + 2.4 * font, ly + 0.7 * font, i.label, font, Align::Left, VAlign::Middle);
    ly += row;
  }
}

void padded_range(const std::vector<double>& values, double& lo, double& hi, bool include_zero) {
  lo = include_zero ? 0 : INFINITY;
  hi = include_zero ? 0 : -INFINITY;
  for (double v : values)
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi - lo <= 0) {
    const double d = std::max(std::abs(hi) * 0.1, 1e-9);
    lo -= d;
    hi += d;
  }
  const double pad = 0.06 * (hi - lo);
  lo -= (include_zero && lo == 0) ? 0 : pad;
  hi += pad;
}

}  // namespace hulk::render::detail
