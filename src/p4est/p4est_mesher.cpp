// The refinement cycles on a p8est forest: per cycle the face-neighbour test (ghost layer +
// p8est_iterate), the serial criteria per leaf, p8est_refine + p8est_balance, the merge test,
// p8est_coarsen, p8est_partition; the report reduced over ranks with exact integer sums.
#include <p8est_bits.h>
#include <p8est_connectivity.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "hulk/common/error.hpp"
#include "hulk/mesh/criteria.hpp"
#include "hulk/mesh/mesh_start.hpp"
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

// The cycle report's forest figures (cells, levels, materials, interface cells), reduced.
void fill_forest_figures(MPI_Comm comm, p8est_t* p, const Context& c, const std::vector<std::int32_t>& ids,
                         const Model& model, const MeshStart& start, CycleReport& rep) {
  const std::size_t L = static_cast<std::size_t>(c.lattice_level), nm = ids.size();
  // Layout: cells per level (L+1), per material units and cells (2 nm), interface cells.
  std::vector<u128> sums(L + 1 + 2 * nm + 1, 0);
  std::vector<int> finest(nm, 0);
  auto index = [&](std::int32_t m) {
    auto it = std::lower_bound(ids.begin(), ids.end(), m);
    if (it == ids.end() || *it != m) throw std::logic_error("p4est report: unknown material " + std::to_string(m));
    return static_cast<std::size_t>(it - ids.begin());
  };
  for_each_local(p, [&](p4est_topidx_t, p8est_quadrant_t* q) {
    const QData& d = data(q);
    const std::size_t l = static_cast<std::size_t>(q->level), k = index(d.material);
    ++sums[l];
    const u128 e = c.geometry->edge(q->level);
    sums[L + 1 + 2 * k] += e * e * e;
    ++sums[L + 2 + 2 * k];
    finest[k] = std::max(finest[k], int(q->level));
    sums.back() += d.differs;
  });
  sums = sum_over_ranks(comm, sums);
  finest = max_over_ranks(comm, finest);
  rep.cells = 0;
  rep.cells_per_level.assign(L + 1, 0);
  for (std::size_t l = 0; l <= L; ++l) {
    rep.cells_per_level[l] = static_cast<std::size_t>(sums[l]);
    rep.cells += rep.cells_per_level[l];
  }
  while (rep.cells_per_level.size() > 1 && rep.cells_per_level.back() == 0) rep.cells_per_level.pop_back();
  std::map<int, MaterialTally> tally;
  for (std::size_t k = 0; k < nm; ++k) {
    const std::size_t cells = static_cast<std::size_t>(sums[L + 2 + 2 * k]);
    if (cells == 0) continue;
    tally[ids[k]] = {sums[L + 1 + 2 * k], cells, finest[k]};
  }
  fill_material_figures(rep, tally, c.geometry->lattice_spacing(), c.lattice_level, model, start);
  rep.interface_cells = static_cast<std::size_t>(sums.back());
}

}  // namespace

Session::Session(MPI_Comm comm) {
  sc_init(comm, 0, 0, nullptr, SC_LP_SILENT);
  p4est_init(nullptr, SC_LP_SILENT);
}
Session::~Session() { sc_finalize(); }

DistributedResult run_mesher_p4est(MPI_Comm comm, const Model& model, const MeshOptions& opt, bool gather,
                                   const ProgressFn& progress) {
  if (opt.strategy == Strategy::Adaptive)
    throw InputError("--strategy adaptive is not available under MPI yet; give --strategy paper or uniform");
  check_mesh_options(opt);
  DistributedResult out;
  MeshResult& res = out.result;
  const MeshStart start = plan_mesh_start(model, opt, res);
  if (start.max_level > P8EST_QMAXLEVEL)
    throw InputError("--max-level " + std::to_string(start.max_level) + " is above p4est's finest level " +
                     std::to_string(P8EST_QMAXLEVEL));
  const bool uniform = opt.strategy == Strategy::Uniform;
  const std::vector<std::int32_t> ids = material_ids(model);
  const Forest geometry(start.box, start.roots[0], start.roots[1], start.roots[2], start.max_level);

  Context ctx;
  ctx.model = &model;
  ctx.geometry = &geometry;
  ctx.lattice_level = start.max_level;
  ctx.max_level = start.max_level;
  ForestHolder h;
  h.conn = p8est_connectivity_new_brick(start.roots[0], start.roots[1], start.roots[2], 0, 0, 0);
  ctx.tree_anchor.resize(static_cast<std::size_t>(h.conn->num_trees));
  for (p4est_topidx_t t = 0; t < h.conn->num_trees; ++t) {
    const double* v = h.conn->vertices + 3 * h.conn->tree_to_vertex[P8EST_CHILDREN * t];
    for (int a = 0; a < 3; ++a)
      ctx.tree_anchor[static_cast<std::size_t>(t)][a] = static_cast<std::uint32_t>(std::lround(v[a])) << start.max_level;
  }
  const p8est_connect_type_t btype = opt.balance == Balance::Face ? P8EST_CONNECT_FACE : P8EST_CONNECT_FULL;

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
    fill_forest_figures(comm, h.p, ctx, ids, model, start, rep);
    rep.inherited = rep.cells - rep.queries;
    // Not computed under MPI: interface distances and the misassigned-volume estimate.
    rep.mean_interface_distance = rep.max_interface_distance = std::nan("");
    rep.misassigned_box_percent = std::nan("");
    for (auto& [m, fig] : rep.materials)
      fig.wrongly_in_percent = fig.wrongly_out_percent = fig.misassigned_percent = std::nan("");
    rep.times.report = since(tr);

    const bool last = cycle == start.cycles;
    bool over_budget = false;
    std::unique_ptr<p8est_t, void (*)(p8est_t*)> backup(nullptr, p8est_destroy);
    if (!last) {
      tf = Clock::now();
      std::uint64_t counts[4] = {0, 0, 0, 0};  // refine, coarsen, eps stopped, coarsen candidates
      for_each_local(h.p, [&](p4est_topidx_t t, p8est_quadrant_t* q) {
        QData& d = data(q);
        const Octant o = octant_of(ctx, t, q);
        const LeafFlag lf = paper_leaf_flag(model, d.differs, o.level, d.material, octant_centre(geometry, o),
                                            start.eps_squared, start.max_level, uniform);
        d.flag = lf.flag;
        d.fresh = 0;
        counts[0] += lf.flag == kRefine;
        counts[1] += lf.flag == kCoarsen;
        counts[2] += lf.eps_stopped;
        counts[3] += lf.flag == kCoarsen && o.level > 0;
      });
      sum_over_ranks(comm, counts, 4);
      rep.flagged_refine = counts[0];
      rep.flagged_coarsen = counts[1];
      rep.eps_stopped = counts[2];
      rep.times.flag += since(tf);

      // The adapt: p4est's refine + balance give the serial plan's refinement (the coarsest
      // balanced forest refining the flagged leaves is unique); merges follow the serial test.
      if (start.max_cells) {
        backup.reset(p8est_copy(h.p, 1));
        backup->user_pointer = &ctx;
      }
      auto ta = Clock::now();
      ctx.queries = ctx.refined = ctx.merged = 0;
      p8est_refine_ext(h.p, 0, start.max_level, refine_flagged, nullptr, replace_refined);
      auto tb = Clock::now();
      p8est_balance_ext(h.p, btype, nullptr, replace_refined);
      rep.times.balance = since(tb);
      if (counts[3]) {
        ghosts += mark_unsafe_merges(h.p, opt.balance, ghost_bytes);
        p8est_coarsen_ext(h.p, 0, 0, coarsen_flagged, nullptr, replace_coarsened);
      }
      rep.times.refine = since(ta) - rep.times.balance;
      over_budget = start.max_cells && static_cast<std::uint64_t>(h.p->global_num_quadrants) > start.max_cells;
    }
    traffic.ghost_quadrants = sum_over_ranks(comm, ghosts);
    traffic.ghost_bytes = sum_over_ranks(comm, ghost_bytes);
    rep.times.flag = max_over_ranks(comm, rep.times.flag);
    rep.times.balance = max_over_ranks(comm, rep.times.balance);
    rep.times.refine = max_over_ranks(comm, rep.times.refine);
    rep.times.report = max_over_ranks(comm, rep.times.report);
    rep.seconds = max_over_ranks(comm, since(tc)) + classify_time;
    if (last || over_budget) {
      if (over_budget) {  // the serial mesher stops before building this forest
        p8est_destroy(h.p);
        h.p = backup.release();
        res.stop_reason = "max-cells";
      }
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
  return out;
}

}  // namespace hulk::p4est
