// The refinement cycles: classify leaves by their centres, flag refine/coarsen with a strategy
// (the paper's Algorithm 1, or error-driven `adaptive`), balance, adapt; with a quality report
// per cycle (volume deviation and the misassigned-volume estimate per formation).
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hulk/forest/forest.hpp"
#include "hulk/model/model.hpp"

namespace hulk {

class HexMesh;

enum class Strategy { Paper, Uniform, Adaptive };

// What `adaptive` aims for on every formation (also what the end-of-run warnings check).
struct AccuracyTargets {
  double tolerance_percent = 1;     // |volume deviation|
  double misassigned_percent = 10;  // wrongly in + wrongly out, as % of the exact volume
  double mean_misassigned_percent = 0;  // also on the mean over formations when > 0
};

// What the "0" and "-1" defaults of MeshOptions resolve to (help texts read these too).
constexpr std::size_t kDefaultBackgroundCells = 32768;
constexpr std::size_t kAdaptiveDefaultMaxCells = 2'000'000;
constexpr int kAdaptiveDefaultCycles = 8;
constexpr int kPaperDefaultCycles = 4;  // paper and uniform

struct MeshOptions {
  std::optional<Box3> box;                   // default: the model's bounding box
  std::optional<std::array<int, 3>> grid;    // background grid (before coarsening to roots)
  std::size_t cells = 0;                     // background cell count when no grid; 0: kDefaultBackgroundCells
                                             // (adaptive: chosen from the formations' thickness)
  int initial_refinement = 2;                // roots = grid coarsened this many times
  int cycles = -1;                           // -1: kPaperDefaultCycles / kAdaptiveDefaultCycles
  std::size_t max_cells = 0;                 // 0: none (paper, uniform), kAdaptiveDefaultMaxCells
  double eps_factor = 0.005;                 // eps = factor * max extent of the box
  int max_level = -1;                        // -1: initial_refinement + cycles
  Balance balance = Balance::Vertex;
  Strategy strategy = Strategy::Adaptive;
  AccuracyTargets targets;
  int samples_per_axis = 4;                  // misassigned-volume estimate: s^3 points per cut leaf
  unsigned threads = 1;                      // 0: all hardware threads
  bool drop_background = false;              // make_hexmesh: leave background cells out
  bool conforming = false;                   // write the conforming hex-dominant mesh (hexmesh/conforming)
  std::size_t max_memory = 0;                // bytes the run may reach (predicted); 0: no limit
  // Report distances: when more interface cells than this need a search in a cycle (beyond the
  // kept ones), a deterministic sample of this many or 1/64 of them, whichever is more, is
  // searched and the mean is an estimate with a 95% interval; 0: all (exact). 192 keeps the
  // searches under 10% of the cycle time on the smallest benchmark model (dike-0.2M, where
  // 512 cost 18%), at a half-width of ~8% of the mean there (BENCHMARKS.md).
  std::size_t distance_sample = 192;
};

// Sizes the mesher refuses before allocating (InputError naming the option and the limit).
inline constexpr int kMaxLevel = 20;                      // finest refinement level
inline constexpr std::size_t kMaxLeaves = std::size_t(1) << 31;  // node/cell indices are 32-bit
inline constexpr unsigned kMaxThreads = 1024;
// Predicted peak bytes per leaf of one cycle plus writing it (forest, materials, flags, the
// adapted forest and its provenance, then the hexmesh): measured ~170 (BENCHMARKS.md), with margin.
inline constexpr std::size_t kBytesPerLeaf = 256;
// Resident memory of this process now (model, BSP trees), the base of the prediction.
std::size_t resident_bytes();
// Default --max-memory: 80% of the physical memory.
std::size_t default_max_memory();

struct PhaseTimes {
  double classify = 0;  // material of new leaves (inherited or BSP query)
  double flag = 0;      // neighbour test and the eps criterion
  double balance = 0;   // planning the adapt with the 2:1 ripple (also gives the predicted count)
  double refine = 0;    // building the adapted forest
  double report = 0;    // volumes and distances of interface cells
  double accuracy = 0;  // the misassigned-volume estimate
};

struct MaterialFigures {
  std::string name;
  std::size_t cells = 0;
  double volume = 0;         // meshed volume
  double exact_volume = 0;   // from the solids (NaN when unknown, e.g. background of a cut box)
  double deviation_percent = 0;
  // Misassigned-volume estimate (see accuracy.hpp), as % of the exact volume (NaN when unknown).
  double wrongly_in_percent = 0, wrongly_out_percent = 0, misassigned_percent = 0;
  double finest_cell = 0;  // smallest edge of its cells
};

struct CycleReport {
  int cycle = 0;
  std::size_t cells = 0;
  std::vector<std::size_t> cells_per_level;
  std::map<int, MaterialFigures> materials;
  std::size_t interface_cells = 0;
  double mean_interface_distance = 0;  // centres of interface cells to the nearest surface
  double max_interface_distance = 0;
  // Of the interface cells: searched for their nearest surface point this cycle, or unchanged
  // since the previous cycle (same cell, same material) and so keeping their distance.
  std::size_t distances_searched = 0, distances_kept = 0;
  // False when only a sample of the other interface cells was searched: the mean is then an
  // estimate within +-distance_ci95 (95% confidence) and the max a lower bound (over the
  // searched and kept cells).
  bool distance_exact = true;
  double distance_ci95 = 0;
  std::size_t queries = 0;    // BSP classifications this cycle
  std::size_t inherited = 0;  // leaves that took their material without a query
  std::size_t flagged_refine = 0, flagged_coarsen = 0, eps_stopped = 0;
  std::size_t at_max_level = 0;      // adaptive: leaves that wanted refinement at the finest level
  std::size_t cut_cells = 0;         // leaves whose box meets a surface (sampled by the estimate)
  double misassigned_box_percent = 0;  // estimated misassigned volume as % of the box
  PhaseTimes times;
  double seconds = 0;  // wall time of the cycle
};

struct MeshResult {
  Forest forest;
  std::vector<std::int32_t> material;  // per leaf
  std::vector<CycleReport> cycles;     // cycle 0 = the initial mesh, then one per adapt
  std::string stop_reason;  // "cycles", "max-cells", "max-level", "no change", "targets met"
  Strategy strategy = Strategy::Adaptive;
  AccuracyTargets targets;
  int cycles_allowed = 0;
  int max_level = 0;
  std::size_t max_cells = 0;
  int samples_per_axis = 0;
  std::string grid_choice;             // how the background grid was chosen, and why
  std::map<int, double> thickness;     // per material: 2 x volume / surface area
  std::vector<std::string> warnings;   // formations out of target, one line each
  std::array<int, 3> grid{};           // background grid actually used
  std::array<int, 3> roots{};
  int initial_refinement = 0;
  double eps = 0;
  // The model's pre-pass, per solid in model order (name, step times), for the report.
  std::vector<std::pair<std::string, PrepassTimes>> prepass;
};

using ProgressFn = std::function<void(const CycleReport&)>;

// Refuses options whose sizes are out of range or whose start grid exceeds --max-cells, the
// 32-bit index limit or --max-memory (InputError naming the option), before any model is read.
// run_mesher() calls it too, then checks what depends on the box.
void check_mesh_options(const MeshOptions& options);

MeshResult run_mesher(const Model& model, const MeshOptions& options, const ProgressFn& progress = {});

// The mesh to write: the leaves with their materials (MeshResult::forest and ::material) and
// the model's material names, without background cells when options.drop_background.
HexMesh make_hexmesh(Forest&& forest, const std::vector<std::int32_t>& material, const Model& model,
                     const MeshOptions& options);

// Background grid for a box: near-cubic cells, about `cells` in total (at least 1 per axis).
std::array<int, 3> background_grid(const Box3& box, std::size_t cells);

// Names of the strategies and balance modes: hulk/mesh/mesh_options.hpp.

}  // namespace hulk
