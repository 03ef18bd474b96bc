// The refinement cycles on a p8est forest: per cycle the face-neighbour test (ghost layer +
// p8est_iterate), the serial criteria per leaf (adaptive: then the serial selection by need and
// budget on the refine candidates gathered to every rank), p8est_refine + p8est_balance, the
// merge test, p8est_coarsen, p8est_partition; the report reduced over ranks with exact sums.
#include <p8est_bits.h>
#include <p8est_connectivity.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

#include "hulk/common/error.hpp"
#include "hulk/mesh/criteria.hpp"
#include "hulk/mesh/mesh_start.hpp"
#include "hulk/mesh/warnings.hpp"
#include "p4est_internal.hpp"
#include "p4est_reduce.hpp"

namespace hulk::p4est {

using namespace detail;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct ForestHolder {
  p8est_connectivity_t* conn = nullptr;
  p8est_t* p = nullptr;
  ~ForestHolder() {
    if (p) p8est_destroy(p);
    if (conn) p8est_connectivity_destroy(conn);
  }
};

// Materials that can occur, in a fixed order for the reductions.
std::vector<std::int32_t> material_ids(const Model& model) {
  std::vector<std::int32_t> ids;
  for (const auto& [m, name] : model.material_names()) ids.push_back(m);
  ids.push_back(model.background());
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

// --max-memory per rank: a rank's prediction counts the leaves it holds; rank 0, when it gathers
// (it then rebuilds the serial forest and its mesh), every leaf. Collective: all ranks refuse.
void check_rank_memory(MPI_Comm comm, const p8est_t* p, const MeshOptions& opt, bool gather, int cycle) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  const auto leaves = static_cast<std::uint64_t>(gather && rank == 0 ? p->global_num_quadrants : p->local_num_quadrants);
  std::string msg;
  try {
    check_leaf_count(leaves, opt, "cycle " + std::to_string(cycle) + " on rank " + std::to_string(rank));
  } catch (const InputError& e) {
    msg = e.what();
  }
  // Every rank throws the first failing rank's message, so whichever prints before the abort says why.
  int first = msg.empty() ? std::numeric_limits<int>::max() : rank, lowest = 0;
  MPI_Allreduce(&first, &lowest, 1, MPI_INT, MPI_MIN, comm);
  if (lowest == std::numeric_limits<int>::max()) return;
  int length = static_cast<int>(msg.size());
  MPI_Bcast(&length, 1, MPI_INT, lowest, comm);
  msg.resize(static_cast<std::size_t>(length));
  MPI_Bcast(msg.data(), length, MPI_CHAR, lowest, comm);
  throw InputError(msg);
}

}  // namespace

Session::Session(MPI_Comm comm) {
  sc_init(comm, 0, 0, nullptr, SC_LP_SILENT);
  p4est_init(nullptr, SC_LP_SILENT);
}
Session::~Session() { sc_finalize(); }

DistributedResult run_mesher_p4est(MPI_Comm comm, const Model& model, const MeshOptions& opt, bool gather,
                                   const ProgressFn& progress) {
  check_mesh_options(opt);
  DistributedResult out;
  MeshResult& res = out.result;
  const MeshStart start = plan_mesh_start(model, opt, res);
  if (start.max_level > P8EST_QMAXLEVEL)
    throw InputError("--max-level " + std::to_string(start.max_level) + " is above p4est's finest level " +
                     std::to_string(P8EST_QMAXLEVEL));
  if (opt.samples_per_axis < 1 || opt.samples_per_axis > 16)
    throw ModelError("misassigned-volume samples per axis must be in 1..16");
  const bool uniform = opt.strategy == Strategy::Uniform, adaptive = start.adaptive;
  const std::vector<std::int32_t> ids = material_ids(model);
  const Forest geometry(start.box, start.roots[0], start.roots[1], start.roots[2], start.max_level);

  Context ctx;
  ctx.model = &model;
  ctx.geometry = &geometry;
  ctx.lattice_level = start.max_level;
  ctx.max_level = start.max_level;
  ctx.samples_per_axis = opt.samples_per_axis;
  LeafSampler sampler(model, opt.samples_per_axis);
  ctx.sampler = &sampler;
  ForestHolder h;
  h.conn = p8est_connectivity_new_brick(start.roots[0], start.roots[1], start.roots[2], 0, 0, 0);
  ctx.tree_anchor.resize(static_cast<std::size_t>(h.conn->num_trees));
  for (p4est_topidx_t t = 0; t < h.conn->num_trees; ++t) {
    const double* v = h.conn->vertices + 3 * h.conn->tree_to_vertex[P8EST_CHILDREN * t];
    for (int a = 0; a < 3; ++a)
      ctx.tree_anchor[static_cast<std::size_t>(t)][a] = static_cast<std::uint32_t>(std::lround(v[a])) << start.max_level;
  }
  ctx.tree_order_is_morton = true;
  for (std::size_t t = 1; t < ctx.tree_anchor.size(); ++t) {
    const auto &a = ctx.tree_anchor[t - 1], &b = ctx.tree_anchor[t];
    if (!morton_less(a[0], a[1], a[2], b[0], b[1], b[2])) ctx.tree_order_is_morton = false;
  }

  auto t0 = Clock::now();
  h.p = p8est_new_ext(comm, h.conn, 0, start.initial_refinement, 1, sizeof(QData), nullptr, &ctx);
  p8est_partition(h.p, 1, nullptr);  // families on one rank, so they can merge
  for_each_local(h.p, [&](p4est_topidx_t t, p8est_quadrant_t* q) {
    QData d;
    d.material = model.material_at(octant_centre(geometry, octant_of(ctx, t, q)));
    data(q) = d;
  });
  std::uint64_t queries = sum_over_ranks(comm, std::uint64_t(h.p->local_num_quadrants));
  double classify_time = max_over_ranks(comm, since(t0));
  res.stop_reason = "cycles";
  CycleTraffic traffic;

  for (int cycle = 0;; ++cycle) {
    auto tc = Clock::now();
    out.peak_local_cells = std::max(out.peak_local_cells, static_cast<std::size_t>(h.p->local_num_quadrants));
    CycleReport rep;
    rep.cycle = cycle;
    rep.queries = queries;
    rep.times.classify = classify_time;

    auto tf = Clock::now();
    std::uint64_t ghost_bytes = 0;
    std::uint64_t ghosts = mark_differs(h.p, ghost_bytes);
    rep.times.flag = since(tf);

    auto tr = Clock::now();
    fill_forest_figures(comm, h.p, ids, model, start, rep);
    rep.inherited = rep.cells - rep.queries;
    fill_distances(comm, h.p, cycle, opt.distance_sample, rep);
    rep.times.report = since(tr);
    auto tacc = Clock::now();
    fill_accuracy(comm, h.p, ids, start, rep);
    rep.times.accuracy = since(tacc);

    bool last = cycle == start.cycles;
    if (!last && adaptive && all_within_targets(rep, opt.targets)) {
      last = true;
      res.stop_reason = "targets met";
    }
    bool over_budget = false;
    if (!last) {
      tf = Clock::now();
      const bool mean_ok = mean_within(rep, opt.targets);
      auto ok = [&](int m) { return material_within(rep, opt.targets, mean_ok, m); };
      // refine, coarsen, eps stopped, at max level, coarsen candidates
      std::uint64_t counts[5] = {0, 0, 0, 0, 0};
      for_each_local(h.p, [&](p4est_topidx_t t, p8est_quadrant_t* q) {
        QData& d = data(q);
        const Octant o = octant_of(ctx, t, q);
        const Vec3 centre = octant_centre(geometry, o);
        if (adaptive) {
          const AdaptiveLeafFlag lf = adaptive_leaf_flag(model, d.cut, d.disagree, d.material, o.level, centre,
                                                         ok(d.material), ok(d.other), start.eps_squared, start.max_level);
          d.flag = lf.flag;
          counts[2] += lf.eps_stopped;
          counts[3] += lf.at_max_level;
        } else {
          const LeafFlag lf = paper_leaf_flag(model, d.differs, o.level, d.material, centre, start.eps_squared,
                                              start.max_level, uniform);
          d.flag = lf.flag;
          counts[2] += lf.eps_stopped;
        }
        d.fresh = 0;
        counts[0] += d.flag == kRefine;
        counts[1] += d.flag == kCoarsen;
        counts[4] += d.flag == kCoarsen && o.level > 0;
      });
      sum_over_ranks(comm, counts, 5);
      rep.flagged_refine = counts[0];
      rep.flagged_coarsen = counts[1];
      rep.eps_stopped = counts[2];
      rep.at_max_level = counts[3];
      std::optional<RefineCandidates> cand;
      if (adaptive) {
        cand.emplace(comm, h.p);
        cand->select(h.p, rep, opt.targets);
        rep.flagged_refine = cand->figures().refine;
        traffic.candidates = cand->figures().candidates;
        traffic.selected = cand->figures().selected;
        traffic.candidate_bytes = cand->figures().bytes;
      }
      rep.times.flag += since(tf);
      const bool any_coarsen = counts[4] > 0;
      // With no refinement the count cannot grow past the budget, so this is decided as the
      // serial mesher decides it after its budget check.
      if (adaptive && rep.flagged_refine == 0 && rep.at_max_level > 0) {
        last = true;
        res.stop_reason = "max-level";
      } else {
        std::unique_ptr<p8est_t, void (*)(p8est_t*)> backup(nullptr, p8est_destroy);
        if (start.max_cells) {
          backup.reset(p8est_copy(h.p, 1));
          backup->user_pointer = &ctx;
        }
        AdaptTimes at;
        ghosts += adapt_forest(h.p, opt.balance, any_coarsen, ghost_bytes, at);
        const std::uint64_t predicted = static_cast<std::uint64_t>(h.p->global_num_quadrants);
        if (start.max_cells && predicted > start.max_cells) {
          // The serial mesher plans before it builds: go back to the planned-from forest.
          p8est_destroy(h.p);
          h.p = backup.release();
          over_budget = true;
          if (adaptive) {
            auto tb = Clock::now();
            const bool fits =
                cand->trim(h.p, opt.balance, any_coarsen, start.max_cells, predicted, rep, ghost_bytes);
            rep.flagged_refine = cand->figures().refine;
            at.balance += since(tb);
            if (fits) {
              over_budget = false;
              AdaptTimes again;
              ghosts += adapt_forest(h.p, opt.balance, any_coarsen, ghost_bytes, again);
              at.balance += again.balance;
              at.refine += again.refine;
            }
          }
        }
        rep.times.balance = at.balance;
        rep.times.refine = at.refine;
      }
    }
    traffic.ghost_quadrants = sum_over_ranks(comm, ghosts);
    traffic.ghost_bytes = sum_over_ranks(comm, ghost_bytes);
    rep.times.flag = max_over_ranks(comm, rep.times.flag);
    rep.times.balance = max_over_ranks(comm, rep.times.balance);
    rep.times.refine = max_over_ranks(comm, rep.times.refine);
    rep.times.report = max_over_ranks(comm, rep.times.report);
    rep.times.accuracy = max_over_ranks(comm, rep.times.accuracy);
    rep.seconds = max_over_ranks(comm, since(tc)) + classify_time;
    if (last || over_budget) {
      if (over_budget) res.stop_reason = "max-cells";
      res.cycles.push_back(rep);
      out.traffic.push_back(traffic);
      if (progress) progress(rep);
      break;
    }
    std::uint64_t changed[2] = {ctx.refined + ctx.merged, ctx.queries};
    sum_over_ranks(comm, changed, 2);
    res.cycles.push_back(rep);
    if (progress) progress(rep);
    if (changed[0] == 0) {
      out.traffic.push_back(traffic);
      res.stop_reason = "no change";
      break;
    }
    t0 = Clock::now();
    const p4est_gloidx_t shipped = p8est_partition_ext(h.p, 1, nullptr);
    traffic.shipped_quadrants = static_cast<std::uint64_t>(shipped);
    traffic.shipped_bytes = traffic.shipped_quadrants * (sizeof(p8est_quadrant_t) + sizeof(QData));
    out.traffic.push_back(traffic);
    traffic = CycleTraffic{};
    queries = changed[1];
    classify_time = max_over_ranks(comm, since(t0));  // the partition; classification ran in the adapt
    if (opt.max_memory) check_rank_memory(comm, h.p, opt, gather, cycle + 1);
  }

  for_each_local(h.p, [&](p4est_topidx_t t, p8est_quadrant_t* q) {
    const Octant o = octant_of(ctx, t, q);
    out.local.push_back({o.x, o.y, o.z, data(q).material, o.level});
  });
  out.peak_local_cells = std::max(out.peak_local_cells, out.local.size());
  out.global_cells = static_cast<std::uint64_t>(h.p->global_num_quadrants);
  if (gather) {
    std::vector<LeafRecord> all = gather_to_root(comm, out.local, out.traffic.back().gather_bytes);
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    if (rank == 0)
      res.forest = forest_from_leaves(start.box, start.roots, start.max_level, opt.balance, all, res.material);
  }
  res.warnings = accuracy_warnings(res);
  return out;
}

}  // namespace hulk::p4est
