// The adaptive strategy's whole-forest criteria: the selection by need (misassigned, mean and
// deviation targets) and the cell budget (budget_keep, budget_order, trim_to_budget), on real
// estimates of a generated faulted model and on synthetic candidate lists.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <span>

#include "accuracy_test_common.hpp"
#include "hulk/generate/generate.hpp"
#include "hulk/generate/model_of.hpp"
#include "hulk/mesh/accuracy.hpp"
#include "hulk/mesh/criteria.hpp"
#include "hulk/mesh/mesher.hpp"
#include "hulk/model/model.hpp"

using namespace hulk;
using hulk::test::paper_mesh;

TEST_CASE("select_by_need keeps only what formations out of target need") {
  Model model = model_of(make_faulted(3, 12));
  MeshResult r = paper_mesh(model, 4096, 1);
  const Forest& f = r.forest;
  const CycleReport& rep = r.cycles.back();
  AccuracyEstimate acc = estimate_misassigned(f, r.material, model, 4, 2);
  std::vector<std::int8_t> all(f.size(), kKeep);
  std::size_t candidates = 0;
  for (std::size_t n = 0; n < f.size(); ++n)
    if (acc.disagree[n]) all[n] = kRefine, ++candidates;
  REQUIRE(candidates > 100);
  auto kept = [&](const AccuracyTargets& t, std::vector<std::int8_t>& flags) {
    flags = all;
    select_by_need(f, flags, acc, rep, t, r.material);
    return static_cast<std::size_t>(std::count(flags.begin(), flags.end(), kRefine));
  };
  std::vector<std::int8_t> flags;
  AccuracyTargets loose{100, 100};  // every formation within: nothing is needed
  CHECK(kept(loose, flags) == 0);
  AccuracyTargets none{100, 0};  // the whole misassigned volume (plus margin) exceeds any gain
  CHECK(kept(none, flags) == candidates);
  // Tolerance 0: every formation is out of it; the kept leaves are expected to move each one's
  // volume at least to its exact volume, or all its leaves are kept.
  AccuracyTargets exact{0, 100};
  const std::size_t kx = kept(exact, flags);
  CHECK(kx > 0);
  {
    const Vec3 h = f.lattice_spacing();
    for (const auto& [m, fig] : rep.materials) {
      if (!has_target(fig) || fig.deviation_percent == 0) continue;
      const double sign = fig.volume < fig.exact_volume ? 1 : -1;
      double moved = 0;
      bool every = true;
      for (std::size_t n = 0; n < f.size(); ++n) {
        bool involved = r.material[n] == m;
        for (const auto& [t, c] : acc.wrong[n]) involved = involved || t == m;
        if (all[n] != kRefine || !involved) continue;
        every = every && flags[n] == kRefine;
        if (flags[n] != kRefine) continue;
        const double e = f.edge(f.level(n));
        for (const auto& [t, d] : acc.refine_delta[n])
          if (t == m) moved += sign * d * e * e * e * h.x * h.y * h.z / 64;
      }
      INFO("formation " << m << ": moved " << moved << " of " << std::abs(fig.volume - fig.exact_volume));
      CHECK((every || moved >= std::abs(fig.volume - fig.exact_volume) * 0.999));
    }
  }
  // Half of each formation's share: a proper subset, whose expected gain covers every need.
  double worst = 0;
  for (const auto& [m, fig] : rep.materials)
    if (has_target(fig)) worst = std::max(worst, fig.misassigned_percent);
  AccuracyTargets half{100, 0.5 * worst};
  const std::size_t k = kept(half, flags);
  CHECK(k > 0);
  CHECK(k < candidates);
  const Vec3 h = f.lattice_spacing();
  const double unit = h.x * h.y * h.z / 64;
  for (const auto& [m, fig] : rep.materials) {
    if (!has_target(fig) || fig.misassigned_percent <= half.misassigned_percent) continue;
    double gain = 0;
    for (std::size_t n = 0; n < f.size(); ++n) {
      if (flags[n] != kRefine) continue;
      const double e = f.edge(f.level(n));
      const double w = acc.disagree[n] * e * e * e, g = acc.disagree[n] > acc.after_refine[n]
                                                             ? (acc.disagree[n] - acc.after_refine[n]) * e * e * e
                                                             : 0.25 * w;
      if (r.material[n] == m) gain += g;
      for (const auto& [t, c] : acc.wrong[n])
        if (t == m) gain += g * c / acc.disagree[n];
    }
    INFO("formation " << m);
    CHECK(gain * unit >= 1.1 * (fig.misassigned_percent - half.misassigned_percent) / 100 * fig.exact_volume * 0.999);
  }
}

TEST_CASE("the mean misassigned target: met when the run stops on it, named when the budget stops it") {
  Model model = model_of(make_faulted(3, 12));
  MeshOptions opt;
  opt.strategy = Strategy::Adaptive;
  opt.cells = 4096;
  opt.threads = 2;
  opt.targets.misassigned_percent = 100;  // only the mean binds
  opt.targets.tolerance_percent = 100;
  MeshResult first = run_mesher(model, opt);
  REQUIRE(first.stop_reason == "targets met");
  const double start = mean_misassigned(first.cycles.front());
  opt.targets.mean_misassigned_percent = start / 3;
  MeshResult r = run_mesher(model, opt);
  CHECK(r.stop_reason == "targets met");
  CHECK(r.cycles.size() > 1);
  // Stopped at the first cycle within it (an independent mean of the report's figures).
  for (std::size_t c = 0; c < r.cycles.size(); ++c) {
    double sum = 0;
    int n = 0;
    for (const auto& [m, f] : r.cycles[c].materials)
      if (std::isfinite(f.exact_volume) && f.exact_volume > 0) sum += f.misassigned_percent, ++n;
    INFO("cycle " << c << ": mean " << sum / n);
    CHECK((sum / n <= start / 3) == (c + 1 == r.cycles.size()));
  }
  CHECK(r.warnings.empty());
  // A budget that cannot reach it: one warning line names the mean, its target and the limit.
  opt.max_cells = r.cycles.front().cells;
  MeshResult capped = run_mesher(model, opt);
  CHECK(capped.stop_reason == "max-cells");
  REQUIRE(capped.warnings.size() == 1);
  CHECK(capped.warnings[0].find("mean misassigned") != std::string::npos);
  CHECK(capped.warnings[0].find("limited by the cell budget") != std::string::npos);
}

TEST_CASE("the budget keeps a prefix that fits, the longest when growth is linear, none when nothing fits") {
  // count(keep): the leaves after refining the first `keep` candidates, 7 each plus a ripple
  // that grows with the prefix (balance refinements), against the search's own estimates.
  const std::size_t base = 1000, candidates = 500;
  std::vector<std::size_t> asked;
  auto count = [&](std::size_t keep) {
    asked.push_back(keep);
    return base + 7 * keep + keep * keep / 50;
  };
  for (std::size_t max_cells : {2000, 3000, 4000}) {
    INFO("max_cells " << max_cells);
    asked.clear();
    bool fits = false;
    const std::size_t keep = budget_keep(candidates, count(candidates), max_cells, count, fits);
    REQUIRE(fits);
    CHECK(keep > 0);
    CHECK(keep < candidates);
    CHECK(count(keep) <= max_cells);
    std::size_t best = 0;  // the longest fitting prefix
    while (best < candidates && count(best + 1) <= max_cells) ++best;
    CHECK(keep <= best);
    // Without a ripple the growth estimate is exact: the longest prefix, found with one count.
    std::size_t counts = 0;
    auto linear = [&](std::size_t k) { return ++counts, base + 7 * k; };
    CHECK(budget_keep(candidates, linear(candidates), max_cells, linear, fits) == (max_cells - base) / 7);
    CHECK((fits && counts == 3));  // the full prediction, the base, the prefix
  }
  bool fits = true;
  CHECK(budget_keep(candidates, count(candidates), 10000, count, fits) == candidates);
  CHECK(fits);
  CHECK(budget_keep(candidates, count(candidates), base, count, fits) == 0);  // the base alone fills it
  CHECK(!fits);
}

TEST_CASE("trim_to_budget hands back the plan of the flags it leaves, the one planning them again gives") {
  Model model = model_of(make_faulted(3, 12));
  MeshResult r = paper_mesh(model, 1000, 1);
  const AccuracyEstimate acc = estimate_misassigned(r.forest, r.material, model, 4, 1);
  std::vector<std::int8_t> all(r.forest.size(), kKeep);
  for (std::size_t n = 0; n < all.size(); ++n)
    if (acc.cut[n]) all[n] = kRefine;
  const AdaptOptions aopt{Balance::Vertex, 8};
  const std::size_t full = r.forest.plan_adapt(all, aopt).count;
  REQUIRE(full > r.forest.size() + 100);
  // The budget's candidates (no samples) carry what budget_order reads, in the same order.
  std::vector<std::uint32_t> leaf_a, leaf_b;
  const auto with = refine_candidates(r.forest, all, acc, r.material, &leaf_a);
  const auto without = refine_candidates(r.forest, all, acc, r.material, &leaf_b, false);
  REQUIRE(leaf_a == leaf_b);
  REQUIRE(with.size() == without.size());
  std::size_t with_wrong = 0;
  for (std::size_t i = 0; i < with.size(); ++i) {
    REQUIRE((with[i].material == without[i].material && with[i].other == without[i].other &&
             with[i].disagree == without[i].disagree && with[i].edge == without[i].edge));
    REQUIRE((without[i].wrong.empty() && without[i].refine_delta.empty()));
    with_wrong += !with[i].wrong.empty();
  }
  CHECK(with_wrong > 0);
  CycleReport shares;
  CHECK(budget_order(with, shares) == budget_order(without, shares));
  CycleReport report;
  // Everything fits; about half the growth fits; only the forest itself fits.
  for (std::size_t max_cells : {full, (full + r.forest.size()) / 2, r.forest.size()}) {
    INFO("max_cells " << max_cells);
    std::vector<std::int8_t> flags = all;
    Forest::AdaptPlan plan;
    bool fits = false;
    const std::size_t predicted = trim_to_budget(r.forest, flags, aopt, max_cells, acc, report, r.material, fits, &plan);
    const Forest::AdaptPlan again = r.forest.plan_adapt(flags, aopt);
    CHECK(plan.count == predicted);
    CHECK(plan.count == again.count);
    CHECK(plan.refine == again.refine);
    CHECK(plan.merge == again.merge);
    CHECK(fits == (max_cells > r.forest.size()));
    if (fits) CHECK(predicted <= max_cells);
    if (max_cells == full) CHECK(flags == all);
  }
}

// The deviation pass of select_by_need as first written: every formation scans every candidate
// (quadratic in formations x candidates). The reference for the per-formation lists that replaced it.
static std::vector<std::uint8_t> deviation_pass_by_scanning(const std::vector<Candidate>& cand, double unit,
                                                            const CycleReport& rep, const AccuracyTargets& t) {
  std::map<int, double> need;
  std::map<int, int> sign;
  for (const auto& [m, fig] : rep.materials)
    if (has_target(fig) && std::abs(fig.deviation_percent) > t.tolerance_percent) {
      need[m] = (std::abs(fig.volume - fig.exact_volume) - 0.5 * t.tolerance_percent / 100 * fig.exact_volume) / unit;
      sign[m] = fig.volume < fig.exact_volume ? 1 : -1;
    }
  std::vector<std::uint32_t> order(cand.size());
  std::vector<double> gain(cand.size()), wrong(cand.size());
  for (std::size_t n = 0; n < cand.size(); ++n) {
    const double e = cand[n].edge;
    order[n] = static_cast<std::uint32_t>(n);
    wrong[n] = cand[n].disagree * e * e * e;
    gain[n] = (cand[n].disagree - cand[n].after_refine) * e * e * e;
  }
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return gain[a] != gain[b] ? gain[a] > gain[b] : wrong[a] > wrong[b];
  });
  auto involves = [&](std::uint32_t n, int f) {
    bool in = cand[n].material == f;
    for (const auto& [w, c] : cand[n].wrong) in = in || w == f;
    return in;
  };
  auto delta = [&](std::uint32_t n, int f) {
    const double e = cand[n].edge;
    for (const auto& [w, d] : cand[n].refine_delta)
      if (w == f) return d * e * e * e;
    return 0.0;
  };
  std::vector<std::uint8_t> take(cand.size(), 0);
  for (int round = 0; round < 4; ++round) {
    bool changed = false;
    for (const auto& [m, need_m] : need) {
      double left = need_m;
      std::vector<std::pair<double, std::uint32_t>> towards;
      for (std::uint32_t n : order) {
        if (!involves(n, m)) continue;
        const double d = sign[m] * delta(n, m);
        if (take[n]) left -= d;
        else if (d > 0) towards.emplace_back(d, n);
      }
      if (left <= 0) continue;
      changed = true;
      double available = 0;
      for (const auto& [d, n] : towards) available += d;
      if (available < left || round == 3) {
        for (std::uint32_t n : order) take[n] = take[n] || involves(n, m);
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

TEST_CASE("select_by_need with thousands of formations out of tolerance takes what the scanning pass takes") {
  // 3,000 formations (a model of many small solids), each candidate in one formation with samples
  // of up to two neighbours; every formation off its volume, misassigned within target, so only
  // the deviation pass selects.
  constexpr int kFormations = 3000;
  std::mt19937 rng(20261222);
  std::uniform_int_distribution<int> formation(1, kFormations), small(0, 6), edge_log(0, 3);
  std::vector<Candidate> cand(40000);
  // The tallies the candidates view (one wrong material, two deltas each).
  std::vector<std::pair<std::int32_t, std::uint16_t>> wrong(cand.size());
  std::vector<std::pair<std::int32_t, std::int32_t>> delta(2 * cand.size());
  for (std::size_t i = 0; i < cand.size(); ++i) {
    Candidate& c = cand[i];
    c.material = formation(rng);
    c.other = formation(rng);
    c.edge = 1u << edge_log(rng);
    c.disagree = static_cast<std::uint16_t>(1 + small(rng));
    c.after_refine = static_cast<std::uint16_t>(std::min<int>(c.disagree, small(rng)));
    wrong[i] = {c.other, c.disagree};
    c.wrong = std::span(wrong).subspan(i, 1);
    const int d = small(rng) - 3;
    delta[2 * i] = {c.material, d};
    delta[2 * i + 1] = {c.other, -d};
    c.refine_delta = std::span(delta).subspan(2 * i, 2);
  }
  CycleReport rep;
  const double unit = 1.0 / 64;
  for (int m = 1; m <= kFormations; ++m) {
    MaterialFigures& fig = rep.materials[m];
    fig.cells = 10;
    fig.exact_volume = 1000;
    fig.volume = 1000 + (m % 2 ? 1 : -1) * (0.5 + (m % 7));  // 0.05-0.75% off
    fig.deviation_percent = 100 * (fig.volume - fig.exact_volume) / fig.exact_volume;
    fig.misassigned_percent = 1;
  }
  AccuracyTargets t{0.02, 10};
  const std::vector<std::uint8_t> take = select_by_need(cand, Vec3{1, 1, 1}, 4, rep, t);
  const std::vector<std::uint8_t> reference = deviation_pass_by_scanning(cand, unit, rep, t);
  const auto kept = std::count(take.begin(), take.end(), 1);
  INFO("kept " << kept << " of " << cand.size());
  CHECK(kept > 0);
  CHECK(kept < static_cast<long>(cand.size()));
  CHECK(take == reference);
}

