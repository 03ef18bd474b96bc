#include "interface_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hulk/common/parallel.hpp"

namespace hulk::mesh_detail {

DistanceFigures InterfaceDistances::update(const Forest& f, const std::vector<std::int32_t>& mat,
                                           const std::vector<std::uint8_t>& interface_cell,
                                           const std::vector<Provenance>* from, const Model& model,
                                           int cycle, std::size_t sample, unsigned threads) {
  std::vector<std::uint32_t> ids;  // Morton order keeps consecutive searches close
  for (std::size_t n = 0; n < f.size(); ++n)
    if (interface_cell[n]) ids.push_back(static_cast<std::uint32_t>(n));
  const bool linked = from && from->size() == f.size();
  // The previous cycle's nearest point of the cell this one came from, if it was computed.
  auto old_of = [&](std::uint32_t n) -> const Nearest* {
    if (!linked) return nullptr;
    const std::uint32_t o = (*from)[n].old;
    auto it = std::lower_bound(prev_leaf_.begin(), prev_leaf_.end(), o);
    if (it == prev_leaf_.end() || *it != o) return nullptr;
    const Nearest& r = prev_[static_cast<std::size_t>(it - prev_leaf_.begin())];
    return r.material == mat[n] ? &r : nullptr;
  };
  // Per interface cell (not per leaf: fresh pages of a per-leaf array cost more than the search).
  std::vector<Nearest> next(ids.size());
  std::vector<std::uint8_t> state(ids.size(), 0);  // 1 kept, 2 searched, 0 left out of the sample
  std::size_t kept = 0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const std::uint32_t n = ids[i];
    const Nearest* old = old_of(n);
    if (old && (*from)[n].kind == Origin::Same) {
      next[i] = *old;
      state[i] = 1;
      ++kept;
    }
  }
  const SampleRule rule = sample_rule(ids.size() - kept, sample);
  const auto& leaves = f.leaves();
  std::vector<std::uint8_t> widened(ids.size(), 0);
  parallel_for(ids.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      if (state[i] == 1) continue;
      const std::uint32_t n = ids[i];
      if (!rule.takes(leaves[n], cycle)) continue;
      state[i] = 2;
      const Nearest* old = old_of(n);
      const Vec3 c = f.centre(n);
      // A face neighbour of another material puts the surface within reach of the cell for
      // solids that do not overlap: search that near first, and everywhere only if it is not.
      const Vec3 d = f.cell_box(n).extent();
      const double reach2 = 4 * dot(d, d);
      auto r = model.nearest_surface_point(mat[n], c, reach2, old ? old->part : kNoPart, old ? &old->point : nullptr);
      if (!std::isfinite(r.distance)) {
        r = model.nearest_surface_point(mat[n], c, std::numeric_limits<double>::infinity(), old ? old->part : kNoPart,
                                        old ? &old->point : nullptr);
        widened[i] = 1;
      }
      next[i] = {r.distance, r.point, std::isfinite(r.distance) ? r.part : kNoPart, mat[n]};
    }
  }, 256);
  DistanceSums s;
  s.cells = ids.size();
  std::size_t wide = 0;
  for (std::size_t i = 0; i < ids.size(); ++i) {  // in leaf order: the same sums for any thread count
    if (!state[i]) continue;
    const double d = next[i].distance;
    if (state[i] == 1) {
      ++s.kept;
      s.kept_sum += d;
    } else {
      ++s.searched;
      s.searched_sum += d;
      s.searched_sq += d * d;
    }
    s.max = std::max(s.max, d);
    wide += widened[i];
  }
  DistanceFigures fig;
  static_cast<DistanceEstimate&>(fig) = estimate(s, !rule.all);
  fig.searched = s.searched;
  fig.kept = s.kept;
  fig.widened = wide;
  prev_leaf_.clear();
  prev_.clear();
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (state[i] && next[i].part != kNoPart) {
      prev_leaf_.push_back(ids[i]);
      prev_.push_back(next[i]);
    }
  return fig;
}

}  // namespace hulk::mesh_detail
