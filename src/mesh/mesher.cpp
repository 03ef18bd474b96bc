// Algorithm 1 of the HULK paper on the linear octree. Cost follows the interface: a new leaf takes
// its material from its origin without a query whenever no surface triangle meets the origin's
// box (exact AABB test), because then the whole closed box is on one side of every solid.
#include "hulk/mesh/mesher.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "hulk/common/error.hpp"
#include "hulk/common/parallel.hpp"
#include "interface_distance.hpp"

namespace hulk {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Counters {
  std::size_t queries = 0, inherited = 0;
};

std::vector<std::int32_t> classify_all(const Forest& f, const Model& model, unsigned threads) {
  std::vector<std::int32_t> mat(f.size());
  parallel_for(f.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t n = b; n < e; ++n) mat[n] = model.material_at(f.centre(n));
  }, 256);
  return mat;
}

// Materials of an adapted forest from its provenance.
std::vector<std::int32_t> classify_adapted(const Forest& old, const std::vector<std::int32_t>& old_mat,
                                           const Forest& f, const std::vector<Provenance>& from,
                                           const Model& model, unsigned threads, Counters& count) {
  std::vector<std::int32_t> mat(f.size());
  std::vector<std::uint8_t> queried(f.size(), 0);
  parallel_for(f.size(), threads, [&](std::size_t b, std::size_t e) {
    std::size_t cached_parent = std::numeric_limits<std::size_t>::max();
    bool parent_meets = false;
    for (std::size_t n = b; n < e; ++n) {
      const Provenance& p = from[n];
      bool inherit = true;
      if (p.kind == Origin::Refined) {
        if (p.old != cached_parent) {  // the 8 children of one parent are consecutive
          cached_parent = p.old;
          parent_meets = model.surface_meets(old.cell_box(p.old));
        }
        inherit = !parent_meets;
      } else if (p.kind == Origin::Coarsened) {
        inherit = !model.surface_meets(f.cell_box(n));
      }
      if (inherit) {
        mat[n] = old_mat[p.old];
      } else {
        mat[n] = model.material_at(f.centre(n));
        queried[n] = 1;
      }
    }
  }, 256);
  for (auto q : queried) count.queries += q;
  count.inherited = f.size() - count.queries;
  return mat;
}

void fill_report(CycleReport& r, const Forest& f, const std::vector<std::int32_t>& mat,
                 const std::vector<std::uint8_t>& interface_cell, const Model& model,
                 const std::map<int, double>& exact, double box_volume, bool box_holds_solids) {
  r.cells = f.size();
  r.cells_per_level = f.count_per_level();
  while (r.cells_per_level.size() > 1 && r.cells_per_level.back() == 0) r.cells_per_level.pop_back();
  // Volumes summed exactly in lattice units (leaf volume = edge^3 of the finest lattice).
  std::map<int, unsigned __int128> units;
  std::map<int, std::size_t> cells;
  for (std::size_t n = 0; n < f.size(); ++n) {
    unsigned __int128 e = f.edge(f.level(n));
    units[mat[n]] += e * e * e;
    ++cells[mat[n]];
  }
  Vec3 h = f.lattice_spacing();
  double unit_volume = h.x * h.y * h.z;
  double solids_volume = 0;
  for (auto& [m, v] : exact)
    if (m != model.background()) solids_volume += v;
  auto figures = [&](int m) -> MaterialFigures& {
    MaterialFigures& fig = r.materials[m];
    auto nm = model.material_names().find(m);
    fig.name = nm == model.material_names().end() ? std::to_string(m) : nm->second;
    if (m == model.background())
      fig.exact_volume = box_holds_solids ? box_volume - solids_volume : std::nan("");
    else
      fig.exact_volume = exact.count(m) ? exact.at(m) : std::nan("");
    return fig;
  };
  for (auto& [m, v] : exact) figures(m);
  // The background only when it exists: solids that tile the box leave none.
  if (!box_holds_solids || box_volume - solids_volume > 1e-9 * box_volume) figures(model.background());
  for (auto& [m, u] : units) {
    MaterialFigures& fig = figures(m);
    fig.cells = cells[m];
    fig.volume = static_cast<double>(static_cast<long double>(u) * unit_volume);
  }
  for (auto& [m, fig] : r.materials)
    fig.deviation_percent = std::isfinite(fig.exact_volume) && fig.exact_volume != 0
                                ? 100.0 * (fig.volume - fig.exact_volume) / fig.exact_volume
                                : std::nan("");
  r.interface_cells = 0;
  for (std::uint8_t i : interface_cell) r.interface_cells += i;
}

}  // namespace

std::array<int, 3> background_grid(const Box3& box, std::size_t cells) {
  Vec3 e = box.extent();
  double s = std::cbrt(e.x * e.y * e.z / static_cast<double>(std::max<std::size_t>(cells, 1)));
  std::array<int, 3> g{};
  for (int i = 0; i < 3; ++i) g[i] = std::max(1, static_cast<int>(std::lround(e[i] / s)));
  return g;
}

MeshResult run_mesher(const Model& model, const MeshOptions& opt, const ProgressFn& progress) {
  const unsigned threads = resolve_threads(opt.threads);
  const Box3 box = opt.box ? *opt.box : model.box();
  if (box.empty() || !(box.volume() > 0)) throw ModelError("the domain box is empty or flat");
  if (opt.cycles < 0) throw ModelError("--cycles must be >= 0");
  if (opt.initial_refinement < 0) throw ModelError("--initial-refinement must be >= 0");
  if (!(opt.eps_factor >= 0)) throw ModelError("--eps-factor must be >= 0");

  MeshResult res;
  // Roots: the background grid coarsened R times, so coarsening can merge back up to them.
  int R = opt.initial_refinement;
  std::array<int, 3> roots{};
  if (opt.grid) {
    for (int i = 0; i < 3; ++i)
      if ((*opt.grid)[i] < 1) throw ModelError("--grid needs at least one cell per axis");
    while (R > 0) {
      bool divisible = true;
      for (int i = 0; i < 3; ++i) divisible = divisible && (*opt.grid)[i] % (1 << R) == 0;
      if (divisible) break;
      --R;  // a grid that does not coarsen R times starts from fewer levels
    }
    for (int i = 0; i < 3; ++i) roots[i] = (*opt.grid)[i] >> R;
  } else {
    std::size_t root_cells = std::max<std::size_t>(1, opt.cells >> (3 * R));
    roots = background_grid(box, root_cells);
  }
  for (int i = 0; i < 3; ++i) res.grid[i] = roots[i] << R;
  res.roots = roots;
  res.initial_refinement = R;
  int max_level = opt.max_level >= 0 ? opt.max_level : R + opt.cycles;
  if (max_level < R)
    throw ModelError("--max-level " + std::to_string(max_level) + " is below the initial refinement " +
                     std::to_string(R));
  if (max_level > 20) throw ModelError("--max-level above 20 is not supported");
  res.eps = opt.eps_factor * box.max_extent();
  const double eps2 = res.eps * res.eps;

  bool box_holds_solids = true;
  for (const Solid& s : model.solids())
    box_holds_solids = box_holds_solids && box.contains(s.bbox.lo) && box.contains(s.bbox.hi);
  const std::map<int, double> exact = model.material_volumes();

  AdaptOptions aopt;
  aopt.balance = opt.balance;
  aopt.max_level = max_level;

  auto t0 = Clock::now();
  Forest forest = Forest(box, roots[0], roots[1], roots[2], max_level).refined_all(R);
  std::vector<std::int32_t> mat = classify_all(forest, model, threads);
  Counters counters{forest.size(), 0};
  double classify_time = since(t0);
  res.stop_reason = "cycles";

  mesh_detail::InterfaceDistances distances;
  std::vector<Provenance> from;  // of the current forest's leaves from the previous cycle's
  for (int cycle = 0;; ++cycle) {
    auto tc = Clock::now();
    CycleReport rep;
    rep.cycle = cycle;
    rep.queries = counters.queries;
    rep.inherited = counters.inherited;
    rep.times.classify = classify_time;

    auto tf = Clock::now();
    std::vector<std::uint8_t> differs = forest.face_neighbor_differs(mat, static_cast<int>(threads));
    rep.times.flag = since(tf);

    auto tr = Clock::now();
    fill_report(rep, forest, mat, differs, model, exact, box.volume(), box_holds_solids);
    const mesh_detail::DistanceFigures dist =
        distances.update(forest, mat, differs, cycle == 0 ? nullptr : &from, model, threads);
    rep.mean_interface_distance = dist.mean;
    rep.max_interface_distance = dist.max;
    rep.distances_searched = dist.searched;
    rep.distances_kept = dist.kept;
    rep.times.report = since(tr);

    bool last = cycle == opt.cycles;
    std::vector<std::int8_t> flags;
    std::size_t predicted = forest.size();
    if (!last) {
      tf = Clock::now();
      flags.assign(forest.size(), kKeep);
      const bool paper = opt.strategy == Strategy::Paper;
      std::vector<std::uint8_t> stopped(forest.size(), 0);
      parallel_for(forest.size(), threads, [&](std::size_t b, std::size_t e) {
        for (std::size_t n = b; n < e; ++n) {
          if (differs[n]) {
            if (paper && forest.level(n) < max_level && model.surface_within(mat[n], forest.centre(n), eps2)) {
              stopped[n] = 1;
            } else {
              flags[n] = kRefine;
            }
          } else if (paper) {
            flags[n] = kCoarsen;
          }
        }
      }, 256);
      for (std::size_t n = 0; n < forest.size(); ++n) {
        rep.eps_stopped += stopped[n];
        rep.flagged_refine += flags[n] == kRefine;
        rep.flagged_coarsen += flags[n] == kCoarsen;
      }
      rep.times.flag += since(tf);

      auto tb = Clock::now();
      predicted = forest.adapted_size(flags, aopt);
      rep.times.balance = since(tb);
    }
    bool over_budget = !last && opt.max_cells && predicted > opt.max_cells;
    rep.seconds = since(tc) + classify_time;
    if (last || over_budget) {
      res.cycles.push_back(rep);
      if (progress) progress(rep);
      if (over_budget) res.stop_reason = "max-cells";
      break;
    }

    auto ta = Clock::now();
    Forest next = forest.adapt(flags, aopt, &from);
    rep.times.refine = since(ta);
    bool unchanged = next.leaves() == forest.leaves();
    rep.seconds = since(tc) + classify_time;
    res.cycles.push_back(rep);
    if (progress) progress(rep);
    if (unchanged) {
      res.stop_reason = "no change";
      break;
    }

    t0 = Clock::now();
    counters = Counters{};
    mat = classify_adapted(forest, mat, next, from, model, threads, counters);
    forest = std::move(next);
    classify_time = since(t0);
  }
  // The final report already describes `forest`: cycle k's report covers the mesh after k adapts.
  res.forest = std::move(forest);
  res.material = std::move(mat);
  return res;
}

}  // namespace hulk
