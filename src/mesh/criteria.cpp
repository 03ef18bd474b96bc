#include "hulk/mesh/criteria.hpp"

#include <algorithm>
#include <cmath>

#include "hulk/common/parallel.hpp"

namespace hulk {

LeafFlag paper_leaf_flag(const Model& model, bool differs, int level, int material, const Vec3& centre,
                         double eps_squared, int max_level, bool uniform) {
  LeafFlag r;
  if (differs) {
    if (!uniform && level < max_level && model.surface_within(material, centre, eps_squared))
      r.eps_stopped = true;
    else
      r.flag = kRefine;
  } else if (!uniform) {
    r.flag = kCoarsen;
  }
  return r;
}

FlagResult paper_flags(const FlagInput& in, bool uniform) {
  const Forest& f = in.forest;
  FlagResult r;
  r.flags.assign(f.size(), kKeep);
  std::vector<std::uint8_t> stopped(f.size(), 0);
  parallel_for(f.size(), in.threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t n = b; n < e; ++n) {
      const LeafFlag lf = paper_leaf_flag(in.model, in.differs[n], f.level(n), in.material[n], f.centre(n),
                                          in.eps_squared, in.max_level, uniform);
      r.flags[n] = lf.flag;
      stopped[n] = lf.eps_stopped;
    }
  }, 256);
  for (auto s : stopped) r.eps_stopped += s;
  return r;
}

bool has_target(const MaterialFigures& f) { return std::isfinite(f.exact_volume) && f.exact_volume > 0; }

bool within_targets(const MaterialFigures& f, const AccuracyTargets& t) {
  if (!has_target(f)) return true;
  if (f.cells == 0) return false;
  return std::abs(f.deviation_percent) <= t.tolerance_percent && f.misassigned_percent <= t.misassigned_percent;
}

AdaptiveLeafFlag adaptive_leaf_flag(const Model& model, bool cut, std::uint16_t disagree, int material, int level,
                                    const Vec3& centre, bool material_ok, bool other_ok, double eps_squared,
                                    int max_level) {
  AdaptiveLeafFlag r;
  if (!cut) {
    r.flag = kCoarsen;
  } else if (disagree == 0) {
    // cut but every sample agrees: keep
  } else if (material_ok && other_ok && model.surface_within(material, centre, eps_squared)) {
    r.eps_stopped = true;
  } else if (level >= max_level) {
    r.at_max_level = true;
  } else {
    r.flag = kRefine;
  }
  return r;
}

FlagResult adaptive_flags(const FlagInput& in, const AccuracyEstimate& acc, const CycleReport& report,
                          const AccuracyTargets& targets) {
  const Forest& f = in.forest;
  auto ok = [&](int m) {
    auto it = report.materials.find(m);
    return it == report.materials.end() || within_targets(it->second, targets);
  };
  FlagResult r;
  r.flags.assign(f.size(), kKeep);
  std::vector<std::uint8_t> stopped(f.size(), 0), capped(f.size(), 0);
  parallel_for(f.size(), in.threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t n = b; n < e; ++n) {
      const int m = in.material[n];
      const AdaptiveLeafFlag lf = adaptive_leaf_flag(in.model, acc.cut[n], acc.disagree[n], m, f.level(n), f.centre(n),
                                                     ok(m), ok(acc.other[n]), in.eps_squared, in.max_level);
      r.flags[n] = lf.flag;
      stopped[n] = lf.eps_stopped;
      capped[n] = lf.at_max_level;
    }
  }, 256);
  for (std::size_t n = 0; n < f.size(); ++n) {
    r.eps_stopped += stopped[n];
    r.at_max_level += capped[n];
  }
  return r;
}

std::size_t trim_to_budget(const Forest& forest, std::vector<std::int8_t>& flags, const AdaptOptions& aopt,
                           std::size_t max_cells, const AccuracyEstimate& acc, const CycleReport& report,
                           const std::vector<std::int32_t>& material, bool& fits) {
  fits = true;
  std::size_t predicted = forest.plan_adapt(flags, aopt).count;
  if (predicted <= max_cells) return predicted;
  auto share = [&](int m) {
    auto it = report.materials.find(m);
    return it == report.materials.end() || !has_target(it->second) ? 0.0 : it->second.misassigned_percent;
  };
  std::vector<std::uint32_t> refine;
  for (std::size_t n = 0; n < flags.size(); ++n)
    if (flags[n] == kRefine) refine.push_back(static_cast<std::uint32_t>(n));
  std::vector<double> priority(flags.size(), 0);
  for (auto n : refine) priority[n] = std::max(share(material[n]), share(acc.other[n]));
  std::stable_sort(refine.begin(), refine.end(), [&](std::uint32_t a, std::uint32_t b) {
    if (priority[a] != priority[b]) return priority[a] > priority[b];
    return acc.disagree[a] > acc.disagree[b];
  });
  for (auto n : refine) flags[n] = kKeep;
  const std::size_t base = forest.plan_adapt(flags, aopt).count;
  if (base >= max_cells || refine.empty()) {
    fits = false;
    return base;
  }
  // Growth per refinement (children plus balance ripple) from the full prediction, then shrink
  // the kept prefix until the planned forest fits.
  double growth = std::max(1.0, double(predicted - base) / double(refine.size()));
  std::size_t keep = std::min(refine.size(), static_cast<std::size_t>(double(max_cells - base) / growth));
  for (int attempt = 0; attempt < 8 && keep > 0; ++attempt) {
    for (std::size_t i = 0; i < refine.size(); ++i) flags[refine[i]] = i < keep ? kRefine : kKeep;
    predicted = forest.plan_adapt(flags, aopt).count;
    if (predicted <= max_cells) return predicted;
    growth = std::max(1.0, double(predicted - base) / double(keep));
    keep = std::min(keep - 1, static_cast<std::size_t>(0.95 * double(max_cells - base) / growth));
  }
  for (auto n : refine) flags[n] = kKeep;
  fits = false;
  return base;
}

}  // namespace hulk
