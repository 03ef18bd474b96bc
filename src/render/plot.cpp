#include "hulk/render/plot.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "axes.hpp"
#include "hulk/common/error.hpp"

namespace hulk::render {

using namespace detail;
using nlohmann::json;

namespace {

double number(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return NAN;
  return j[key].get<double>();
}

// Per-cycle figures of a report, read tolerantly: a field missing in a cycle is NaN there.
struct ReportData {
  std::vector<double> cycle, cells, mean_distance, max_distance;
  std::vector<std::vector<double>> per_level;              // [cycle][level]
  std::map<int, std::string> names;                         // every material seen
  std::map<std::string, std::map<int, std::vector<double>>> per_material;  // field -> material -> per cycle
  double eps = NAN;
};

// Fields of a report's per-material entries that are plotted as one curve per formation.
bool per_material_field(const std::string& key) {
  return key == "deviation_percent" || key.find("misassigned") != std::string::npos;
}

ReportData read_report(const json& report) {
  if (!report.is_object() || !report.contains("cycles") || !report["cycles"].is_array() || report["cycles"].empty())
    throw InputError("report has no \"cycles\" to plot (expected the JSON of mesh --report)");
  ReportData d;
  d.eps = number(report, "eps");
  const json& cycles = report["cycles"];
  for (std::size_t k = 0; k < cycles.size(); ++k) {
    const json& c = cycles[k];
    const double id = number(c, "cycle");
    d.cycle.push_back(std::isfinite(id) ? id : static_cast<double>(k));
    d.cells.push_back(number(c, "cells"));
    d.mean_distance.push_back(number(c, "mean_interface_distance"));
    d.max_distance.push_back(number(c, "max_interface_distance"));
    std::vector<double> levels;
    if (c.contains("cells_per_level") && c["cells_per_level"].is_array())
      for (const json& v : c["cells_per_level"]) levels.push_back(v.is_number() ? v.get<double>() : NAN);
    d.per_level.push_back(levels);
    if (!c.contains("materials") || !c["materials"].is_array()) continue;
    for (const json& m : c["materials"]) {
      if (!m.is_object() || !m.contains("material") || !m["material"].is_number_integer()) continue;
      const int id = m["material"].get<int>();
      d.names.emplace(id, m.contains("name") && m["name"].is_string() ? m["name"].get<std::string>() : "");
      for (const auto& [key, v] : m.items()) {
        if (!per_material_field(key) || !(v.is_number() || v.is_null())) continue;
        auto& series = d.per_material[key][id];
        series.resize(cycles.size(), NAN);
        series[k] = v.is_number() ? v.get<double>() : NAN;
      }
    }
  }
  return d;
}

bool any_finite(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// Consecutive finite points of a series as a curve (gaps drop points, never invent them).
PlotCurve curve(std::string label, Rgb colour, const std::vector<double>& x, const std::vector<double>& y,
                bool dashed = false) {
  PlotCurve c{std::move(label), colour, dashed, {}};
  for (std::size_t k = 0; k < x.size() && k < y.size(); ++k)
    if (std::isfinite(y[k])) c.points.push_back({x[k], y[k]});
  return c;
}

void draw_curves(Canvas& cv, const Axes& ax, const std::vector<PlotCurve>& curves) {
  cv.clip(ax.x, ax.y, ax.w, ax.h);
  for (const PlotCurve& c : curves) {
    std::vector<Point2> px;
    for (const auto& p : c.points) px.push_back(ax.at(p[0], p[1]));
    cv.polyline(px, c.colour, 2, c.dashed);
    for (const Point2& p : px) cv.marker(p.x, p.y, c.colour, 3);
  }
  cv.unclip();
}

std::vector<LegendItem> legend_of(const std::vector<PlotCurve>& curves) {
  std::vector<LegendItem> items;
  for (const PlotCurve& c : curves) items.push_back({c.label, c.colour, c.dashed});
  return items;
}

// One panel drawn into the rectangle (x, y, w, h) of a canvas.
using PanelFn = std::function<void(Canvas&, Axes&, double font, PlotPanel&)>;

struct PanelDef {
  std::string name, title;
  PanelFn draw;
};

Axes axes_in(double x, double y, double w, double h, double font, double x0, double x1) {
  Axes ax;
  ax.x = x + 7.5 * font;
  ax.y = y + 2.6 * font;
  ax.w = w - 7.5 * font - 1.5 * font;
  ax.h = h - 2.6 * font - 4.2 * font;
  ax.x0 = x0;
  ax.x1 = x1;
  return ax;
}

std::string figure_name(const std::string& field) {
  if (field == "deviation_percent") return "volume";
  return field;
}

std::vector<PanelDef> panels_for(const ReportData& d, std::vector<std::string>& notes) {
  std::vector<PanelDef> panels;
  const std::map<int, Rgb> colours = material_colours(d.names);
  if (any_finite(d.cells)) {
    panels.push_back({"cells", "cells per cycle: adaptive vs uniform refinement", [&d](Canvas& cv, Axes& ax, double font, PlotPanel& p) {
      std::vector<double> uniform(d.cells.size(), NAN);
      for (std::size_t k = 0; k < uniform.size(); ++k) uniform[k] = d.cells[0] * std::pow(8.0, d.cycle[k] - d.cycle[0]);
      p.curves.push_back(curve("adaptive (this run)", {0, 0, 0}, d.cycle, d.cells));
      p.curves.push_back(curve("uniform: cycle-0 cells x 8^cycle", {127, 127, 127}, d.cycle, uniform, true));
      std::vector<double> all = d.cells;
      all.insert(all.end(), uniform.begin(), uniform.end());
      double lo = INFINITY, hi = 0;
      for (double v : all)
        if (std::isfinite(v) && v > 0) lo = std::min(lo, v), hi = std::max(hi, v);
      ax.log_y = true;
      ax.y0 = std::pow(10.0, std::floor(std::log10(lo)));
      ax.y1 = std::pow(10.0, std::ceil(std::log10(hi)));
      if (ax.y1 <= ax.y0) ax.y1 = ax.y0 * 10;
      ax.draw(cv, p.title, "cycle", "cells (log scale)", font);
      draw_curves(cv, ax, p.curves);
      ax.legend(cv, legend_of(p.curves), font);
    }});
  } else {
    notes.push_back("cells per cycle: the report has no \"cells\"");
  }
  std::size_t levels = 0;
  for (const auto& l : d.per_level) levels = std::max(levels, l.size());
  if (levels) {
    panels.push_back({"levels", "cells per refinement level, per cycle", [&d, levels](Canvas& cv, Axes& ax, double font, PlotPanel& p) {
      ax.x0 = -0.5;
      ax.x1 = static_cast<double>(levels) - 0.5;
      ax.y0 = 0;
      std::vector<double> all;
      for (const auto& l : d.per_level) all.insert(all.end(), l.begin(), l.end());
      padded_range(all, ax.y0, ax.y1, true);
      ax.draw(cv, p.title, "refinement level", "cells", font);
      const std::size_t n = d.per_level.size();
      const double slot = 0.8 / static_cast<double>(n);
      std::vector<LegendItem> items;
      for (std::size_t k = 0; k < n; ++k) {
        const double t = n > 1 ? static_cast<double>(k) / static_cast<double>(n - 1) : 1.0;
        const Rgb c{static_cast<std::uint8_t>(198 - t * 190), static_cast<std::uint8_t>(219 - t * 171),
                    static_cast<std::uint8_t>(239 - t * 132)};
        for (std::size_t l = 0; l < d.per_level[k].size(); ++l) {
          const double v = d.per_level[k][l];
          if (!std::isfinite(v) || v <= 0) continue;
          const double left = static_cast<double>(l) - 0.4 + slot * static_cast<double>(k);
          const Point2 a = ax.at(left, v), b = ax.at(left + slot, 0);
          cv.fill_rect(a.x, a.y, std::max(1.0, b.x - a.x - 1), b.y - a.y, c);
        }
        items.push_back({"cycle " + tick_label(d.cycle[k], 1), c, false});
      }
      ax.legend(cv, items, font);
    }});
  } else {
    notes.push_back("level histogram: the report has no \"cells_per_level\"");
  }
  for (const auto& [field, by_material] : d.per_material) {
    std::vector<std::pair<int, const std::vector<double>*>> shown;
    for (const auto& [id, series] : by_material)
      if (any_finite(series)) shown.push_back({id, &series});
      else notes.push_back(field + ": material " + std::to_string(id) + " '" + d.names.at(id) + "' has no values (no exact volume)");
    if (shown.empty()) continue;
    const std::string title = field == "deviation_percent" ? "volume deviation per formation (meshed vs exact, %)"
                                                           : field + " per formation";
    panels.push_back({figure_name(field), title, [&d, shown, colours, field](Canvas& cv, Axes& ax, double font, PlotPanel& p) {
      std::vector<double> all;
      for (const auto& [id, series] : shown) {
        p.curves.push_back(curve(std::to_string(id) + " " + d.names.at(id), colours.at(id), d.cycle, *series));
        all.insert(all.end(), series->begin(), series->end());
      }
      padded_range(all, ax.y0, ax.y1, true);
      ax.draw(cv, p.title, "cycle", field == "deviation_percent" ? "deviation (%)" : field, font);
      if (ax.y0 < 0 && ax.y1 > 0) cv.line(ax.x, ax.at(ax.x0, 0).y, ax.x + ax.w, ax.at(ax.x0, 0).y, {90, 90, 90}, 1);
      draw_curves(cv, ax, p.curves);
      ax.legend(cv, legend_of(p.curves), font);
    }});
  }
  if (!d.per_material.count("deviation_percent")) notes.push_back("volume deviation: the report has no \"deviation_percent\"");
  if (any_finite(d.mean_distance)) {
    panels.push_back({"distance", "interface cells: distance of their centres to the surface", [&d](Canvas& cv, Axes& ax, double font, PlotPanel& p) {
      p.curves.push_back(curve("mean", {0, 0, 0}, d.cycle, d.mean_distance));
      if (any_finite(d.max_distance)) p.curves.push_back(curve("max", {0, 0, 0}, d.cycle, d.max_distance, true));
      std::vector<double> all = d.mean_distance;
      all.insert(all.end(), d.max_distance.begin(), d.max_distance.end());
      if (std::isfinite(d.eps)) all.push_back(d.eps);
      padded_range(all, ax.y0, ax.y1, true);
      ax.draw(cv, p.title, "cycle", "distance (model units)", font);
      std::vector<LegendItem> items = legend_of(p.curves);
      if (std::isfinite(d.eps)) {
        const Rgb red{200, 60, 60};
        const double y = ax.at(ax.x0, d.eps).y;
        cv.line(ax.x, y, ax.x + ax.w, y, red, 1, true);
        items.push_back({"eps = " + tick_label(d.eps, d.eps / 100), red, true});
      }
      draw_curves(cv, ax, p.curves);
      ax.legend(cv, items, font);
    }});
  } else {
    notes.push_back("interface distance: the report has no \"mean_interface_distance\"");
  }
  return panels;
}

std::string with_suffix(const std::string& path, const std::string& name) {
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path + "-" + name;
  return path.substr(0, dot) + "-" + name + path.substr(dot);
}

}  // namespace

std::vector<double> uniform_refinement_cells(const json& report) {
  const ReportData d = read_report(report);
  std::vector<double> u;
  for (double c : d.cycle) u.push_back(d.cells[0] * std::pow(8.0, c - d.cycle[0]));
  return u;
}

PlotSet render_plots(const json& report, const PlotOptions& opts, const std::string& path) {
  const ReportData data = read_report(report);
  PlotSet set;
  const std::vector<PanelDef> defs = panels_for(data, set.notes);
  const double x_lo = data.cycle.front(), x_hi = std::max(data.cycle.back(), data.cycle.front() + 1);
  auto draw_one = [&](Canvas& cv, const PanelDef& def, double x, double y, double w, double h, const std::string& file) {
    const double font = std::clamp(h / 32.0, 9.0, 15.0);
    Axes ax = axes_in(x, y, w, h, font, x_lo - 0.2, x_hi + 0.2);
    PlotPanel p{def.name, def.title, file, {}, {}};
    def.draw(cv, ax, font, p);
    p.pixels = {ax.x, ax.y, ax.w, ax.h};
    set.panels.push_back(std::move(p));
  };
  if (opts.one_file_per_plot) {
    for (const PanelDef& def : defs) {
      const std::string file = with_suffix(path, def.name);
      Canvas cv(opts.image);
      draw_one(cv, def, 0, 0, cv.width(), cv.height(), file);
      cv.save(file);
      set.files.push_back(file);
    }
  } else {
    Canvas cv(opts.image);
    const std::size_t cols = defs.size() > 1 ? 2 : 1, rows = (defs.size() + cols - 1) / cols;
    const double cw = cv.width() / static_cast<double>(cols), ch = cv.height() / static_cast<double>(rows);
    for (std::size_t i = 0; i < defs.size(); ++i)
      draw_one(cv, defs[i], cw * static_cast<double>(i % cols), ch * static_cast<double>(i / cols), cw, ch, path);
    cv.save(path);
    set.files.push_back(path);
  }
  return set;
}

}  // namespace hulk::render
