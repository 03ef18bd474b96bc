// The start of a run (root grid, levels, eps) and the per-material figures of a cycle.
#include "hulk/mesh/mesh_start.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hulk/common/error.hpp"
#include "hulk/mesh/auto_grid.hpp"
#include "hulk/mesh/criteria.hpp"

namespace hulk {
namespace {

std::string gib(std::size_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f GiB", static_cast<double>(bytes) / (1u << 30));
  return buf;
}

// Refuses a forest of `leaves` leaves (the start grid, or a cycle's prediction) that would
// overflow the 32-bit indices, exceed --max-cells or the predicted memory, before it exists.
}  // namespace

void check_leaf_count(unsigned __int128 leaves, const MeshOptions& opt, const std::string& what) {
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


MeshStart plan_mesh_start(const Model& model, const MeshOptions& opt, MeshResult& res) {
  const Box3 box = opt.box ? *opt.box : model.box();
  const bool adaptive = opt.strategy == Strategy::Adaptive;
  if (box.empty() || !(box.volume() > 0)) throw ModelError("the domain box is empty or flat");
  if (!std::isfinite(box.volume()) || !std::isfinite(box.max_extent()))
    throw InputError("the domain box is too large for double arithmetic (its volume overflows)");
  if (!(opt.targets.tolerance_percent >= 0) || !(opt.targets.misassigned_percent >= 0) ||
      !(opt.targets.mean_misassigned_percent >= 0))
    throw InputError("--tolerance, --misassigned and --misassigned-mean must be >= 0");
  const int cycles = opt.cycles >= 0 ? opt.cycles : adaptive ? kAdaptiveDefaultCycles : kPaperDefaultCycles;
  const std::size_t max_cells = opt.max_cells ? opt.max_cells : adaptive ? kAdaptiveDefaultMaxCells : 0;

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
    GridChoice g = automatic_roots(box, model, res.thickness, kDefaultBackgroundCells, R, levels_after_background, max_cells);
    roots = g.roots;
    res.grid_choice = g.reason;
    for (int i = 0; i < 3; ++i) start_cells *= static_cast<unsigned>(roots[i]);
    start_cells <<= 3 * R;
    start_what = "the automatic start grid";
  } else {
    std::size_t cells = opt.cells ? opt.cells : kDefaultBackgroundCells;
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
  check_leaf_count(start_cells, opt, start_what);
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

  bool box_holds_solids = true;
  for (const Solid& s : model.solids())
    box_holds_solids = box_holds_solids && box.contains(s.bbox.lo) && box.contains(s.bbox.hi);


  MeshStart st;
  st.box = box;
  st.roots = roots;
  st.initial_refinement = R;
  st.max_level = max_level;
  st.cycles = cycles;
  st.max_cells = max_cells;
  st.adaptive = adaptive;
  st.eps_squared = res.eps * res.eps;
  st.box_holds_solids = box_holds_solids;
  st.exact = model.material_volumes();
  // Up to about (box area) x (largest coordinate) x 2^-24 for float32 vertices; below 4x that,
  // the background is a sliver.
  const Vec3 ext = box.extent();
  double largest = 0;
  for (int i = 0; i < 3; ++i) largest = std::max({largest, std::abs(box.lo[i]), std::abs(box.hi[i])});
  const double area = 2 * (ext.x * ext.y + ext.y * ext.z + ext.z * ext.x);
  st.rounding_gap = std::max(1e-9 * box.volume(), area * largest * 0x1p-22);
  return st;
}

void fill_material_figures(CycleReport& r, const std::map<int, MaterialTally>& tally, const Vec3& h,
                           int lattice_level, const Model& model, const MeshStart& start) {
  const double box_volume = start.box.volume();
  double solids_volume = 0;
  for (auto& [m, v] : start.exact)
    if (m != model.background()) solids_volume += v;
  const bool no_background = start.box_holds_solids && box_volume - solids_volume <= start.rounding_gap;
  auto figures = [&](int m) -> MaterialFigures& {
    MaterialFigures& fig = r.materials[m];
    auto nm = model.material_names().find(m);
    fig.name = nm == model.material_names().end() ? std::to_string(m) : nm->second;
    if (m == model.background())
      fig.exact_volume = !start.box_holds_solids ? std::nan("") : no_background ? 0 : box_volume - solids_volume;
    else
      fig.exact_volume = start.exact.count(m) ? start.exact.at(m) : std::nan("");
    return fig;
  };
  for (auto& [m, v] : start.exact) figures(m);
  // The background only when it exists: solids that tile the box leave none.
  if (!no_background) figures(model.background());
  const double unit_volume = h.x * h.y * h.z;
  for (auto& [m, t] : tally) {
    MaterialFigures& fig = figures(m);
    fig.cells = t.cells;
    fig.volume = static_cast<double>(static_cast<long double>(t.units) * unit_volume);
    const double e = static_cast<double>(std::uint64_t(1) << (lattice_level - t.finest_level));
    fig.finest_cell = e * std::min({h.x, h.y, h.z});
  }
  for (auto& [m, fig] : r.materials)
    fig.deviation_percent = std::isfinite(fig.exact_volume) && fig.exact_volume != 0
                                ? 100.0 * (fig.volume - fig.exact_volume) / fig.exact_volume
                                : std::nan("");
}

void add_accuracy_figures(CycleReport& r, const AccuracyEstimate& acc, double box_volume) {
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

bool all_within_targets(const CycleReport& r, const AccuracyTargets& t) {
  if (!mean_within(r, t)) return false;
  for (const auto& [m, fig] : r.materials)
    if (!within_targets(fig, t)) return false;
  return true;
}

}  // namespace hulk
