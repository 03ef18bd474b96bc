#include "hulk/mesh/accuracy.hpp"

#include <algorithm>

#include "hulk/common/error.hpp"
#include "hulk/common/parallel.hpp"

namespace hulk {

void sample_leaf(const Box3& box, std::int32_t material, const Model& model, int s, LeafSamples& out,
                 std::vector<Vec3>& pts, std::vector<std::int32_t>& truth) {
  out.cut = false;
  out.disagree = 0;
  out.other = material;
  out.wrong.clear();
  if (!model.surface_meets(box)) return;
  out.cut = true;
  const std::size_t per_cell = static_cast<std::size_t>(s) * s * s;
  pts.resize(per_cell);
  truth.resize(per_cell);
  Vec3 size = box.extent();
  std::size_t k = 0;
  for (int c = 0; c < s; ++c)
    for (int bj = 0; bj < s; ++bj)
      for (int a = 0; a < s; ++a)
        pts[k++] = {box.lo.x + (a + 0.5) * size.x / s, box.lo.y + (bj + 0.5) * size.y / s,
                    box.lo.z + (c + 0.5) * size.z / s};
  model.materials_in_box(box, pts, truth);
  auto& tally = out.wrong;
  for (std::int32_t t : truth) {
    if (t == material) continue;
    auto it = std::find_if(tally.begin(), tally.end(), [&](const auto& p) { return p.first == t; });
    if (it == tally.end()) tally.emplace_back(t, 1);
    else ++it->second;
  }
  std::uint16_t total = 0, best = 0;
  for (const auto& [t, c] : tally) {
    total = static_cast<std::uint16_t>(total + c);
    if (c > best || (c == best && t < out.other)) {
      best = c;
      out.other = t;
    }
  }
  out.disagree = total;
}

AccuracyEstimate estimate_misassigned(const Forest& f, const std::vector<std::int32_t>& mat, const Model& model,
                                      int s, unsigned threads, const AccuracyEstimate* previous,
                                      const std::vector<Provenance>* from) {
  if (s < 1 || s > 16) throw ModelError("misassigned-volume samples per axis must be in 1..16");
  AccuracyEstimate est;
  est.samples_per_axis = s;
  const std::size_t n_leaves = f.size();
  est.cut.assign(n_leaves, 0);
  est.disagree.assign(n_leaves, 0);
  est.other.assign(mat.begin(), mat.end());
  const std::size_t per_cell = static_cast<std::size_t>(s) * s * s;

  const bool reuse = previous && from && previous->samples_per_axis == s && from->size() == n_leaves;
  // Wrong samples per leaf as (true material, count), written by index; summed serially below.
  auto& wrong = est.wrong;
  wrong.assign(n_leaves, {});
  std::vector<std::uint8_t> reused(n_leaves, 0);
  parallel_for(n_leaves, threads, [&](std::size_t b, std::size_t e) {
    std::vector<Vec3> pts(per_cell);
    std::vector<std::int32_t> truth(per_cell);
    LeafSamples leaf;
    for (std::size_t n = b; n < e; ++n) {
      if (reuse && (*from)[n].kind == Origin::Same) {
        const std::size_t o = (*from)[n].old;
        est.cut[n] = previous->cut[o];
        est.disagree[n] = previous->disagree[o];
        est.other[n] = previous->other[o];
        wrong[n] = previous->wrong[o];
        reused[n] = 1;
        continue;
      }
      sample_leaf(f.cell_box(n), mat[n], model, s, leaf, pts, truth);
      if (!leaf.cut) continue;
      est.cut[n] = 1;
      est.disagree[n] = leaf.disagree;
      est.other[n] = leaf.other;
      wrong[n] = std::move(leaf.wrong);
    }
  }, 64);

  // Exact integer sums: a sample of a level-l leaf weighs edge(l)^3 units of (h_L / s)^3.
  std::map<int, unsigned __int128> in_units, out_units;
  unsigned __int128 total_units = 0;
  for (std::size_t n = 0; n < n_leaves; ++n) {
    est.cut_cells += est.cut[n];
    est.reused += reused[n];
    if (wrong[n].empty()) continue;
    unsigned __int128 e = f.edge(f.level(n));
    unsigned __int128 w = e * e * e;
    for (const auto& [t, c] : wrong[n]) {
      in_units[mat[n]] += w * c;
      out_units[t] += w * c;
      total_units += w * c;
    }
  }
  est.samples = est.cut_cells * per_cell;  // taken now or in an earlier cycle
  Vec3 h = f.lattice_spacing();
  const double unit = h.x * h.y * h.z / static_cast<double>(per_cell);
  auto volume = [&](unsigned __int128 u) { return static_cast<double>(static_cast<long double>(u) * unit); };
  for (const auto& [m, u] : in_units) est.per_material[m].wrongly_in = volume(u);
  for (const auto& [m, u] : out_units) est.per_material[m].wrongly_out = volume(u);
  est.misassigned = volume(total_units);
  return est;
}

}  // namespace hulk
