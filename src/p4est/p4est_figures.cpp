// A cycle's report figures from the local leaves, reduced over the ranks. Counts and volumes
// are exact integer sums (equal to the serial figures whatever the rank count); the distance sum
// is a floating-point sum in rank order (equal to the serial mean up to rounding), over the
// same deterministic sample of interface cells as the serial mesher (mesh/distance_sample.hpp).
#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "hulk/mesh/accuracy.hpp"
#include "../mesh/distance_sample.hpp"
#include "p4est_internal.hpp"
#include "p4est_reduce.hpp"

namespace hulk::p4est::detail {

namespace {
std::size_t index_of(const std::vector<std::int32_t>& ids, std::int32_t m) {
  auto it = std::lower_bound(ids.begin(), ids.end(), m);
  if (it == ids.end() || *it != m) throw std::logic_error("p4est report: unknown material " + std::to_string(m));
  return static_cast<std::size_t>(it - ids.begin());
}
}  // namespace

void fill_forest_figures(MPI_Comm comm, p8est_t* p, const std::vector<std::int32_t>& ids, const Model& model,
                         const MeshStart& start, CycleReport& rep) {
  const Context& c = context(p);
  const std::size_t L = static_cast<std::size_t>(c.lattice_level), nm = ids.size();
  // Layout: cells per level (L+1), per material units and cells (2 nm), interface cells.
  std::vector<u128> sums(L + 1 + 2 * nm + 1, 0);
  std::vector<int> finest(nm, 0);
  for_each_local(p, [&](p4est_topidx_t, p8est_quadrant_t* q) {
    const QData& d = data(q);
    const std::size_t l = static_cast<std::size_t>(q->level), k = index_of(ids, d.material);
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
    if (cells) tally[ids[k]] = {sums[L + 1 + 2 * k], cells, finest[k]};
  }
  fill_material_figures(rep, tally, c.geometry->lattice_spacing(), c.lattice_level, model, start);
  rep.interface_cells = static_cast<std::size_t>(sums.back());
}

void fill_distances(MPI_Comm comm, p8est_t* p, int cycle, std::size_t sample, CycleReport& rep) {
  const Context& c = context(p);
  // Same cell, same material as last cycle (the leaf is not new): the same distance.
  auto known = [](const QData& d) { return !d.fresh && d.distance >= 0 && std::isfinite(d.distance); };
  std::uint64_t counts[2] = {0, 0};  // interface cells, kept
  for_each_local(p, [&](p4est_topidx_t, p8est_quadrant_t* q) {
    QData& d = data(q);
    if (!d.differs) {
      d.distance = -1;
      return;
    }
    ++counts[0];
    if (known(d)) ++counts[1];
  });
  sum_over_ranks(comm, counts, 2);
  // The serial rule on the global count: the same cells are sampled on every rank count.
  const mesh_detail::SampleRule rule = mesh_detail::sample_rule(counts[0] - counts[1], sample);
  std::vector<std::optional<Vec3>> hints;
  double sums[3] = {0, 0, 0};      // kept, searched, searched squared
  std::uint64_t searched = 0;
  double max = 0;
  for_each_local(p, [&](p4est_topidx_t t, p8est_quadrant_t* q) {
    QData& d = data(q);
    if (!d.differs) return;
    if (known(d)) {
      sums[0] += d.distance;
    } else {
      const Octant o = octant_of(c, t, q);
      if (!rule.takes(o, cycle)) {
        d.distance = -1;  // not searched: unknown next cycle too
        return;
      }
      d.distance = c.model->nearest_surface_point(d.material, octant_centre(*c.geometry, o), hints, 0xFFFFFFFFu,
                                                  nullptr).distance;
      sums[1] += d.distance;
      sums[2] += d.distance * d.distance;
      ++searched;
    }
    max = std::max(max, d.distance);
  });
  double global[3] = {0, 0, 0};
  MPI_Allreduce(sums, global, 3, MPI_DOUBLE, MPI_SUM, comm);
  sum_over_ranks(comm, &searched, 1);
  mesh_detail::DistanceSums s;
  s.cells = counts[0];
  s.kept = counts[1];
  s.searched = searched;
  s.kept_sum = global[0];
  s.searched_sum = global[1];
  s.searched_sq = global[2];
  s.max = max_over_ranks(comm, max);
  mesh_detail::store_distances(rep, mesh_detail::estimate(s, !rule.all), s.kept, s.searched);
}

void cache_samples(QData& d, const LeafSamples& s) {
  d.sampled = 1;
  d.cut = s.cut;
  d.disagree = s.disagree;
  d.after_refine = s.after_refine;
  d.other = s.other;
  d.own_delta = 0;
  if (s.wrong.size() > QData::kInline) {
    d.wrong_n = QData::kManyWrong;
    return;
  }
  d.wrong_n = static_cast<std::uint8_t>(s.wrong.size());
  for (std::size_t i = 0; i < s.wrong.size(); ++i) {
    d.wrong_material[i] = s.wrong[i].first;
    d.wrong_count[i] = s.wrong[i].second;
    d.wrong_delta[i] = 0;
  }
  // The lookahead's materials are the samples' true ones: the leaf's own or one of `wrong`.
  for (const auto& [m, v] : s.refine_delta) {
    std::size_t i = 0;
    while (i < s.wrong.size() && s.wrong[i].first != m) ++i;
    if (i < s.wrong.size()) d.wrong_delta[i] = v;
    else if (m == d.material) d.own_delta = v;
    else throw std::logic_error("p4est: a lookahead material that no sample has");
  }
}

void leaf_samples(const Context& c, p4est_topidx_t t, const p8est_quadrant_t* q, LeafSamples& out) {
  const QData& d = data(q);
  if (!d.sampled || d.wrong_n == QData::kManyWrong) {
    c.sampler->sample(octant_box(*c.geometry, octant_of(c, t, q)), d.material, out);
    return;
  }
  out.cut = d.cut;
  out.disagree = d.disagree;
  out.other = d.other;
  out.after_refine = d.after_refine;
  out.wrong.clear();
  out.refine_delta.clear();
  if (d.own_delta) out.refine_delta.emplace_back(d.material, d.own_delta);
  for (int i = 0; i < d.wrong_n; ++i) {
    out.wrong.emplace_back(d.wrong_material[i], d.wrong_count[i]);
    if (d.wrong_delta[i]) out.refine_delta.emplace_back(d.wrong_material[i], d.wrong_delta[i]);
  }
}

void fill_accuracy(MPI_Comm comm, p8est_t* p, const std::vector<std::int32_t>& ids, const MeshStart& start,
                   CycleReport& rep) {
  const Context& c = context(p);
  const int s = c.samples_per_axis;
  const std::size_t nm = ids.size();
  // Layout: wrongly-in units per material, wrongly-out units per material, total, cut cells.
  std::vector<u128> sums(2 * nm + 2, 0);
  LeafSamples leaf;
  for_each_local(p, [&](p4est_topidx_t t, p8est_quadrant_t* q) {
    QData& d = data(q);
    const u128 e = c.geometry->edge(q->level), w = e * e * e;
    auto add = [&](std::int32_t truth_material, std::uint16_t count) {
      sums[index_of(ids, d.material)] += w * count;
      sums[nm + index_of(ids, truth_material)] += w * count;
      sums[2 * nm] += w * count;
    };
    // An unchanged leaf has the same box and material, so the same samples.
    if (d.fresh || !d.sampled || d.wrong_n == QData::kManyWrong) {
      c.sampler->sample(octant_box(*c.geometry, octant_of(c, t, q)), d.material, leaf);
      cache_samples(d, leaf);
      for (const auto& [tm, n] : leaf.wrong) add(tm, n);
    } else {
      for (int i = 0; i < d.wrong_n; ++i) add(d.wrong_material[i], d.wrong_count[i]);
    }
    sums[2 * nm + 1] += d.cut;
  });
  sums = sum_over_ranks(comm, sums);
  AccuracyEstimate est;
  est.samples_per_axis = s;
  est.cut_cells = static_cast<std::size_t>(sums[2 * nm + 1]);
  const Vec3 h = c.geometry->lattice_spacing();
  const double unit = h.x * h.y * h.z / static_cast<double>(s * s * s);
  auto volume = [&](u128 u) { return static_cast<double>(static_cast<long double>(u) * unit); };
  for (std::size_t k = 0; k < nm; ++k) {
    if (sums[k]) est.per_material[ids[k]].wrongly_in = volume(sums[k]);
    if (sums[nm + k]) est.per_material[ids[k]].wrongly_out = volume(sums[nm + k]);
  }
  est.misassigned = volume(sums[2 * nm]);
  add_accuracy_figures(rep, est, start.box.volume());
}

}  // namespace hulk::p4est::detail
