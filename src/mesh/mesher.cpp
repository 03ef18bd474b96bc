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
                 const std::map<int, double>& exact, double box_volume, bool box_holds_solids,
                 double rounding_gap) {
  r.cells = f.size();
  r.cells_per_level = f.count_per_level();
  while (r.cells_per_level.size() > 1 && r.cells_per_level.back() == 0) r.cells_per_level.pop_back();
  // Volumes summed exactly in lattice units (leaf volume = edge^3 of the finest lattice).
  std::map<int, unsigned __int128> units;
  std::map<int, std::size_t> cells;
  std::map<int, int> finest_level;
  for (std::size_t n = 0; n < f.size(); ++n) {
    unsigned __int128 e = f.edge(f.level(n));
    units[mat[n]] += e * e * e;
    ++cells[mat[n]];
    int& fl = finest_level[mat[n]];
    fl = std::max(fl, f.level(n));
  }
  Vec3 h = f.lattice_spacing();
  double unit_volume = h.x * h.y * h.z;
  double solids_volume = 0;
  for (auto& [m, v] : exact)
    if (m != model.background()) solids_volume += v;
  const bool no_background = box_holds_solids && box_volume - solids_volume <= rounding_gap;
  auto figures = [&](int m) -> MaterialFigures& {
    MaterialFigures& fig = r.materials[m];
    auto nm = model.material_names().find(m);
    fig.name = nm == model.material_names().end() ? std::to_string(m) : nm->second;
    if (m == model.background())
      fig.exact_volume = !box_holds_solids ? std::nan("") : no_background ? 0 : box_volume - solids_volume;
    else
      fig.exact_volume = exact.count(m) ? exact.at(m) : std::nan("");
    return fig;
  };
  for (auto& [m, v] : exact) figures(m);
  // The background only when it exists: solids that tile the box leave none.
  if (!no_background) figures(model.background());
  for (auto& [m, u] : units) {
    MaterialFigures& fig = figures(m);
    fig.cells = cells[m];
    fig.volume = static_cast<double>(static_cast<long double>(u) * unit_volume);
    const double e = f.edge(finest_level[m]);
    fig.finest_cell = e * std::min({h.x, h.y, h.z});
  }
  for (auto& [m, fig] : r.materials)
    fig.deviation_percent = std::isfinite(fig.exact_volume) && fig.exact_volume != 0
                                ? 100.0 * (fig.volume - fig.exact_volume) / fig.exact_volume
                                : std::nan("");
  r.interface_cells = 0;
  for (std::uint8_t i : interface_cell) r.interface_cells += i;
}

void add_accuracy(CycleReport& r, const AccuracyEstimate& acc, double box_volume) {
  r.cut_cells = acc.cut_cells;
  r.misassigned_box_percent = 100.0 * acc.misassigned / box_volume;
  for (auto& [m, fig] : r.materials) {
    auto it = acc.per_material.find(m);
    MisassignedVolume v = it == acc.per_material.end() ? MisassignedVolume{} : it->second;
    if (has_target(fig)) {
      fig.wrongly_in_percent = 100.0 * v.wrongly_in / fig.exact_volume;
      fig.wrongly_out_percent = 100.0 * v.wrongly_out / fig.exact_volume;
      fig.misassigned_percent = fig.wrongly_in_percent + fig.wrongly_out_percent;
    } else {
      fig.wrongly_in_percent = fig.wrongly_out_percent = fig.misassigned_percent = std::nan("");
    }
  }
}

bool all_within(const CycleReport& r, const AccuracyTargets& t) {
  if (!mean_within(r, t)) return false;
  for (const auto& [m, fig] : r.materials)
    if (!within_targets(fig, t)) return false;
  return true;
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

namespace {

std::string gib(std::size_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f GiB", static_cast<double>(bytes) / (1u << 30));
  return buf;
}

// Refuses a forest of `leaves` leaves (the start grid, or a cycle's prediction) that would
// overflow the 32-bit indices, exceed --max-cells or the predicted memory, before it exists.
void check_leaves(unsigned __int128 leaves, const MeshOptions& opt, const std::string& what) {
  const std::string n = std::to_string(static_cast<unsigned long long>(std::min<unsigned __int128>(leaves, ~0ull)));
  if (leaves > kMaxLeaves)
    throw InputError(what + " has " + n + " cells; the mesh's 32-bit indices allow at most " +
                     std::to_string(kMaxLeaves));
  if (opt.max_memory) {
    const unsigned __int128 need = resident_bytes() + leaves * kBytesPerLeaf;
    if (need > opt.max_memory)
      throw InputError(what + " (" + n + " cells) needs about " + gib(static_cast<std::size_t>(need)) +
                       ", above --max-memory " + gib(opt.max_memory) +
                       " (give a smaller --cells/--grid, --max-cells, or a larger --max-memory)");
  }
}

}  // namespace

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
  // --cells 0 is the default 32768 (adaptive: an automatic grid, checked when it is chosen).
  unsigned __int128 start = opt.cells ? opt.cells : 32768;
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
  check_leaves(start, opt, what);
}

MeshResult run_mesher(const Model& model, const MeshOptions& opt, const ProgressFn& progress) {
  check_mesh_options(opt);
  const unsigned threads = resolve_threads(opt.threads);
  const Box3 box = opt.box ? *opt.box : model.box();
  const bool adaptive = opt.strategy == Strategy::Adaptive;
  if (box.empty() || !(box.volume() > 0)) throw ModelError("the domain box is empty or flat");
  if (!std::isfinite(box.volume()) || !std::isfinite(box.max_extent()))
    throw InputError("the domain box is too large for double arithmetic (its volume overflows)");
  if (!(opt.targets.tolerance_percent >= 0) || !(opt.targets.misassigned_percent >= 0) ||
      !(opt.targets.mean_misassigned_percent >= 0))
    throw InputError("--tolerance, --misassigned and --misassigned-mean must be >= 0");
  const int cycles = opt.cycles >= 0 ? opt.cycles : adaptive ? 8 : 4;
  const std::size_t max_cells = opt.max_cells ? opt.max_cells : adaptive ? kAdaptiveDefaultMaxCells : 0;

  MeshResult res;
  res.strategy = opt.strategy;
  res.targets = opt.targets;
  res.cycles_allowed = cycles;
  res.max_cells = max_cells;
  res.samples_per_axis = opt.samples_per_axis;
  res.thickness = formation_thickness(model);
  // Roots: the background grid coarsened R times, so coarsening can merge back up to them.
  int R = opt.initial_refinement;
  std::array<int, 3> roots{};
  unsigned __int128 start_cells = 1;
  std::string start_what;
  const int levels_after_background = opt.max_level >= 0 ? std::max(0, opt.max_level - R) : cycles;
  if (opt.grid) {
    for (int i = 0; i < 3; ++i)
      if ((*opt.grid)[i] < 1) throw InputError("--grid needs at least one cell per axis");
    while (R > 0) {
      bool divisible = true;
      for (int i = 0; i < 3; ++i) divisible = divisible && (*opt.grid)[i] % (1 << R) == 0;
      if (divisible) break;
      --R;  // a grid that does not coarsen R times starts from fewer levels
    }
    for (int i = 0; i < 3; ++i) roots[i] = (*opt.grid)[i] >> R;
    for (int i = 0; i < 3; ++i) start_cells *= static_cast<unsigned>((*opt.grid)[i]);
    start_what = "--grid " + std::to_string((*opt.grid)[0]) + "x" + std::to_string((*opt.grid)[1]) + "x" +
                 std::to_string((*opt.grid)[2]);
    res.grid_choice = "grid given (--grid)";
  } else if (adaptive && opt.cells == 0) {
    GridChoice g = automatic_roots(box, model, res.thickness, 32768, R, levels_after_background, max_cells);
    roots = g.roots;
    res.grid_choice = g.reason;
    for (int i = 0; i < 3; ++i) start_cells *= static_cast<unsigned>(roots[i]);
    start_cells <<= 3 * R;
    start_what = "the automatic start grid";
  } else {
    std::size_t cells = opt.cells ? opt.cells : 32768;
    std::size_t root_cells = std::max<std::size_t>(1, cells >> (3 * R));
    roots = background_grid(box, root_cells);
    for (int i = 0; i < 3; ++i) start_cells *= static_cast<unsigned>(roots[i]);
    start_cells <<= 3 * R;
    start_what = "--cells " + std::to_string(cells) + " (start grid)";
    res.grid_choice = "near-cubic cells, about " + std::to_string(cells) + " (--cells)";
  }
  if (opt.max_cells && start_cells > opt.max_cells)
    throw InputError(start_what + " already has " + std::to_string(static_cast<unsigned long long>(start_cells)) +
                     " cells, above --max-cells " + std::to_string(opt.max_cells));
  check_leaves(start_cells, opt, start_what);
  for (int i = 0; i < 3; ++i) res.grid[i] = roots[i] << R;
  res.roots = roots;
  res.initial_refinement = R;
  int max_level = opt.max_level >= 0 ? opt.max_level : R + cycles;
  if (max_level < R)
    throw InputError("--max-level " + std::to_string(max_level) + " is below the initial refinement " +
                     std::to_string(R));
  if (opt.max_level < 0 && max_level > kMaxLevel) max_level = kMaxLevel;  // more cycles than levels: cap
  // Every root must fit the forest's integer lattice at the finest level.
  for (int i = 0; i < 3; ++i)
    if ((static_cast<std::uint64_t>(roots[i]) << max_level) > (std::uint64_t(1) << Forest::kMaxLattice))
      throw InputError(start_what + ": " + std::to_string(roots[i]) + " root cells along an axis with " +
                       std::to_string(max_level) + " levels exceed the 2^" + std::to_string(Forest::kMaxLattice) +
                       " lattice (fewer cells or a lower --max-level)");
  res.max_level = max_level;
  res.eps = opt.eps_factor * box.max_extent();
  const double eps2 = res.eps * res.eps;

  bool box_holds_solids = true;
  for (const Solid& s : model.solids())
    box_holds_solids = box_holds_solids && box.contains(s.bbox.lo) && box.contains(s.bbox.hi);
  const std::map<int, double> exact = model.material_volumes();
  // Solids that tile the box leave no background but a gap from the rounding of their vertices
  // (float32 in STL): up to about (box area) x (largest coordinate) x 2^-24. Below 4x that, the
  // background is such a sliver, not a formation with a target.
  const Vec3 ext = box.extent();
  double largest = 0;
  for (int i = 0; i < 3; ++i) largest = std::max({largest, std::abs(box.lo[i]), std::abs(box.hi[i])});
  const double area = 2 * (ext.x * ext.y + ext.y * ext.z + ext.z * ext.x);
  const double rounding_gap = std::max(1e-9 * box.volume(), area * largest * 0x1p-22);

  AdaptOptions aopt;
  aopt.balance = opt.balance;
  aopt.max_level = max_level;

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
    fill_report(rep, forest, mat, differs, model, exact, box.volume(), box_holds_solids, rounding_gap);
    const mesh_detail::DistanceFigures dist =
        distances.update(forest, mat, differs, cycle == 0 ? nullptr : &provenance, model, threads);
    rep.mean_interface_distance = dist.mean;
    rep.max_interface_distance = dist.max;
    rep.distances_searched = dist.searched;
    rep.distances_kept = dist.kept;
    rep.times.report = since(tr);

    auto tacc = Clock::now();
    AccuracyEstimate acc = estimate_misassigned(forest, mat, model, opt.samples_per_axis, threads,
                                                cycle ? &previous : nullptr, cycle ? &provenance : nullptr);
    add_accuracy(rep, acc, box.volume());
    rep.times.accuracy = since(tacc);

    bool last = cycle == cycles;
    if (!last && adaptive && all_within(rep, opt.targets)) {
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
      if (adaptive) select_by_need(forest, flags, acc, rep, opt.targets, mat);
      rep.eps_stopped = fr.eps_stopped;
      rep.at_max_level = fr.at_max_level;
      rep.times.flag += since(tf);

      auto tb = Clock::now();
      if (adaptive && max_cells) {
        bool fits = true;
        trim_to_budget(forest, flags, aopt, max_cells, acc, rep, mat, fits);
        over_budget = !fits;
      }
      plan = forest.plan_adapt(flags, aopt);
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
    if (!last && !over_budget) check_leaves(predicted, opt, "cycle " + std::to_string(cycle + 1));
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
    mat = classify_adapted(forest, mat, next, from, model, threads, counters);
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
