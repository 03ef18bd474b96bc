// The refinement cycles on a distributed p8est forest (p4est, MPI): the same decisions as
// run_mesher, made per rank on its own leaves (the adaptive selection by need and budget, which
// need every candidate in order, on the candidates gathered to every rank), with p4est doing the
// refinement, the 2:1 balance, the ghost layer and the partition. Every rank holds the whole model (BSP trees and surface
// index): the mesh is what grows, the model does not.
#pragma once
#include <mpi.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hulk/mesh/mesher.hpp"

namespace hulk::p4est {

// libsc + p4est set up (quiet logging) for the life of the object; one per process.
class Session {
 public:
  explicit Session(MPI_Comm comm);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

// A leaf in the serial forest's terms: anchor on the global lattice, level, material.
struct LeafRecord {
  std::uint32_t x = 0, y = 0, z = 0;
  std::int32_t material = 0;
  std::uint32_t level = 0;
};

// What the MPI run moved per cycle (this rank's view, summed over ranks in the totals).
struct CycleTraffic {
  std::uint64_t ghost_quadrants = 0;    // received in the cycle's ghost layers (all ranks)
  std::uint64_t ghost_bytes = 0;        // their quadrants plus exchanged payloads
  std::uint64_t shipped_quadrants = 0;  // moved by the partition after the cycle (p8est_partition)
  std::uint64_t shipped_bytes = 0;      // their quadrants plus payloads
  std::uint64_t gather_bytes = 0;       // leaves sent to rank 0 at the end (last cycle only)
  // Adaptive: refine candidates gathered to every rank for the selection by need and the budget,
  // how many select_by_need kept, and the records' bytes (what every rank receives; each rank
  // sends its own share).
  std::uint64_t candidates = 0;
  std::uint64_t selected = 0;
  std::uint64_t candidate_bytes = 0;
};

struct DistributedResult {
  // Same on every rank: the per-cycle report (figures reduced over ranks), stop reason, grid.
  // On rank 0 after a gather: forest and material equal to run_mesher's.
  MeshResult result;
  std::vector<LeafRecord> local;  // this rank's leaves at the end, in p4est order
  std::vector<CycleTraffic> traffic;
  std::uint64_t global_cells = 0;
  std::size_t peak_local_cells = 0;  // largest leaf count this rank held during the run
};

// Collective over `comm`. Every strategy. `gather`:
// rank 0 receives every leaf and builds result.forest / result.material.
DistributedResult run_mesher_p4est(MPI_Comm comm, const Model& model, const MeshOptions& options, bool gather,
                                   const ProgressFn& progress = {});

// Rank 0 side of the gather: the serial Forest whose leaves are `leaves` (any order; sorted here)
// with their materials. Throws std::logic_error when the leaves do not form a balanced forest
// on that root grid.
Forest forest_from_leaves(const Box3& box, const std::array<int, 3>& roots, int lattice_level, Balance balance,
                          std::vector<LeafRecord>& leaves, std::vector<std::int32_t>& material);

// Per-rank VTU pieces `<stem>_<rank>.vtu` and, from rank 0, the index `<stem>.pvtu` (path given
// with the .pvtu extension). Collective. Cells carry material, level and rank; cells of
// `drop_material` (the background with --drop-background) are left out.
void write_pvtu(MPI_Comm comm, const std::string& pvtu_path, const Forest& geometry,
                const std::vector<LeafRecord>& local, std::optional<std::int32_t> drop_material = std::nullopt);

}  // namespace hulk::p4est
