// Private to the p4est backend: per-quadrant data, the run's context and the mapping between
// p8est quadrants (per tree, P8EST_MAXLEVEL units) and the serial forest's global lattice.
#pragma once
#include <p8est.h>
#include <p8est_extended.h>
#include <p8est_ghost.h>

#include <array>
#include <cstdint>
#include <vector>

#include "hulk/forest/forest.hpp"
#include "hulk/mesh/accuracy.hpp"
#include "hulk/mesh/criteria.hpp"
#include "hulk/mesh/mesh_start.hpp"
#include "hulk/model/model.hpp"
#include "hulk/p4est/p4est_mesher.hpp"

namespace hulk::p4est::detail {

struct QData {
  std::int32_t material = 0;
  std::int8_t flag = kKeep;
  std::uint8_t fresh = 1;    // made by the last adapt (or the initial grid): nothing cached yet
  std::uint8_t unsafe = 0;   // merging its family would break the 2:1 balance
  std::uint8_t differs = 0;  // a face neighbour has another material
  // Misassigned-volume samples of this leaf (accuracy.hpp), kept while the leaf is unchanged.
  std::uint8_t sampled = 0, cut = 0;
  std::uint16_t disagree = 0, after_refine = 0;
  std::int32_t other = 0;
  // The samples' true materials other than its own with their counts and the lookahead's volume
  // change of each (refine_delta), up to kInline of them; kManyWrong: more, so the leaf is
  // sampled again whenever they are needed.
  static constexpr int kInline = 3;
  static constexpr std::uint8_t kManyWrong = 0xFF;
  std::uint8_t wrong_n = 0;
  std::uint16_t wrong_count[kInline] = {0, 0, 0};
  std::int32_t wrong_material[kInline] = {0, 0, 0};
  std::int32_t wrong_delta[kInline] = {0, 0, 0};
  std::int32_t own_delta = 0;  // the lookahead's volume change of its own material
  double distance = -1;  // interface cells: to the nearest surface of its formation; < 0: none
};

inline QData& data(const p8est_quadrant_t* q) { return *static_cast<QData*>(q->p.user_data); }

struct Context {
  const Model* model = nullptr;
  const Forest* geometry = nullptr;  // root grid + lattice level; its leaves are not used
  int lattice_level = 0;
  int max_level = 0;
  std::vector<std::array<std::uint32_t, 3>> tree_anchor;  // per p8est tree: its root's lattice anchor
  bool tree_order_is_morton = false;  // p4est's tree order is our Morton order of the roots
  int samples_per_axis = 4;
  LeafSampler* sampler = nullptr;  // this rank's misassigned-volume sampler
  bool classify = true;  // false in counting trials: new leaves copy materials, no queries
  // Counters of the running adapt (this rank).
  std::uint64_t queries = 0, refined = 0, merged = 0;
};

inline Context& context(p8est_t* p) { return *static_cast<Context*>(p->user_pointer); }

// The serial forest's octant for quadrant q of tree t (p8est's levels are ours; its coordinates
// count units of P8EST_ROOT_LEN per root, ours 2^L per root).
inline Octant octant_of(const Context& c, p4est_topidx_t t, const p8est_quadrant_t* q) {
  const int shift = P8EST_MAXLEVEL - c.lattice_level;
  const auto& a = c.tree_anchor[static_cast<std::size_t>(t)];
  return {a[0] + (static_cast<std::uint32_t>(q->x) >> shift), a[1] + (static_cast<std::uint32_t>(q->y) >> shift),
          a[2] + (static_cast<std::uint32_t>(q->z) >> shift), static_cast<std::uint8_t>(q->level)};
}

// Cell box and centre exactly as Forest::cell_box and Forest::centre compute them.
Box3 octant_box(const Forest& g, const Octant& o);
Vec3 octant_centre(const Forest& g, const Octant& o);

// Per local quadrant: `differs` from its face neighbours' materials (ghost layer exchange and a
// p8est_iterate face pass). Returns the ghost quadrants received.
std::uint64_t mark_differs(p8est_t* p, std::uint64_t& bytes);

// Per local family whose 8 leaves are flagged kCoarsen: `unsafe` on its first child when merging
// it would put the merged cell next to a leaf two levels finer (the serial plan_adapt's merge test, on the forest after
// refinement and balance). Returns the ghost quadrants received.
std::uint64_t mark_unsafe_merges(p8est_t* p, Balance balance, std::uint64_t& bytes);

// The adapt's callbacks: refine flagged quadrants below max_level; children inherit the parent's
// material when no surface meets its box, else are classified (as classify_adapted does).
int refine_flagged(p8est_t* p, p4est_topidx_t t, p8est_quadrant_t* q);
void replace_refined(p8est_t* p, p4est_topidx_t t, int nout, p8est_quadrant_t* out[], int nin,
                     p8est_quadrant_t* in[]);
int coarsen_flagged(p8est_t* p, p4est_topidx_t t, p8est_quadrant_t* q[]);
void replace_coarsened(p8est_t* p, p4est_topidx_t t, int nout, p8est_quadrant_t* out[], int nin,
                       p8est_quadrant_t* in[]);

// Refine + balance + merge by the leaves' flags, as Forest::plan_adapt + adapt decide. Collective.
// Returns the ghost quadrants received (merge test); adds their bytes to `bytes`.
struct AdaptTimes {
  double balance = 0, refine = 0;
};
std::uint64_t adapt_forest(p8est_t* p, Balance balance, bool any_coarsen, std::uint64_t& bytes, AdaptTimes& times);
// Leaf count the adapt would give, on a copy (no classification).
std::uint64_t count_adapted(p8est_t* p, Balance balance, bool any_coarsen, std::uint64_t& bytes);

// A local leaf's samples, from its cache (QData) or sampled again when they did not fit there.
void leaf_samples(const Context& c, p4est_topidx_t t, const p8est_quadrant_t* q, LeafSamples& out);
void cache_samples(QData& d, const LeafSamples& s);

// The adaptive strategy's selection by need and cell budget over all ranks: every rank's refine
// candidates are gathered to every rank in rank order (the serial leaf order), where the serial
// select_by_need, budget_order and budget_keep run on them; each rank keeps its own flags.
struct Selection {
  std::uint64_t candidates = 0;  // gathered, all ranks
  std::uint64_t selected = 0;    // kept by select_by_need
  std::uint64_t refine = 0;      // refine flags kept in the end (after the budget)
  std::uint64_t bytes = 0;       // candidate records gathered (what every rank receives)
};
class RefineCandidates {
 public:
  // Gathers the candidates (local leaves flagged kRefine).
  RefineCandidates(MPI_Comm comm, p8est_t* p);  // collective
  RefineCandidates(const RefineCandidates&) = delete;  // the candidates view its own stores
  RefineCandidates& operator=(const RefineCandidates&) = delete;
  // Drops the local refine flags select_by_need does not keep.
  void select(p8est_t* p, const CycleReport& report, const AccuracyTargets& targets);
  // The budget on the forest `p` (the gathered-from one or a copy: the same leaves in the same
  // order): keeps the refine flags of the budget's first candidates such that the adapt gives at
  // most max_cells leaves (`predicted`: with every flag). Collective. False when not even one
  // refinement fits (flags then all dropped).
  bool trim(p8est_t* p, Balance balance, bool any_coarsen, std::size_t max_cells, std::uint64_t predicted,
            const CycleReport& report, std::uint64_t& ghost_bytes);
  const Selection& figures() const { return fig_; }

 private:
  // Local flags: the first keep_first candidates of `order` refine (all when no order).
  void apply(p8est_t* p, std::size_t keep_first, const std::vector<std::uint32_t>* order) const;
  std::vector<Candidate> all_;        // every rank's remaining candidates, in leaf order
  std::vector<std::pair<std::int32_t, std::uint16_t>> wrong_;  // what their tallies view
  std::vector<std::pair<std::int32_t, std::int32_t>> delta_;
  std::vector<std::size_t> index_;    // their position among the gathered ones
  std::vector<std::size_t> local_leaf_;  // this rank's gathered candidates: local leaf index
  std::size_t offset_ = 0;            // this rank's first gathered candidate
  Selection fig_;
};

// The cycle report's figures from the local leaves, reduced: cells, levels, materials,
// interface cells (fill_forest_figures); interface distances (kept for unchanged leaves); the
// misassigned-volume estimate (samples kept for unchanged leaves).
void fill_forest_figures(MPI_Comm comm, p8est_t* p, const std::vector<std::int32_t>& ids, const Model& model,
                         const MeshStart& start, CycleReport& rep);
void fill_distances(MPI_Comm comm, p8est_t* p, int cycle, std::size_t sample, CycleReport& rep);
void fill_accuracy(MPI_Comm comm, p8est_t* p, const std::vector<std::int32_t>& ids, const MeshStart& start,
                   CycleReport& rep);

// Calls fn(tree, quadrant) for every local quadrant in p4est order.
template <class F>
void for_each_local(p8est_t* p, F&& fn) {
  for (p4est_topidx_t t = p->first_local_tree; t <= p->last_local_tree; ++t) {
    p8est_tree_t* tree = p8est_tree_array_index(p->trees, t);
    for (std::size_t i = 0; i < tree->quadrants.elem_count; ++i)
      fn(t, p8est_quadrant_array_index(&tree->quadrants, i));
  }
}

}  // namespace hulk::p4est::detail
