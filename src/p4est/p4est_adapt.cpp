// The adapt of one cycle on the p8est forest and the adaptive strategy's cell budget: the same
// leaves as Forest::plan_adapt + adapt and trim_to_budget give the serial mesher.
#include <p8est_bits.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <stdexcept>

#include "hulk/mesh/criteria.hpp"
#include "p4est_internal.hpp"
#include "p4est_reduce.hpp"

namespace hulk::p4est::detail {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

std::uint64_t adapt_forest(p8est_t* p, Balance balance, bool any_coarsen, std::uint64_t& bytes, AdaptTimes& times) {
  Context& c = context(p);
  c.queries = c.refined = c.merged = 0;
  auto ta = Clock::now();
  // p4est's refine + balance give the serial plan's refinement: the coarsest balanced forest
  // that refines the flagged leaves is unique, and the serial ripple builds exactly that one.
  p8est_refine_ext(p, 0, c.max_level, refine_flagged, nullptr, replace_refined);
  auto tb = Clock::now();
  p8est_balance_ext(p, balance == Balance::Face ? P8EST_CONNECT_FACE : P8EST_CONNECT_FULL, nullptr, replace_refined);
  times.balance = since(tb);
  std::uint64_t ghosts = 0;
  if (any_coarsen) {
    ghosts = mark_unsafe_merges(p, balance, bytes);
    p8est_coarsen_ext(p, 0, 0, coarsen_flagged, nullptr, replace_coarsened);
  }
  times.refine = since(ta) - times.balance;
  return ghosts;
}

std::uint64_t count_adapted(p8est_t* p, Balance balance, bool any_coarsen, std::uint64_t& bytes) {
  Context& c = context(p);
  std::unique_ptr<p8est_t, void (*)(p8est_t*)> trial(p8est_copy(p, 1), p8est_destroy);
  trial->user_pointer = &c;
  const Context saved = c;
  c.classify = false;
  AdaptTimes t;
  adapt_forest(trial.get(), balance, any_coarsen, bytes, t);
  c = saved;
  return static_cast<std::uint64_t>(trial->global_num_quadrants);
}

namespace {

// Refinement candidates by priority (larger first), then disagreeing samples (more first); the
// serial order breaks the remaining ties by Morton index, which is rank order then local order.
struct Bucket {
  double priority = 0;
  std::uint64_t disagree = 0;
  bool operator<(const Bucket& o) const {
    if (priority != o.priority) return priority > o.priority;
    return disagree > o.disagree;
  }
};

}  // namespace

bool trim_refinement(MPI_Comm comm, p8est_t* p, Balance balance, bool any_coarsen, std::size_t max_cells,
                     std::uint64_t predicted, const CycleReport& report, std::uint64_t& bytes) {
  const Context& c = context(p);
  if (!c.tree_order_is_morton)
    throw std::logic_error("p4est: brick trees are not in Morton order; the budget's tie order would differ");
  auto share = [&](int m) {
    auto it = report.materials.find(m);
    return it == report.materials.end() || !has_target(it->second) ? 0.0 : it->second.misassigned_percent;
  };
  std::vector<QData*> cand;
  std::vector<Bucket> key;
  std::map<Bucket, std::uint64_t> local;
  for_each_local(p, [&](p4est_topidx_t, p8est_quadrant_t* q) {
    QData& d = data(q);
    if (d.flag != kRefine) return;
    cand.push_back(&d);
    key.push_back({std::max(share(d.material), share(d.other)), d.disagree});
    ++local[key.back()];
  });
  // The global histogram of buckets, identical on every rank.
  std::vector<Bucket> mine_keys;
  std::vector<std::uint64_t> mine_counts;
  for (auto& [b, n] : local) {
    mine_keys.push_back(b);
    mine_counts.push_back(n);
  }
  std::map<Bucket, std::uint64_t> hist;
  {
    int size = 1;
    MPI_Comm_size(comm, &size);
    int n = static_cast<int>(mine_keys.size());
    std::vector<int> counts(static_cast<std::size_t>(size)), displs(static_cast<std::size_t>(size));
    MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
    int total = 0;
    for (int r = 0; r < size; ++r) displs[static_cast<std::size_t>(r)] = total, total += counts[static_cast<std::size_t>(r)];
    std::vector<double> pr(static_cast<std::size_t>(total)), mine_pr;
    std::vector<std::uint64_t> dis(static_cast<std::size_t>(total)), cnt(static_cast<std::size_t>(total)), mine_dis;
    for (const Bucket& b : mine_keys) mine_pr.push_back(b.priority), mine_dis.push_back(b.disagree);
    MPI_Allgatherv(mine_pr.data(), n, MPI_DOUBLE, pr.data(), counts.data(), displs.data(), MPI_DOUBLE, comm);
    MPI_Allgatherv(mine_dis.data(), n, MPI_UINT64_T, dis.data(), counts.data(), displs.data(), MPI_UINT64_T, comm);
    MPI_Allgatherv(mine_counts.data(), n, MPI_UINT64_T, cnt.data(), counts.data(), displs.data(), MPI_UINT64_T, comm);
    for (int i = 0; i < total; ++i) hist[{pr[static_cast<std::size_t>(i)], dis[static_cast<std::size_t>(i)]}] += cnt[static_cast<std::size_t>(i)];
  }
  std::uint64_t refine_total = 0;
  for (auto& [b, n] : hist) refine_total += n;

  // Flags for the first `keep` candidates of the global order: whole buckets, then the first
  // ones of the boundary bucket in rank order.
  auto apply = [&](std::uint64_t keep) {
    std::uint64_t before = 0;
    Bucket edge{};
    bool has_edge = false;
    for (auto& [b, n] : hist) {
      if (keep > before && keep <= before + n) {
        edge = b;
        has_edge = true;
        break;
      }
      before += n;
    }
    std::uint64_t in_edge = 0, offset = 0;
    if (has_edge)
      for (const Bucket& k : key) in_edge += !(k < edge) && !(edge < k);
    MPI_Exscan(&in_edge, &offset, 1, MPI_UINT64_T, MPI_SUM, comm);
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    if (rank == 0) offset = 0;
    const std::uint64_t need = keep - before;
    for (std::size_t i = 0; i < cand.size(); ++i) {
      bool on = false;
      if (has_edge) {
        if (key[i] < edge) on = true;
        else if (!(edge < key[i])) on = offset++ < need;
      }
      cand[i]->flag = on ? kRefine : kKeep;
    }
  };

  apply(0);
  const std::uint64_t base = count_adapted(p, balance, any_coarsen, bytes);
  if (base >= max_cells || refine_total == 0) return false;
  double growth = std::max(1.0, double(predicted - base) / double(refine_total));
  std::uint64_t keep = std::min<std::uint64_t>(refine_total, static_cast<std::uint64_t>(double(max_cells - base) / growth));
  for (int attempt = 0; attempt < 8 && keep > 0; ++attempt) {
    apply(keep);
    predicted = count_adapted(p, balance, any_coarsen, bytes);
    if (predicted <= max_cells) return true;
    growth = std::max(1.0, double(predicted - base) / double(keep));
    keep = std::min<std::uint64_t>(keep - 1, static_cast<std::uint64_t>(0.95 * double(max_cells - base) / growth));
  }
  apply(0);
  return false;
}

}  // namespace hulk::p4est::detail
