// The adaptive strategy's selection by need and its cell budget on the distributed forest. Both
// are greedy passes over every refine candidate of the forest in leaf order (running sums, stable
// sorts), so the candidates are gathered to every rank and the serial functions run on the whole
// list there: the same decisions as the serial mesher, at O(candidates) bytes per cycle.
#include <array>
#include <climits>
#include <cstring>
#include <stdexcept>

#include "p4est_internal.hpp"
#include "p4est_reduce.hpp"

namespace hulk::p4est::detail {

namespace {

// Record layout: material, other (i32), level (u8), disagree, after_refine (u16), wrong and
// refine_delta counts (u8), then (material i32, count u16) and (material i32, delta i32) pairs.
template <class T>
void put(std::vector<char>& b, T v) {
  const std::size_t at = b.size();
  b.resize(at + sizeof v);
  std::memcpy(b.data() + at, &v, sizeof v);
}
template <class T>
T get(const char*& p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  p += sizeof v;
  return v;
}

void pack(std::vector<char>& b, int level, const LeafSamples& s, std::int32_t material) {
  if (s.wrong.size() > 255 || s.refine_delta.size() > 255)
    throw std::logic_error("p4est: more than 255 materials in one leaf's samples");
  put<std::int32_t>(b, material);
  put<std::int32_t>(b, s.other);
  put<std::uint8_t>(b, static_cast<std::uint8_t>(level));
  put<std::uint16_t>(b, s.disagree);
  put<std::uint16_t>(b, s.after_refine);
  put<std::uint8_t>(b, static_cast<std::uint8_t>(s.wrong.size()));
  put<std::uint8_t>(b, static_cast<std::uint8_t>(s.refine_delta.size()));
  for (const auto& [m, c] : s.wrong) put<std::int32_t>(b, m), put<std::uint16_t>(b, c);
  for (const auto& [m, d] : s.refine_delta) put<std::int32_t>(b, m), put<std::int32_t>(b, d);
}

// The record's tallies are appended to `wrong` and `delta`; their counts go to `counts` (the
// candidate's spans are set once every record is unpacked and the stores no longer move).
Candidate unpack(const char*& p, const Forest& g, std::vector<std::pair<std::int32_t, std::uint16_t>>& wrong,
                 std::vector<std::pair<std::int32_t, std::int32_t>>& delta, std::array<std::uint8_t, 2>& counts) {
  Candidate c;
  c.material = get<std::int32_t>(p);
  c.other = get<std::int32_t>(p);
  c.edge = static_cast<std::uint32_t>(g.edge(get<std::uint8_t>(p)));
  c.disagree = get<std::uint16_t>(p);
  c.after_refine = get<std::uint16_t>(p);
  counts = {get<std::uint8_t>(p), get<std::uint8_t>(p)};
  for (int i = 0; i < counts[0]; ++i) {
    const auto m = get<std::int32_t>(p);
    wrong.emplace_back(m, get<std::uint16_t>(p));
  }
  for (int i = 0; i < counts[1]; ++i) {
    const auto m = get<std::int32_t>(p);
    delta.emplace_back(m, get<std::int32_t>(p));
  }
  return c;
}

}  // namespace

RefineCandidates::RefineCandidates(MPI_Comm comm, p8est_t* p) {
  const Context& c = context(p);
  // Rank order is the serial leaf order only when the brick's trees are in Morton order.
  if (!c.tree_order_is_morton)
    throw std::logic_error("p4est: brick trees are not in Morton order; the candidates' order would differ");
  std::vector<char> mine;
  LeafSamples s;
  std::size_t n_leaf = 0;
  for_each_local(p, [&](p4est_topidx_t t, p8est_quadrant_t* q) {
    const std::size_t leaf = n_leaf++;
    if (data(q).flag != kRefine) return;
    leaf_samples(c, t, q, s);
    pack(mine, q->level, s, data(q).material);
    local_leaf_.push_back(leaf);
  });
  int size = 1, rank = 0;
  MPI_Comm_size(comm, &size);
  MPI_Comm_rank(comm, &rank);
  if (mine.size() > static_cast<std::size_t>(INT_MAX))
    throw std::runtime_error("p4est: a rank's refine candidates exceed 2 GiB (MPI int counts)");
  const int n = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size)), displs(static_cast<std::size_t>(size));
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  std::size_t total = 0;
  for (int r = 0; r < size; ++r) {
    if (total > static_cast<std::size_t>(INT_MAX))
      throw std::runtime_error("p4est: the refine candidates exceed 2 GiB (MPI int displacements)");
    displs[static_cast<std::size_t>(r)] = static_cast<int>(total);
    total += static_cast<std::size_t>(counts[static_cast<std::size_t>(r)]);
  }
  std::vector<char> buf(total);
  MPI_Allgatherv(mine.data(), n, MPI_BYTE, buf.data(), counts.data(), displs.data(), MPI_BYTE, comm);
  fig_.bytes = total;
  const char* at = buf.data();
  std::vector<std::array<std::uint8_t, 2>> tallies;
  for (int r = 0; r < size; ++r) {
    if (r == rank) offset_ = all_.size();
    const char* end = buf.data() + displs[static_cast<std::size_t>(r)] + counts[static_cast<std::size_t>(r)];
    while (at < end) all_.push_back(unpack(at, *c.geometry, wrong_, delta_, tallies.emplace_back()));
  }
  std::size_t w = 0, d = 0;
  for (std::size_t k = 0; k < all_.size(); ++k) {
    all_[k].wrong = std::span(wrong_).subspan(w, tallies[k][0]);
    all_[k].refine_delta = std::span(delta_).subspan(d, tallies[k][1]);
    w += tallies[k][0];
    d += tallies[k][1];
  }
  if (all_.size() - offset_ < local_leaf_.size()) throw std::logic_error("p4est: candidate records lost");
  fig_.candidates = fig_.selected = fig_.refine = all_.size();
  index_.resize(all_.size());
  for (std::size_t i = 0; i < index_.size(); ++i) index_[i] = i;
}

void RefineCandidates::apply(p8est_t* p, std::size_t keep_first, const std::vector<std::uint32_t>* order) const {
  // on[k]: remaining candidate k keeps its flag (the first keep_first of `order`, or all).
  std::vector<std::uint8_t> on(all_.size(), order ? 0 : 1);
  if (order)
    for (std::size_t i = 0; i < keep_first && i < order->size(); ++i) on[(*order)[i]] = 1;
  std::vector<std::int8_t> flag(local_leaf_.size(), kKeep);
  for (std::size_t k = 0; k < all_.size(); ++k) {
    const std::size_t g = index_[k];
    if (g >= offset_ && g < offset_ + local_leaf_.size()) flag[g - offset_] = on[k] ? kRefine : kKeep;
  }
  std::size_t leaf = 0, next = 0;
  for_each_local(p, [&](p4est_topidx_t, p8est_quadrant_t* q) {
    if (next < local_leaf_.size() && local_leaf_[next] == leaf) data(q).flag = flag[next++];
    ++leaf;
  });
}

void RefineCandidates::select(p8est_t* p, const CycleReport& report, const AccuracyTargets& targets) {
  const Context& c = context(p);
  const std::vector<std::uint8_t> take =
      select_by_need(all_, c.geometry->lattice_spacing(), c.samples_per_axis, report, targets);
  std::size_t k = 0;
  for (std::size_t i = 0; i < all_.size(); ++i)
    if (take[i]) {
      if (k != i) {
        all_[k] = std::move(all_[i]);
        index_[k] = index_[i];
      }
      ++k;
    }
  all_.resize(k);
  index_.resize(k);
  fig_.selected = fig_.refine = k;
  apply(p, 0, nullptr);
}

bool RefineCandidates::trim(p8est_t* p, Balance balance, bool any_coarsen, std::size_t max_cells,
                            std::uint64_t predicted, const CycleReport& report, std::uint64_t& ghost_bytes) {
  const std::vector<std::uint32_t> order = budget_order(all_, report);
  // Every rank runs the same search on the same figures, so the collective counts stay in step.
  auto count = [&](std::size_t keep) {
    apply(p, keep, &order);
    return static_cast<std::size_t>(count_adapted(p, balance, any_coarsen, ghost_bytes));
  };
  bool fits = true;
  const std::size_t keep = budget_keep(all_.size(), predicted, max_cells, count, fits);
  apply(p, keep, &order);
  fig_.refine = keep;
  return fits;
}

}  // namespace hulk::p4est::detail
