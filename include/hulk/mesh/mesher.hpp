// The refinement cycles of the paper (Algorithm 1): classify leaves by their centres, flag
// refine/coarsen by face-neighbour materials, stop refining within eps of the surface, balance,
// adapt; with a quality report per cycle.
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

enum class Strategy { Paper, Uniform };

struct MeshOptions {
  std::optional<Box3> box;                   // default: the model's bounding box
  std::optional<std::array<int, 3>> grid;    // background grid (before coarsening to roots)
  std::size_t cells = 32768;                 // background cell count when no grid is given
  int initial_refinement = 2;                // roots = grid coarsened this many times
  int cycles = 4;
  std::size_t max_cells = 0;                 // 0: no budget
  double eps_factor = 0.005;                 // eps = factor * max extent of the box
  int max_level = -1;                        // -1: initial_refinement + cycles
  Balance balance = Balance::Vertex;
  Strategy strategy = Strategy::Paper;
  unsigned threads = 1;                      // 0: all hardware threads
};

struct PhaseTimes {
  double classify = 0;  // material of new leaves (inherited or BSP query)
  double flag = 0;      // neighbour test and the eps criterion
  double balance = 0;   // planning the adapt with the 2:1 ripple (also gives the predicted count)
  double refine = 0;    // building the adapted forest
  double report = 0;    // volumes and distances of interface cells
};

struct MaterialFigures {
  std::string name;
  std::size_t cells = 0;
  double volume = 0;         // meshed volume
  double exact_volume = 0;   // from the solids (NaN when unknown, e.g. background of a cut box)
  double deviation_percent = 0;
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
  std::size_t queries = 0;    // BSP classifications this cycle
  std::size_t inherited = 0;  // leaves that took their material without a query
  std::size_t flagged_refine = 0, flagged_coarsen = 0, eps_stopped = 0;
  PhaseTimes times;
  double seconds = 0;  // wall time of the cycle
};

struct MeshResult {
  Forest forest;
  std::vector<std::int32_t> material;  // per leaf
  std::vector<CycleReport> cycles;     // cycle 0 = the initial mesh, then one per adapt
  std::string stop_reason;             // "cycles", "max-cells", "no change"
  std::array<int, 3> grid{};           // background grid actually used
  std::array<int, 3> roots{};
  int initial_refinement = 0;
  double eps = 0;
};

using ProgressFn = std::function<void(const CycleReport&)>;

MeshResult run_mesher(const Model& model, const MeshOptions& options, const ProgressFn& progress = {});

// Background grid for a box: near-cubic cells, about `cells` in total (at least 1 per axis).
std::array<int, 3> background_grid(const Box3& box, std::size_t cells);

}  // namespace hulk
