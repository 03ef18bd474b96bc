#include "hulk/mesh/report.hpp"
#include "hulk/mesh/mesh_options.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "hulk/common/format.hpp"

namespace hulk {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json times_json(const PrepassTimes& t) {
  return {{"read", t.read}, {"repair", t.repair}, {"check", t.check}, {"bsp_build", t.bsp},
          {"aabb_build", t.surface}, {"total", t.total()}};
}

// The pre-pass in one line: each step summed over the solids, and the slowest solid.
std::string format_prepass(const std::vector<std::pair<std::string, PrepassTimes>>& solids) {
  if (solids.empty()) return "";
  PrepassTimes sum;
  std::size_t slowest = 0;
  for (std::size_t i = 0; i < solids.size(); ++i) {
    sum += solids[i].second;
    if (solids[i].second.total() > solids[slowest].second.total()) slowest = i;
  }
  const PrepassTimes& w = solids[slowest].second;
  std::ostringstream out;
  out << "pre-pass, seconds summed over " << solids.size() << " solid(s) (run in parallel): read "
      << fmt("%.2f", sum.read) << ", repair " << fmt("%.2f", sum.repair) << ", check " << fmt("%.2f", sum.check)
      << ", BSP build " << fmt("%.2f", sum.bsp) << ", AABB build " << fmt("%.2f", sum.surface)
      << "; slowest solid '" << solids[slowest].first << "' " << fmt("%.2f", w.total()) << " s (read "
      << fmt("%.2f", w.read) << ", repair " << fmt("%.2f", w.repair) << ", check " << fmt("%.2f", w.check)
      << ", BSP " << fmt("%.2f", w.bsp) << ", AABB " << fmt("%.2f", w.surface) << ")\n";
  return out.str();
}

}  // namespace

std::string progress_line(const CycleReport& r) {
  return "cycle " + std::to_string(r.cycle) + ": " + grouped(r.cells) + " cells, " +
         grouped(r.interface_cells) + " interface, " + fmt("%.2f s", r.seconds);
}

std::string format_report(const MeshResult& res) {
  std::ostringstream out;
  out << "strategy " << strategy_name(res.strategy) << ", grid " << res.grid[0] << "x" << res.grid[1] << "x"
      << res.grid[2] << " (roots " << res.roots[0] << "x" << res.roots[1] << "x" << res.roots[2]
      << ", initial refinement " << res.initial_refinement << "), eps " << fmt("%.6g", res.eps) << ", stopped by "
      << res.stop_reason << "\n" << res.grid_choice << "\n\n";
  out << "cycle       cells   interface  mean dist   +-95%    max dist   queries  inherited  classify     flag  balance   refine   report accuracy\n";
  for (const auto& r : res.cycles) {
    char line[256];
    const std::string ci = r.distance_exact ? "exact" : fmt("%.3g", r.distance_ci95);
    std::snprintf(line, sizeof line, "%5d %11s %11s %10.4g %7s %11.4g%s %9s %10s %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f\n", r.cycle,
                  grouped(r.cells).c_str(), grouped(r.interface_cells).c_str(), r.mean_interface_distance,
                  ci.c_str(), r.max_interface_distance, r.distance_exact ? " " : "*", grouped(r.queries).c_str(),
                  grouped(r.inherited).c_str(),
                  r.times.classify, r.times.flag, r.times.balance, r.times.refine, r.times.report,
                  r.times.accuracy);
    out << line;
  }
  bool sampled = false;
  for (const auto& r : res.cycles) sampled = sampled || !r.distance_exact;
  if (sampled)
    out << "mean dist with +-95%: estimated from a deterministic sample of the interface cells (plus the unchanged "
           "ones, exact); +-95% is the half-width of its 95% confidence interval; max dist* is over the searched and "
           "unchanged cells only, a lower bound (--exact-distances for exact figures)\n";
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
  out << "\nmisassigned volume per material (%, estimate: wrongly in + wrongly out, "
      << res.samples_per_axis << "^3 exact samples in each cell a surface meets), and of the box\n";
  if (!res.cycles.empty()) {
    out << "cycle";
    for (const auto& [m, f] : res.cycles.front().materials) out << "  " << m << ":" << f.name;
    out << "  box\n";
  }
  for (const auto& r : res.cycles) {
    out << fmt("%5.0f", r.cycle);
    for (const auto& [m, f] : r.materials)
      out << "  " << (std::isfinite(f.misassigned_percent) ? fmt("%.4f", f.misassigned_percent) : "n/a");
    out << "  " << fmt("%.4f", r.misassigned_box_percent) << "\n";
  }
  if (!res.prepass.empty()) out << "\n" << format_prepass(res.prepass);
  out << "\ncells per level\n";
  for (const auto& r : res.cycles) {
    out << fmt("%5.0f", r.cycle) << " ";
    for (std::size_t l = 0; l < r.cells_per_level.size(); ++l)
      out << " L" << l << "=" << grouped(r.cells_per_level[l]);
    out << "\n";
  }
  if (!res.warnings.empty()) {
    out << "\nwarnings (targets: volume deviation " << res.targets.tolerance_percent << "%, misassigned "
        << res.targets.misassigned_percent << "%)\n";
    for (const auto& w : res.warnings) out << "  " << w << "\n";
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
  j["strategy"] = strategy_name(res.strategy);
  j["grid_choice"] = res.grid_choice;
  j["targets"] = {{"tolerance_percent", res.targets.tolerance_percent},
                  {"misassigned_percent", res.targets.misassigned_percent},
                  {"mean_misassigned_percent", res.targets.mean_misassigned_percent}};
  j["max_level"] = res.max_level;
  j["max_cells"] = res.max_cells;
  j["misassigned_samples_per_axis"] = res.samples_per_axis;
  j["warnings"] = res.warnings;
  nlohmann::json thick = nlohmann::json::object();
  for (const auto& [m, t] : res.thickness) thick[std::to_string(m)] = t;
  j["mean_thickness"] = thick;
  {
    PrepassTimes sum;
    nlohmann::json per = nlohmann::json::array();
    for (const auto& [name, t] : res.prepass) {
      sum += t;
      nlohmann::json e = times_json(t);
      e["name"] = name;
      per.push_back(e);
    }
    j["prepass"] = {{"sum", times_json(sum)}, {"solids", per},
                    {"note", "wall-clock seconds of each step per solid; solids run in parallel"}};
  }
  j["cycles"] = nlohmann::json::array();
  for (const auto& r : res.cycles) {
    nlohmann::json c;
    c["cycle"] = r.cycle;
    c["cells"] = r.cells;
    c["cells_per_level"] = r.cells_per_level;
    c["interface_cells"] = r.interface_cells;
    c["mean_interface_distance"] = r.mean_interface_distance;
    c["max_interface_distance"] = r.max_interface_distance;
    c["distances_searched"] = r.distances_searched;
    c["distances_kept"] = r.distances_kept;
    c["distance_exact"] = r.distance_exact;
    c["distance_sampled_cells"] = r.distance_exact ? 0 : r.distances_searched;
    c["distance_ci95"] = number_or_null(r.distance_ci95);
    c["queries"] = r.queries;
    c["inherited"] = r.inherited;
    c["flagged_refine"] = r.flagged_refine;
    c["flagged_coarsen"] = r.flagged_coarsen;
    c["eps_stopped"] = r.eps_stopped;
    c["at_max_level"] = r.at_max_level;
    c["cut_cells"] = r.cut_cells;
    c["misassigned_box_percent"] = r.misassigned_box_percent;
    c["seconds"] = r.seconds;
    c["times"] = {{"classify", r.times.classify}, {"flag", r.times.flag}, {"balance", r.times.balance},
                  {"refine", r.times.refine}, {"report", r.times.report},
                  {"accuracy", r.times.accuracy}};
    nlohmann::json mats = nlohmann::json::array();
    for (const auto& [m, f] : r.materials)
      mats.push_back({{"material", m}, {"name", f.name}, {"cells", f.cells}, {"volume", f.volume},
                      {"exact_volume", number_or_null(f.exact_volume)},
                      {"deviation_percent", number_or_null(f.deviation_percent)},
                      {"wrongly_in_percent", number_or_null(f.wrongly_in_percent)},
                      {"wrongly_out_percent", number_or_null(f.wrongly_out_percent)},
                      {"misassigned_percent", number_or_null(f.misassigned_percent)},
                      {"finest_cell", f.finest_cell}});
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
          {"seconds", s.seconds},
          {"cpu_seconds", s.cpu_seconds}};
}

}  // namespace hulk
