#include "interface_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "hulk/common/parallel.hpp"

namespace hulk::mesh_detail {

DistanceFigures InterfaceDistances::update(const Forest& f, const std::vector<std::int32_t>& mat,
                                           const std::vector<std::uint8_t>& interface_cell,
                                           const std::vector<Provenance>* from, const Model& model,
                                           unsigned threads) {
  std::vector<std::uint32_t> ids;  // Morton order keeps consecutive searches close
  for (std::size_t n = 0; n < f.size(); ++n)
    if (interface_cell[n]) ids.push_back(static_cast<std::uint32_t>(n));
  std::vector<Nearest> next(f.size());
  std::vector<std::uint8_t> kept(ids.size(), 0), widened(ids.size(), 0);
  const bool linked = from && from->size() == f.size();
  parallel_for(ids.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const std::uint32_t n = ids[i];
      const Nearest* old = nullptr;
      if (linked && (*from)[n].old < prev_.size()) {
        const Nearest& o = prev_[(*from)[n].old];
        if (o.part != kNoPart && o.material == mat[n]) old = &o;
      }
      if (old && (*from)[n].kind == Origin::Same) {
        next[n] = *old;
        kept[i] = 1;
        continue;
      }
      const Vec3 c = f.centre(n);
      // A face neighbour of another material puts the surface within reach of the cell for
      // solids that do not overlap: search that near first, and everywhere only if it is not.
      const Vec3 d = f.cell_box(n).extent();
      const double reach2 = 4 * dot(d, d);
      auto r = model.nearest_surface_point(mat[n], c, reach2, old ? old->part : kNoPart, old ? &old->point : nullptr);
      if (!std::isfinite(r.distance)) {
        r = model.nearest_surface_point(mat[n], c, std::numeric_limits<double>::infinity(), old ? old->part : kNoPart,
                                        old ? &old->point : nullptr);
        ++widened[i];
      }
      next[n] = {r.distance, r.point, std::isfinite(r.distance) ? r.part : kNoPart, mat[n]};
    }
  }, 256);
  DistanceFigures fig;
  double sum = 0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const double d = next[ids[i]].distance;
    sum += d;
    fig.max = std::max(fig.max, d);
    fig.kept += kept[i];
    fig.widened += widened[i];
  }
  fig.searched = ids.size() - fig.kept;
  fig.mean = ids.empty() ? 0 : sum / static_cast<double>(ids.size());
  prev_ = std::move(next);
  return fig;
}

}  // namespace hulk::mesh_detail
