// The refinement decision of one cycle, as a strategy over (forest, materials, model):
// `paper` is Algorithm 1 (frozen: the reference), `adaptive` spends cells where the estimated
// misassigned volume is.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <vector>

#include "hulk/forest/forest.hpp"
#include "hulk/mesh/accuracy.hpp"
#include "hulk/mesh/mesher.hpp"
#include "hulk/model/model.hpp"

namespace hulk {

struct FlagInput {
  const Forest& forest;
  const std::vector<std::int32_t>& material;
  const std::vector<std::uint8_t>& differs;  // a face neighbour has another material
  const Model& model;
  double eps_squared = 0;
  int max_level = 0;
  unsigned threads = 1;
};

struct FlagResult {
  std::vector<std::int8_t> flags;
  std::size_t eps_stopped = 0;
  std::size_t at_max_level = 0;  // cells that wanted refinement but are at the finest level
};

// Paper: refine on face-neighbour mismatch unless a surface of the cell's solid is within eps,
// coarsen where all neighbours match. Uniform: refine every mismatch, never coarsen.
FlagResult paper_flags(const FlagInput& in, bool uniform);
// The same decision for one leaf (what paper_flags does per leaf), for the distributed mesher.
struct LeafFlag {
  std::int8_t flag = kKeep;
  bool eps_stopped = false;
};
LeafFlag paper_leaf_flag(const Model& model, bool differs, int level, int material, const Vec3& centre,
                         double eps_squared, int max_level, bool uniform);

// A material counts against the targets when its exact volume is known and positive.
bool has_target(const MaterialFigures& f);
bool within_targets(const MaterialFigures& f, const AccuracyTargets& t);
// Mean misassigned share over the materials with a target (0 when none), and whether it is within
// the mean target (always, when that is not set).
double mean_misassigned(const CycleReport& report);
bool mean_within(const CycleReport& report, const AccuracyTargets& t);

// Adaptive: refine leaves whose box meets a surface and whose sub-samples disagree with their
// material (thin-feature lookahead); the eps rule only stops leaves whose material and sampled
// other material are both within target. Coarsen only leaves whose box meets no surface: their
// material is exact over the box, so a merged family keeps every formation's volume.
FlagResult adaptive_flags(const FlagInput& in, const AccuracyEstimate& acc, const CycleReport& report,
                          const AccuracyTargets& targets);

// The same decision for one leaf. `material_ok`/`other_ok`: whether the leaf's material and its
// sampled other material are within target this cycle.
struct AdaptiveLeafFlag {
  std::int8_t flag = kKeep;
  bool eps_stopped = false;
  bool at_max_level = false;
};
AdaptiveLeafFlag adaptive_leaf_flag(const Model& model, bool cut, std::uint16_t disagree, int material, int level,
                                    const Vec3& centre, bool material_ok, bool other_ok, double eps_squared,
                                    int max_level);

// Whether leaves of material m count as within target this cycle (the adaptive flags' test:
// its own targets, and the mean target for the materials that have one).
bool material_within(const CycleReport& report, const AccuracyTargets& targets, bool mean_ok, int m);

// A refinement candidate (a leaf flagged kRefine) as the selection by need and the budget read
// it. The serial mesher builds them from its forest, the distributed one gathers them from the
// ranks; both in leaf (Morton) order, which is the order the greedy passes break ties in.
// `wrong` and `refine_delta` view the samples' tallies where they are kept (the estimate, or the
// gathered records): a cycle has up to a million candidates, and copies of their tallies were a
// third of the selection's time.
struct Candidate {
  std::int32_t material = 0;
  std::int32_t other = 0;     // AccuracyEstimate::other
  std::uint32_t edge = 0;     // leaf edge in finest-lattice cells
  std::uint16_t disagree = 0, after_refine = 0;
  std::span<const std::pair<std::int32_t, std::uint16_t>> wrong;
  std::span<const std::pair<std::int32_t, std::int32_t>> refine_delta;
};

// The leaves flagged kRefine, in leaf order, with their index in `leaf` when given. Without
// `samples`, `wrong` and `refine_delta` are left empty (budget_order reads neither); with them,
// they view `acc`'s tallies, so `acc` must outlive the list. `threads`: for filling it (the list
// is the same for any count).
std::vector<Candidate> refine_candidates(const Forest& forest, const std::vector<std::int8_t>& flags,
                                         const AccuracyEstimate& acc, const std::vector<std::int32_t>& material,
                                         std::vector<std::uint32_t>* leaf = nullptr, bool samples = true,
                                         unsigned threads = 1);

// Keeps, of the refine flags, only what the formations out of target need. Misassigned: leaves
// by the samples' lookahead (samples no longer wrong after one refinement), then by misassigned
// volume, until each such formation's excess over its target (with a margin) is covered.
// Deviation: the leaves whose lookahead moves the formation's volume most towards its exact
// volume, until half the tolerance is reached (all leaves sampling it when that cannot). A
// formation with no cells keeps every leaf that samples it. Refining everything would overshoot a
// target by up to a cycle's 4x cells. Returns per candidate whether it is kept. `lattice_spacing`
// and `samples_per_axis` give the unit of the sample counts. `threads`: for the sort (the
// choice is the same for any count).
std::vector<std::uint8_t> select_by_need(const std::vector<Candidate>& candidates, const Vec3& lattice_spacing,
                                         int samples_per_axis, const CycleReport& report,
                                         const AccuracyTargets& targets, unsigned threads = 1);
// The same on a forest's flags (drops the flags not kept). Returns the number of flags dropped.
std::size_t select_by_need(const Forest& forest, std::vector<std::int8_t>& flags, const AccuracyEstimate& acc,
                           const CycleReport& report, const AccuracyTargets& targets,
                           const std::vector<std::int32_t>& material, unsigned threads = 1);

// The budget's priority order of the candidates: formations with the largest misassigned share
// first, then leaves with more disagreeing samples, then leaf order.
std::vector<std::uint32_t> budget_order(const std::vector<Candidate>& candidates, const CycleReport& report,
                                        unsigned threads = 1);
// How many of the first candidates of that order keep their refine flag (all others dropped) so
// that the adapted forest has at most `max_cells` leaves. `count(keep)` predicts the leaves for a
// prefix of `keep`, `predicted` is the count with every candidate. Returns `candidates` when all
// fit; 0 and false in `fits` when not even one refinement fits.
std::size_t budget_keep(std::size_t candidates, std::size_t predicted, std::size_t max_cells,
                        const std::function<std::size_t(std::size_t keep)>& count, bool& fits);
// The same on a forest's flags: drops the lowest-priority refine flags until the adapted forest
// has at most `max_cells` leaves. Returns the predicted leaf count; `plan`, when given, gets the
// adapt plan of the flags left (the one the prediction came from, not planned again).
std::size_t trim_to_budget(const Forest& forest, std::vector<std::int8_t>& flags, const AdaptOptions& aopt,
                           std::size_t max_cells, const AccuracyEstimate& acc, const CycleReport& report,
                           const std::vector<std::int32_t>& material, bool& fits,
                           Forest::AdaptPlan* plan = nullptr);

}  // namespace hulk
