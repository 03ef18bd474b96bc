#include "hulk/mesh/report.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace hulk {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string grouped(std::size_t n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<std::size_t>(i), ",");
  return s;
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace

std::string progress_line(const CycleReport& r) {
  return "cycle " + std::to_string(r.cycle) + ": " + grouped(r.cells) + " cells, " +
         grouped(r.interface_cells) + " interface, " + fmt("%.2f s", r.seconds);
}

std::string format_report(const MeshResult& res) {
  std::ostringstream out;
  out << "grid " << res.grid[0] << "x" << res.grid[1] << "x" << res.grid[2] << " (roots " << res.roots[0]
      << "x" << res.roots[1] << "x" << res.roots[2] << ", initial refinement " << res.initial_refinement
      << "), eps " << fmt("%.6g", res.eps) << ", stopped by " << res.stop_reason << "\n\n";
  out << "cycle       cells   interface  mean dist    max dist   queries  inherited  classify     flag  balance   refine   report\n";
  for (const auto& r : res.cycles) {
    char line[256];
    std::snprintf(line, sizeof line, "%5d %11s %11s %10.4g %11.4g %9s %10s %8.3f %8.3f %8.3f %8.3f %8.3f\n", r.cycle,
                  grouped(r.cells).c_str(), grouped(r.interface_cells).c_str(), r.mean_interface_distance,
                  r.max_interface_distance, grouped(r.queries).c_str(), grouped(r.inherited).c_str(),
                  r.times.classify, r.times.flag, r.times.balance, r.times.refine, r.times.report);
    out << line;
  }
  out << "\nvolume deviation per material (%, meshed vs exact)\n";
  if (!res.cycles.empty()) {
    out << "cycle";
    for (const auto& [m, f] : res.cycles.front().materials) out << "  " << m << ":" << f.name;
    out << "\n";
  }
  for (const auto& r : res.cycles) {
    out << fmt("%5.0f", r.cycle);
    for (const auto& [m, f] : r.materials) out << "  " << (std::isfinite(f.deviation_percent) ? fmt("%+.4f", f.deviation_percent) : "n/a");
    out << "\n";
  }
  out << "\ncells per level\n";
  for (const auto& r : res.cycles) {
    out << fmt("%5.0f", r.cycle) << " ";
    for (std::size_t l = 0; l < r.cells_per_level.size(); ++l)
      out << " L" << l << "=" << grouped(r.cells_per_level[l]);
    out << "\n";
  }
  return out.str();
}

nlohmann::json report_json(const MeshResult& res) {
  nlohmann::json j;
  j["grid"] = res.grid;
  j["roots"] = res.roots;
  j["initial_refinement"] = res.initial_refinement;
  j["eps"] = res.eps;
  j["stop_reason"] = res.stop_reason;
  j["cycles"] = nlohmann::json::array();
  for (const auto& r : res.cycles) {
    nlohmann::json c;
    c["cycle"] = r.cycle;
    c["cells"] = r.cells;
    c["cells_per_level"] = r.cells_per_level;
    c["interface_cells"] = r.interface_cells;
    c["mean_interface_distance"] = r.mean_interface_distance;
    c["max_interface_distance"] = r.max_interface_distance;
    c["queries"] = r.queries;
    c["inherited"] = r.inherited;
    c["flagged_refine"] = r.flagged_refine;
    c["flagged_coarsen"] = r.flagged_coarsen;
    c["eps_stopped"] = r.eps_stopped;
    c["seconds"] = r.seconds;
    c["times"] = {{"classify", r.times.classify}, {"flag", r.times.flag}, {"balance", r.times.balance},
                  {"refine", r.times.refine}, {"report", r.times.report}};
    nlohmann::json mats = nlohmann::json::array();
    for (const auto& [m, f] : r.materials)
      mats.push_back({{"material", m}, {"name", f.name}, {"cells", f.cells}, {"volume", f.volume},
                      {"exact_volume", number_or_null(f.exact_volume)},
                      {"deviation_percent", number_or_null(f.deviation_percent)}});
    c["materials"] = mats;
    j["cycles"].push_back(c);
  }
  return j;
}

std::string format_conforming(const ConformingStats& s) {
  std::ostringstream out;
  out << "conforming: " << grouped(s.transition_cells) << " cells with hanging nodes split; elements "
      << grouped(s.count[0]) << " HEX8, " << grouped(s.count[1]) << " PYRAMID5, " << grouped(s.count[2])
      << " TET4; " << grouped(s.added_nodes) << " added nodes; scaled Jacobian of the pyramids and tets "
      << fmt("%.3f", s.min_scaled_jacobian) << " .. " << fmt("%.3f", s.max_scaled_jacobian) << "; "
      << fmt("%.2f s", s.seconds) << "\n";
  return out.str();
}

nlohmann::json conforming_json(const ConformingStats& s) {
  return {{"transition_cells", s.transition_cells},
          {"elements", {{"HEX8", s.count[0]}, {"PYRAMID5", s.count[1]}, {"TET4", s.count[2]}}},
          {"added_nodes", s.added_nodes},
          {"min_scaled_jacobian", s.min_scaled_jacobian},
          {"max_scaled_jacobian", s.max_scaled_jacobian},
          {"seconds", s.seconds}};
}

}  // namespace hulk
