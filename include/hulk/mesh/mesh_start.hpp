// What a run of the cycles starts from and how a cycle's per-material figures are made, shared
// by the serial cycle loop (run_mesher) and the distributed one (hulk/p4est): both must choose
// the same grid and report the same numbers.
#pragma once
#include <array>
#include <cstddef>
#include <map>
#include <string>

#include "hulk/mesh/accuracy.hpp"
#include "hulk/mesh/mesher.hpp"

namespace hulk {

struct MeshStart {
  Box3 box;
  std::array<int, 3> roots{};
  int initial_refinement = 0;  // R: the start grid is the roots refined R times
  int max_level = 0;           // the lattice level of the forest
  int cycles = 0;
  std::size_t max_cells = 0;   // 0: none
  bool adaptive = false;
  double eps_squared = 0;
  bool box_holds_solids = true;
  std::map<int, double> exact;  // exact volume per material (Model::material_volumes)
  // Solids that tile the box leave no background but a gap from the rounding of their vertices
  // (float32 in STL): a background no larger than this is such a sliver, not a formation.
  double rounding_gap = 0;
};

// Checks the options against the model and chooses the root grid, initial refinement and finest
// level; fills the matching fields of `res` (grid, roots, thickness, eps, limits). Throws
// InputError/ModelError as run_mesher does.
MeshStart plan_mesh_start(const Model& model, const MeshOptions& opt, MeshResult& res);

// Refuses a forest of `leaves` leaves (the start grid, or a cycle's prediction) that would
// overflow the 32-bit indices or exceed the predicted memory (InputError naming `what`).
void check_leaf_count(unsigned __int128 leaves, const MeshOptions& opt, const std::string& what);

// Per material, what a cycle's figures are computed from: exact sums, so partial tallies (per
// thread or per rank) add up to the same figures in any order.
struct MaterialTally {
  unsigned __int128 units = 0;  // volume in finest-lattice cells
  std::size_t cells = 0;
  int finest_level = 0;
};
// Fills r.materials (names, meshed and exact volumes, deviation, finest cell) from the tallies.
void fill_material_figures(CycleReport& r, const std::map<int, MaterialTally>& tally, const Vec3& lattice_spacing,
                           int lattice_level, const Model& model, const MeshStart& start);

// The misassigned-volume figures of r (per material, as % of its exact volume; of the box).
void add_accuracy_figures(CycleReport& r, const AccuracyEstimate& acc, double box_volume);

// Every formation within the targets (what stops `adaptive`).
bool all_within_targets(const CycleReport& r, const AccuracyTargets& t);

}  // namespace hulk
