// Overlaps between the solids of a model (check's exact test over all parts) and the volume
// each solid loses to earlier ones when meshing goes ahead anyway (--allow-overlap).
#include <algorithm>
#include <map>

#include "hulk/check/check.hpp"
#include "hulk/common/parallel.hpp"
#include "hulk/model/overlap.hpp"

namespace hulk {

std::vector<SolidOverlap> find_overlaps(const Model& model, unsigned threads) {
  std::vector<const TriangleSoup*> parts;
  std::vector<const SolidPart*> part_of;
  std::vector<std::size_t> solid_of;
  for (std::size_t s = 0; s < model.solids().size(); ++s)
    for (const SolidPart& p : model.solids()[s].parts) {
      parts.push_back(&p.soup());
      part_of.push_back(&p);
      solid_of.push_back(s);
    }
  CheckOptions opt;
  opt.self_intersections = false;  // repair and validation have done the per-solid checks
  opt.part_overlaps = false;
  opt.threads = threads;
  // Parts of solids the pre-pass checked are closed outward 2-manifolds with positive volume
  // (the check refuses misoriented shells): what check_overlaps asks of them, without a second
  // weld and topology pass. Solids given in memory are checked here.
  std::vector<SolidCheck> checks(parts.size());
  parallel_tasks(parts.size(), std::max(1u, threads), [&](std::size_t i) {
    const Solid& s = model.solids()[solid_of[i]];
    if (!s.validated) {
      CheckOptions one = opt;
      one.threads = 1;
      checks[i] = check_solid(*parts[i], one);
      return;
    }
    SolidCheck& c = checks[i];
    c.name = parts[i]->name;
    c.triangles = parts[i]->triangles.size();
    c.bbox = parts[i]->bbox();
    c.volume_sign = 1;
    // A repair that passed its check tested every triangle pair of the solid (valid() requires
    // it): the overlap check may then skip the twins of its triangles. --no-repair validation
    // does not test them.
    c.self_intersections_checked = s.repair && s.repair->checked && s.repair->ok;
  });
  // Each part's BSP tree is an exact inside test: no second point-location structure is built.
  const InsideFn inside = [&](std::size_t i, Vec3 p) {
    switch (part_of[i]->bsp().side(p)) {
      case Side::Inside: return 1;
      case Side::OnBoundary: return 0;
      default: return -1;
    }
  };
  const OverlapReport r = check_overlaps(parts, checks, opt, inside);
  std::map<std::pair<std::size_t, std::size_t>, SolidOverlap> by_pair;
  for (const Overlap& o : r.overlaps) {
    const std::size_t a = solid_of[o.a], b = solid_of[o.b];
    if (a == b) continue;  // parts of one formation form a union
    SolidOverlap so;
    so.a = std::min(a, b);
    so.b = std::max(a, b);
    so.evidence = o.kind();
    const TriangleSoup& pa = *parts[a < b ? o.a : o.b];
    if (!o.examples.empty()) {
      const Tri& t = pa.triangles[a < b ? o.examples[0][0] : o.examples[0][1]];
      so.where = (1.0 / 3.0) * (pa.points[t[0]] + pa.points[t[1]] + pa.points[t[2]]);
    } else {
      so.where = pa.points.empty() ? Vec3{} : pa.points[0];
    }
    by_pair.emplace(std::pair(so.a, so.b), so);
  }
  std::vector<SolidOverlap> out;
  for (auto& [k, v] : by_pair) out.push_back(v);
  return out;
}

std::vector<double> overlap_losses(const Model& model, const std::vector<SolidOverlap>& overlaps,
                                   const Forest& forest, const std::vector<std::int32_t>& material,
                                   unsigned threads) {
  const auto& solids = model.solids();
  std::vector<double> lost(solids.size(), 0);
  if (overlaps.empty()) return lost;
  auto inside = [&](std::size_t s, Vec3 p) {
    for (const SolidPart& part : solids[s].parts)
      if (part.bsp().side(p) != Side::Outside) return true;
    return false;
  };
  // Per leaf, the later solids of its overlap pairs that also contain its centre.
  std::vector<std::vector<std::pair<std::size_t, double>>> hits(forest.size());
  parallel_for(forest.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t n = b; n < e; ++n) {
      const Vec3 c = forest.centre(n);
      for (const SolidOverlap& o : overlaps) {
        if (material[n] != solids[o.a].material || !solids[o.b].bbox.contains(c)) continue;
        if (inside(o.a, c) && inside(o.b, c)) hits[n].push_back({o.b, forest.cell_box(n).volume()});
      }
    }
  }, 256);
  for (const auto& h : hits)  // summed in leaf order: the same total for any thread count
    for (auto [s, v] : h) lost[s] += v;
  return lost;
}

}  // namespace hulk
