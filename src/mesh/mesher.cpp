// The refinement cycles on the linear octree (Algorithm 1 of the HULK paper, or the adaptive
// strategy). Cost follows the interface: a new leaf takes its material from its origin without a
// query whenever no surface triangle meets the origin's box (exact AABB test), because then the
// whole closed box is on one side of every solid.
#include "hulk/mesh/mesher.hpp"

#include <unistd.h>

#include <algorithm>
#include "hulk/mesh/accuracy.hpp"
#include "hulk/mesh/auto_grid.hpp"
#include "hulk/mesh/criteria.hpp"
#include "hulk/mesh/mesh_start.hpp"
#include "hulk/mesh/warnings.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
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
// old_cut: per old leaf, whether a surface meets its closed box (the estimate's cut, the same
// exact test as Model::surface_meets); a known-uncut leaf keeps the old material.
std::vector<std::int32_t> classify_adapted(const std::vector<std::int32_t>& old_mat, const std::vector<std::uint8_t>& old_cut,
                                           const Forest& f, const std::vector<Provenance>& from,
                                           const Model& model, unsigned threads, Counters& count) {
  std::vector<std::int32_t> mat(f.size());
  std::vector<std::uint8_t> queried(f.size(), 0);
  parallel_for(f.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t n = b; n < e; ++n) {
      const Provenance& p = from[n];
      if (p.kind == Origin::Same || known_uncut(p, old_cut)) {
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
                 const std::vector<std::uint8_t>& interface_cell, const Model& model, const MeshStart& start) {
  r.cells = f.size();
  r.cells_per_level = f.count_per_level();
  while (r.cells_per_level.size() > 1 && r.cells_per_level.back() == 0) r.cells_per_level.pop_back();
  // Volumes summed exactly in lattice units (leaf volume = edge^3 of the finest lattice).
  std::map<int, MaterialTally> tally;
  MaterialTally* last = nullptr;  // consecutive leaves mostly share a material: one look-up per run
  std::int32_t last_material = 0;
  for (std::size_t n = 0; n < f.size(); ++n) {
    unsigned __int128 e = f.edge(f.level(n));
    if (!last || mat[n] != last_material) {
      last = &tally[mat[n]];
      last_material = mat[n];
    }
    MaterialTally& t = *last;
    t.units += e * e * e;
    ++t.cells;
    t.finest_level = std::max(t.finest_level, f.level(n));
  }
  fill_material_figures(r, tally, f.lattice_spacing(), f.lattice_level(), model, start);
  r.interface_cells = 0;
  for (std::uint8_t i : interface_cell) r.interface_cells += i;
}


}  // namespace

std::array<int, 3> background_grid(const Box3& box, std::size_t cells) {
  Vec3 e = box.extent();
  double s = std::cbrt(e.x * e.y * e.z / static_cast<double>(std::max<std::size_t>(cells, 1)));
  std::array<int, 3> g{};
  // Clamped: a needle-shaped box must not overflow int (the cell-count checks then refuse it).
  for (int i = 0; i < 3; ++i) g[i] = static_cast<int>(std::clamp(std::round(e[i] / s), 1.0, 1073741824.0));
  return g;
}

std::size_t resident_bytes() {
  long pages = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return static_cast<std::size_t>(resident) * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
}

std::size_t default_max_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 0;
  return static_cast<std::size_t>(static_cast<double>(pages) * static_cast<double>(page) * 0.8);
}

void check_mesh_options(const MeshOptions& opt) {
  if (opt.threads > kMaxThreads)
    throw InputError("--threads " + std::to_string(opt.threads) + " is above " + std::to_string(kMaxThreads));
  if (opt.cycles < -1 || opt.cycles > 1000)  // -1: the strategy's default
    throw InputError("--cycles " + std::to_string(opt.cycles) + " is outside 0..1000");
  if (opt.initial_refinement < 0 || opt.initial_refinement > kMaxLevel)
    throw InputError("--initial-refinement " + std::to_string(opt.initial_refinement) + " is outside 0.." +
                     std::to_string(kMaxLevel));
  if (opt.max_level > kMaxLevel)
    throw InputError("--max-level " + std::to_string(opt.max_level) + " is above the finest supported level " +
                     std::to_string(kMaxLevel));
  if (!(opt.eps_factor >= 0) || !std::isfinite(opt.eps_factor))
    throw InputError("--eps-factor must be a finite number >= 0");
  if (opt.box && !std::isfinite(opt.box->volume()))
    throw InputError("--box: the domain box is too large for double arithmetic (its volume overflows)");
  // The start grid (before any model is read): --grid exactly, --cells about that many.
  // --cells 0 is the default kDefaultBackgroundCells (adaptive: an automatic grid, checked when it is chosen).
  unsigned __int128 start = opt.cells ? opt.cells : kDefaultBackgroundCells;
  std::string what = "--cells " + std::to_string(static_cast<unsigned long long>(start));
  if (opt.grid) {
    start = 1;
    for (int i = 0; i < 3; ++i) {
      if ((*opt.grid)[i] < 1) throw InputError("--grid needs at least one cell per axis");
      start *= static_cast<unsigned>((*opt.grid)[i]);
    }
    what = "--grid " + std::to_string((*opt.grid)[0]) + "x" + std::to_string((*opt.grid)[1]) + "x" +
           std::to_string((*opt.grid)[2]);
  }
  if (opt.max_cells && start > opt.max_cells)
    throw InputError(what + " starts with " + std::to_string(static_cast<unsigned long long>(start)) +
                     " cells, above --max-cells " + std::to_string(opt.max_cells));
  check_leaf_count(start, opt, what);
}

MeshResult run_mesher(const Model& model, const MeshOptions& opt, const ProgressFn& progress) {
  check_mesh_options(opt);
  const unsigned threads = resolve_threads(opt.threads);
  MeshResult res;
  const MeshStart start = plan_mesh_start(model, opt, res);
  for (const Solid& s : model.solids()) res.prepass.emplace_back(s.name, s.times);
  const Box3& box = start.box;
  const bool adaptive = start.adaptive;
  const int cycles = start.cycles;
  const std::size_t max_cells = start.max_cells;
  const int max_level = start.max_level;
  const int R = start.initial_refinement;
  const std::array<int, 3>& roots = start.roots;
  const double eps2 = start.eps_squared;

  AdaptOptions aopt;
  aopt.balance = opt.balance;
  aopt.max_level = max_level;
  aopt.threads = threads;

  auto t0 = Clock::now();
  Forest forest = Forest(box, roots[0], roots[1], roots[2], max_level).refined_all(R);
  std::vector<std::int32_t> mat = classify_all(forest, model, threads);
  Counters counters{forest.size(), 0};
  double classify_time = since(t0);
  res.stop_reason = "cycles";
  AccuracyEstimate previous;           // the last cycle's estimate, reused for unchanged leaves
  std::vector<Provenance> provenance;  // of the current forest from the previous one

  mesh_detail::InterfaceDistances distances;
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
    fill_report(rep, forest, mat, differs, model, start);
    const mesh_detail::DistanceFigures dist =
        distances.update(forest, mat, differs, cycle == 0 ? nullptr : &provenance, model, cycle,
                         opt.distance_sample, threads);
    mesh_detail::store_distances(rep, dist, dist.kept, dist.searched);
    rep.times.report = since(tr);

    auto tacc = Clock::now();
    AccuracyEstimate acc = estimate_misassigned(forest, mat, model, opt.samples_per_axis, threads,
                                                cycle ? &previous : nullptr, cycle ? &provenance : nullptr);
    add_accuracy_figures(rep, acc, box.volume());
    rep.times.accuracy = since(tacc);

    bool last = cycle == cycles;
    if (!last && adaptive && all_within_targets(rep, opt.targets)) {
      last = true;
      res.stop_reason = "targets met";
    }
    std::vector<std::int8_t> flags;
    Forest::AdaptPlan plan;
    std::size_t predicted = forest.size();
    bool over_budget = false;
    if (!last) {
      tf = Clock::now();
      FlagInput in{forest, mat, differs, model, eps2, max_level, threads};
      FlagResult fr = adaptive ? adaptive_flags(in, acc, rep, opt.targets)
                               : paper_flags(in, opt.strategy == Strategy::Uniform);
      flags = std::move(fr.flags);
      if (adaptive) select_by_need(forest, flags, acc, rep, opt.targets, mat, threads);
      rep.eps_stopped = fr.eps_stopped;
      rep.at_max_level = fr.at_max_level;
      rep.times.flag += since(tf);

      auto tb = Clock::now();
      if (adaptive && max_cells) {
        bool fits = true;
        trim_to_budget(forest, flags, aopt, max_cells, acc, rep, mat, fits, &plan);
        over_budget = !fits;
      } else {
        plan = forest.plan_adapt(flags, aopt);
      }
      predicted = plan.count;
      if (!adaptive) over_budget = max_cells && predicted > max_cells;
      rep.times.balance = since(tb);
      for (auto fl : flags) {
        rep.flagged_refine += fl == kRefine;
        rep.flagged_coarsen += fl == kCoarsen;
      }
      if (adaptive && !over_budget && rep.flagged_refine == 0 && rep.at_max_level > 0) {
        last = true;
        res.stop_reason = "max-level";
      }
    }
    if (!last && !over_budget) check_leaf_count(predicted, opt, "cycle " + std::to_string(cycle + 1));
    rep.seconds = since(tc) + classify_time;
    if (last || over_budget) {
      res.cycles.push_back(rep);
      if (progress) progress(rep);
      if (over_budget) res.stop_reason = "max-cells";
      break;
    }

    auto ta = Clock::now();
    std::vector<Provenance> from;
    Forest next = forest.adapt(plan, &from);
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
    mat = classify_adapted(mat, acc.cut, next, from, model, threads, counters);
    forest = std::move(next);
    previous = std::move(acc);
    provenance = std::move(from);
    classify_time = since(t0);
  }
  // The final report already describes `forest`: cycle k's report covers the mesh after k adapts.
  res.forest = std::move(forest);
  res.material = std::move(mat);
  res.warnings = accuracy_warnings(res);
  return res;
}

}  // namespace hulk
