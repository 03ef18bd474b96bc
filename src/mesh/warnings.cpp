#include "hulk/mesh/warnings.hpp"
#include "hulk/mesh/mesh_options.hpp"

#include <cmath>
#include <cstdio>

#include "hulk/mesh/criteria.hpp"

namespace hulk {
namespace {

std::string what_limited(const MeshResult& r) {
  const std::string s = r.stop_reason;
  std::string hint;
  if (s == "max-cells")
    hint = "the cell budget (" + std::to_string(r.max_cells) + " cells): raise --max-cells";
  else if (s == "max-level")
    hint = "the finest level (" + std::to_string(r.max_level) + "): raise --max-level";
  else if (s == "cycles")
    hint = "the cycle count (" + std::to_string(r.cycles_allowed) + "): raise --cycles";
  else if (s == "no change")
    hint = "nothing left to refine that the sub-samples see: a finer --grid or --cells";
  else
    hint = s;
  if (r.strategy != Strategy::Adaptive) hint += "; --strategy " + std::string(strategy_name(r.strategy)) +
                                                " has no accuracy targets, --strategy adaptive does";
  return "limited by " + hint;
}

}  // namespace

std::vector<std::string> accuracy_warnings(const MeshResult& r) {
  std::vector<std::string> out;
  if (r.cycles.empty()) return out;
  const CycleReport& last = r.cycles.back();
  for (const auto& [m, f] : last.materials) {
    if (!has_target(f)) continue;
    const bool empty = f.cells == 0;
    if (!empty && within_targets(f, r.targets)) continue;
    char buf[768];
    auto t = r.thickness.find(m);
    const double thick = t == r.thickness.end() ? std::nan("") : t->second;
    std::string size;
    if (empty) {
      std::snprintf(buf, sizeof buf, "no cells at all; mean thickness %.4g (2 x volume / area)", thick);
      size = buf;
    } else {
      std::snprintf(buf, sizeof buf,
                    "volume deviation %+.3g%% (target %g%%), misassigned %.3g%% (in %.3g%%, out %.3g%%; "
                    "target %g%%); mean thickness %.4g (2 x volume / area) vs finest cell there %.4g",
                    f.deviation_percent, r.targets.tolerance_percent, f.misassigned_percent, f.wrongly_in_percent,
                    f.wrongly_out_percent, r.targets.misassigned_percent, thick, f.finest_cell);
      size = buf;
    }
    out.push_back("formation '" + f.name + "' (material " + std::to_string(m) + ") " +
                  (empty ? "is missing from the mesh: " : "out of target: ") + size + "; " + what_limited(r));
  }
  if (!mean_within(last, r.targets)) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "mean misassigned volume over the formations %.3g%% (target %g%%, --misassigned-mean); ",
                  mean_misassigned(last), r.targets.mean_misassigned_percent);
    out.push_back(buf + what_limited(r));
  }
  return out;
}

}  // namespace hulk
