// STL repair pre-pass: safe fixes of one solid, each change counted, then a re-check.
//
// Steps, in order (issue 6):
//  1. weld: exact duplicates always; with weld_tol, points closer than it are merged onto the
//     first one in input order (no new coordinates); a tolerance >= half the shortest edge is
//     refused since it would collapse real edges;
//  2. drop triangles with a repeated vertex or three exactly collinear points and exact
//     duplicates (same vertex set); a collinear "cap" whose removal leaves a zero-area slit is
//     closed by splitting the neighbouring triangle at the cap's middle vertex (no new points);
//     with sliver_ratio, needles have their short edge collapsed where that keeps the surface
//     a closed 2-manifold and turns no triangle over;
//  3. orient every shell consistently (fewest flips), later outward (positive volume, cavities
//     negative);
//  4. close holes of at most max_hole_edges edges with CGAL's Liepa triangulation (minimal max
//     dihedral angle, then area), which adds no vertices, so float32-exact input stays exact;
//  5. re-check with check_solid: anything left (large holes, self-intersections, ...) makes the
//     repair fail with a RepairError naming it, and the solid is left untouched.
#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hulk/check/check.hpp"
#include "hulk/common/error.hpp"
#include "hulk/surface_io/stl.hpp"

namespace hulk {

struct RepairOptions {
  std::optional<double> weld_tol;   // absolute distance in model units; none: exact welding only
  std::size_t max_hole_edges = 32;  // larger holes are reported, not filled
  double sliver_ratio = 0;          // > 0: collapse needles whose shortest edge is below this
                                    // times their longest (moves a vertex; off by default)
  bool recheck = true;              // step 5 (tests may switch it off to inspect a partial repair)
  CheckOptions check;               // options of the step-5 check (threads, examples)
};

struct RepairReport {
  std::string name;
  std::size_t triangles_in = 0, vertices_in = 0;
  std::size_t triangles_out = 0, vertices_out = 0;

  // 1. weld
  std::size_t exact_welded = 0;       // points merged because their coordinates were equal
  std::optional<double> weld_tol;
  std::size_t tol_welded = 0;         // points merged onto another within weld_tol
  double max_weld_move = 0;           // largest distance a point moved
  double shortest_edge = 0;           // shortest non-zero triangle edge before tolerance welding

  // 2. degenerate and duplicate triangles
  std::size_t degenerate_dropped = 0; // repeated vertex (also after welding)
  std::size_t collinear_dropped = 0;  // three distinct, exactly collinear points (caps, needles)
  std::size_t caps_split = 0;         // neighbours split at a dropped cap's middle vertex
  std::size_t duplicates_dropped = 0; // same vertex set as an earlier triangle
  std::size_t needles_collapsed = 0;  // short edges collapsed (sliver_ratio), two triangles each
  double max_needle_move = 0;         // longest edge so collapsed

  // 3. orientation
  std::size_t shells = 0;             // edge-connected shells of the result
  std::size_t triangles_flipped = 0;  // flipped to agree with the rest of their shell
  std::size_t shells_inverted = 0;    // whole shells turned outward (or inward for cavities)
  std::size_t non_orientable = 0;     // shells where no consistent orientation exists

  // 4. holes
  std::vector<std::size_t> holes_closed;     // edge count of every hole closed
  std::size_t hole_triangles_added = 0;
  std::vector<std::size_t> holes_too_large;  // edge count of holes left open (over the limit)
  std::vector<std::size_t> holes_failed;     // holes the triangulation could not close

  // several files that each repair into a closed surface are repaired one by one (a faulted
  // formation's blocks may touch along the fault: their shared faces are not duplicates)
  std::size_t parts = 1;

  // volumes by the divergence theorem (the input as given, and the result)
  double volume_before = 0, volume_after = 0;
  bool float_exact = true;            // every output coordinate is exactly a float32

  // 5. re-check
  bool checked = false;
  bool ok = false;                    // the result passes check_solid (valid())
  std::vector<std::string> remaining; // what is left when !ok, one item per defect kind

  double seconds_repair = 0, seconds_check = 0;  // wall-clock time of steps 1-4 and of step 5

  bool changed() const;
  std::string summary() const;        // one line: "solid 'x': welded 12, flipped 3, ..."
  std::string to_text() const;        // several lines, every change
};

nlohmann::json to_json(const RepairReport& report);

// Thrown when the repaired solid still fails the check; carries the full report.
struct RepairError : ModelError {
  RepairReport report;
  RepairError(const std::string& message, RepairReport r)
      : ModelError(message), report(std::move(r)) {}
};

// Repairs `solid` in place. Throws ModelError for a refused weld tolerance and RepairError when
// the result does not pass the check; in both cases `solid` is left unchanged.
RepairReport repair_solid(TriangleSoup& solid, const RepairOptions& options = {});

// Signed enclosed volume by the divergence theorem (relative to the bounding-box centre).
double signed_volume(const TriangleSoup& soup);

}  // namespace hulk
