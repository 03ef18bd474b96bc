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

double mean_misassigned(const CycleReport& report) {
  double sum = 0;
  int n = 0;
  for (const auto& [m, f] : report.materials)
    if (has_target(f)) {
      sum += f.cells ? f.misassigned_percent : 100;  // no cells: all of it is elsewhere
      ++n;
    }
  return n ? sum / n : 0;
}

bool mean_within(const CycleReport& report, const AccuracyTargets& t) {
  return !(t.mean_misassigned_percent > 0) || mean_misassigned(report) <= t.mean_misassigned_percent;
}

bool material_within(const CycleReport& report, const AccuracyTargets& targets, bool mean_ok, int m) {
  auto it = report.materials.find(m);
  return it == report.materials.end() || (within_targets(it->second, targets) && (mean_ok || !has_target(it->second)));
}

FlagResult adaptive_flags(const FlagInput& in, const AccuracyEstimate& acc, const CycleReport& report,
                          const AccuracyTargets& targets) {
  const Forest& f = in.forest;
  const bool mean_ok = mean_within(report, targets);
  auto ok = [&](int m) { return material_within(report, targets, mean_ok, m); };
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

std::vector<Candidate> refine_candidates(const Forest& forest, const std::vector<std::int8_t>& flags,
                                         const AccuracyEstimate& acc, const std::vector<std::int32_t>& material,
                                         std::vector<std::uint32_t>* leaf, bool samples, unsigned threads) {
  std::vector<std::uint32_t> at;  // the flagged leaves, in order
  for (std::size_t n = 0; n < flags.size(); ++n)
    if (flags[n] == kRefine) at.push_back(static_cast<std::uint32_t>(n));
  std::vector<Candidate> out(at.size());
  // Filled by index: the samples' tallies are copied in parallel.
  parallel_for(at.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const std::size_t n = at[i];
      out[i] = {material[n], acc.other[n], static_cast<std::uint32_t>(forest.edge(forest.level(n))),
                acc.disagree[n], acc.after_refine[n], {}, {}};
      if (samples) {
        out[i].wrong = acc.wrong[n];
        out[i].refine_delta = acc.refine_delta[n];
      }
    }
  }, 16384);
  if (leaf) *leaf = std::move(at);
  return out;
}

std::vector<std::uint8_t> select_by_need(const std::vector<Candidate>& cand, const Vec3& h, int samples_per_axis,
                                         const CycleReport& report, const AccuracyTargets& targets, unsigned threads) {
  // Needs in units of (finest lattice cell) / s^3. Misassigned: the excess over the target, with
  // a margin for the lookahead's guess. Deviation: down to half the tolerance, in the direction
  // of the exact volume. A formation with no cells keeps every leaf that samples it.
  constexpr double kMargin = 1.1;
  const double unit = h.x * h.y * h.z / std::pow(double(samples_per_axis), 3);
  std::map<int, double> need, dev_need;
  std::map<int, int> dev_sign;
  std::map<int, bool> all;
  // Mean target: the excess of the mean, as a sum of shares (% of each formation's volume).
  double mean_need = 0;
  std::map<int, double> share_per_unit;  // % of the formation per unit of volume
  if (!mean_within(report, targets)) {
    int count = 0;
    for (const auto& [m, fig] : report.materials)
      if (has_target(fig)) {
        share_per_unit[m] = 100 * unit / fig.exact_volume;
        ++count;
      }
    mean_need = kMargin * (mean_misassigned(report) - targets.mean_misassigned_percent) * count;
  }
  for (const auto& [m, fig] : report.materials) {
    if (!has_target(fig) || within_targets(fig, targets)) continue;
    if (fig.cells == 0) {
      all[m] = true;
      continue;
    }
    if (fig.misassigned_percent > targets.misassigned_percent)
      need[m] = kMargin * (fig.misassigned_percent - targets.misassigned_percent) / 100 * fig.exact_volume / unit;
    if (std::abs(fig.deviation_percent) > targets.tolerance_percent) {
      dev_need[m] = (std::abs(fig.volume - fig.exact_volume) - 0.5 * targets.tolerance_percent / 100 * fig.exact_volume) / unit;
      dev_sign[m] = fig.volume < fig.exact_volume ? 1 : -1;
    }
  }
  const std::size_t nc = cand.size();
  std::vector<std::uint32_t> refine(nc);
  std::vector<double> gain(nc, 0), wrong(nc, 0);
  for (std::size_t n = 0; n < nc; ++n) {
    refine[n] = static_cast<std::uint32_t>(n);
    const double e = cand[n].edge;
    wrong[n] = cand[n].disagree * e * e * e;  // exact: small integers times powers of 2
    gain[n] = (cand[n].disagree - cand[n].after_refine) * e * e * e;
  }
  auto delta = [&](std::uint32_t n, int f) {  // volume change of f if n is refined, lattice units
    const double e = cand[n].edge;
    for (const auto& [t, d] : cand[n].refine_delta)
      if (t == f) return d * e * e * e;
    return 0.0;
  };
  // Misassigned: largest expected gain first (the samples' lookahead), then largest misassigned
  // volume, until every such formation's excess is covered.
  parallel_sort(refine, threads, [&](std::uint32_t a, std::uint32_t b) {
    if (gain[a] != gain[b]) return gain[a] > gain[b];
    return wrong[a] > wrong[b];
  }, true);
  std::vector<std::uint8_t> take(nc, 0);
  // Once every excess is covered (and no formation takes all), no later leaf is wanted.
  std::size_t uncovered = 0;
  for (const auto& [f, v] : need) uncovered += v > 0;
  for (std::uint32_t n : refine) {
    if (uncovered == 0 && all.empty()) break;
    const int m = cand[n].material;
    auto wanted = [&](int f) {
      if (all.count(f)) return true;
      auto it = need.find(f);
      return it != need.end() && it->second > 0;
    };
    bool want = wanted(m);
    for (const auto& [t, c] : cand[n].wrong) want = want || wanted(t);
    if (!want) continue;
    take[n] = 1;
    // A leaf whose lookahead promises nothing is still taken (it is next in line), counted as
    // removing a quarter of its misassigned volume.
    const double g = gain[n] > 0 ? gain[n] : 0.25 * wrong[n];
    auto cover = [&](std::map<int, double>::iterator it, double by) {
      const bool was = it->second > 0;
      it->second -= by;
      uncovered -= was && !(it->second > 0);
    };
    if (auto it = need.find(m); it != need.end()) cover(it, g);
    for (const auto& [t, c] : cand[n].wrong)
      if (auto it = need.find(t); it != need.end()) cover(it, g * c / cand[n].disagree);
  }
  // Mean: what the leaves taken so far remove from the sum of shares, then the leaves that remove
  // the most of it (a leaf of a small formation counts more), until the mean's excess is covered.
  if (mean_need > 0) {
    auto share = [&](std::uint32_t n) {  // expected drop of the sum of shares if n is refined
      const double g = gain[n] > 0 ? gain[n] : 0.25 * wrong[n];
      auto per = [&](int f) {
        auto it = share_per_unit.find(f);
        return it == share_per_unit.end() ? 0.0 : it->second;
      };
      double s = g * per(cand[n].material);
      for (const auto& [t, c] : cand[n].wrong) s += g * c / cand[n].disagree * per(t);
      return s;
    };
    std::vector<std::pair<double, std::uint32_t>> rest;
    for (std::uint32_t n : refine) {
      if (take[n]) mean_need -= share(n);
      else rest.emplace_back(share(n), n);
    }
    std::stable_sort(rest.begin(), rest.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    for (const auto& [s, n] : rest) {
      if (mean_need <= 0) break;
      take[n] = 1;
      mean_need -= s;
    }
  }
  // Deviation: what the leaves taken so far are expected to move, then the leaves that move the
  // formation's volume most towards its exact volume, until half the tolerance is reached. Leaves
  // taken for one formation move others too, so the pass repeats until no formation needs more
  // (a few rounds); a formation the lookahead cannot cover takes every leaf that samples it.
  // The candidates involving each such formation, in `refine` order: one pass over the
  // candidates, not one per formation (10,000 formations out of tolerance stalled here).
  std::map<int, std::vector<std::uint32_t>> involving;
  for (const auto& [m, need_m] : dev_need) involving[m];
  if (!dev_need.empty())
    for (std::uint32_t n : refine) {
      auto add = [&](int f) {
        auto it = involving.find(f);
        if (it != involving.end() && (it->second.empty() || it->second.back() != n)) it->second.push_back(n);
      };
      add(cand[n].material);
      for (const auto& [t, c] : cand[n].wrong) add(t);
    }
  for (int round = 0; round < 4; ++round) {
    bool changed = false;
    for (const auto& [m, need_m] : dev_need) {
      const int sign = dev_sign[m];
      double left = need_m;
      const std::vector<std::uint32_t>& mine = involving[m];
      std::vector<std::pair<double, std::uint32_t>> towards;
      for (std::uint32_t n : mine) {
        const double d = sign * delta(n, m);
        if (take[n]) left -= d;
        else if (d > 0) towards.emplace_back(d, n);
      }
      if (left <= 0) continue;
      changed = true;
      double available = 0;
      for (const auto& [d, n] : towards) available += d;
      if (available < left || round == 3) {
        for (std::uint32_t n : mine) take[n] = 1;
        continue;
      }
      std::stable_sort(towards.begin(), towards.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
      for (const auto& [d, n] : towards) {
        if (left <= 0) break;
        take[n] = 1;
        left -= d;
      }
    }
    if (!changed) break;
  }
  return take;
}

std::size_t select_by_need(const Forest& forest, std::vector<std::int8_t>& flags, const AccuracyEstimate& acc,
                           const CycleReport& report, const AccuracyTargets& targets,
                           const std::vector<std::int32_t>& material, unsigned threads) {
  std::vector<std::uint32_t> leaf;
  const std::vector<Candidate> cand = refine_candidates(forest, flags, acc, material, &leaf, true, threads);
  const std::vector<std::uint8_t> take =
      select_by_need(cand, forest.lattice_spacing(), acc.samples_per_axis, report, targets, threads);
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < cand.size(); ++i)
    if (!take[i]) {
      flags[leaf[i]] = kKeep;
      ++dropped;
    }
  return dropped;
}

std::vector<std::uint32_t> budget_order(const std::vector<Candidate>& cand, const CycleReport& report,
                                        unsigned threads) {
  auto share = [&](int m) {
    auto it = report.materials.find(m);
    return it == report.materials.end() || !has_target(it->second) ? 0.0 : it->second.misassigned_percent;
  };
  std::vector<std::uint32_t> order(cand.size());
  std::vector<double> priority(cand.size(), 0);
  for (std::size_t i = 0; i < cand.size(); ++i) {
    order[i] = static_cast<std::uint32_t>(i);
    priority[i] = std::max(share(cand[i].material), share(cand[i].other));
  }
  parallel_sort(order, threads, [&](std::uint32_t a, std::uint32_t b) {
    if (priority[a] != priority[b]) return priority[a] > priority[b];
    return cand[a].disagree > cand[b].disagree;
  }, true);
  return order;
}

std::size_t budget_keep(std::size_t candidates, std::size_t predicted, std::size_t max_cells,
                        const std::function<std::size_t(std::size_t)>& count, bool& fits) {
  fits = true;
  if (predicted <= max_cells) return candidates;
  const std::size_t base = count(0);
  if (base >= max_cells || candidates == 0) {
    fits = false;
    return 0;
  }
  // Growth per refinement (children plus balance ripple) from the full prediction, then shrink
  // the kept prefix until the planned forest fits.
  double growth = std::max(1.0, double(predicted - base) / double(candidates));
  std::size_t keep = std::min(candidates, static_cast<std::size_t>(double(max_cells - base) / growth));
  for (int attempt = 0; attempt < 8 && keep > 0; ++attempt) {
    predicted = count(keep);
    if (predicted <= max_cells) return keep;
    growth = std::max(1.0, double(predicted - base) / double(keep));
    keep = std::min(keep - 1, static_cast<std::size_t>(0.95 * double(max_cells - base) / growth));
  }
  fits = false;
  return 0;
}

std::size_t trim_to_budget(const Forest& forest, std::vector<std::int8_t>& flags, const AdaptOptions& aopt,
                           std::size_t max_cells, const AccuracyEstimate& acc, const CycleReport& report,
                           const std::vector<std::int32_t>& material, bool& fits, Forest::AdaptPlan* plan) {
  // The last plan made and the prefix it was made for (npos: every candidate, as flagged).
  constexpr std::size_t kAll = static_cast<std::size_t>(-1);
  Forest::AdaptPlan last = forest.plan_adapt(flags, aopt);
  std::size_t last_keep = kAll;
  std::size_t predicted = last.count;
  fits = true;
  if (predicted > max_cells) {
    std::vector<std::uint32_t> leaf;
    const std::vector<Candidate> cand = refine_candidates(forest, flags, acc, material, &leaf, false, aopt.threads);
    const std::vector<std::uint32_t> order = budget_order(cand, report, aopt.threads);
    auto apply = [&](std::size_t keep) {
      for (std::size_t i = 0; i < order.size(); ++i) flags[leaf[order[i]]] = i < keep ? kRefine : kKeep;
    };
    auto count = [&](std::size_t keep) {
      apply(keep);
      last = forest.plan_adapt(flags, aopt);
      last_keep = keep;
      return predicted = last.count;
    };
    const std::size_t keep = budget_keep(cand.size(), predicted, max_cells, count, fits);
    if (keep != cand.size()) {
      apply(keep);
      if (last_keep != keep) {
        last = forest.plan_adapt(flags, aopt);
        last_keep = keep;
        predicted = last.count;
      }
    }
  }
  if (plan) *plan = std::move(last);
  return predicted;
}

}  // namespace hulk
