// Defect detection for solids given as triangle soups, and overlap detection between solids.
// Every decision is exact (CGAL filtered predicates on the input doubles); nothing is written.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hulk/common/geometry.hpp"
#include "hulk/soup/soup.hpp"
#include "hulk/soup/topology.hpp"

namespace hulk {

// One defect kind: how many offending entities (triangles, edges, vertices or triangle pairs,
// see the field comments) and the smallest few triangle indices involved.
struct Defect {
  std::size_t count = 0;
  std::vector<std::size_t> triangles;  // ascending, at most CheckOptions::examples
  bool any() const { return count != 0; }
};

struct CheckOptions {
  std::size_t examples = 5;     // offending triangle indices kept per defect kind
  bool self_intersections = true;
  // Parts of one solid against each other. The mesher does not need it: each part has its own
  // BSP tree and the solid is their union, overlapping or not.
  bool part_overlaps = true;
  unsigned threads = 0;         // 0: std::thread::hardware_concurrency()
  // Stop at the first stage that finds a defect (topology, then the volume sign), leaving the
  // later ones unchecked: for callers that only ask valid(), such as the repair's first look,
  // which then costs an inverted or unclosed solid no self-intersection pass.
  bool stop_at_first_defect = false;
  // When set, receives the edge uses (soup::edge_uses) the topology stage sorted: one list per
  // part, in file order, or one for a solid checked whole; each on the triangles as the part's
  // soup numbers them. The mesher's pre-pass hands them to the BSP build of the same triangles,
  // which sorted them again (BspOptions::edge_uses, taken only when they match).
  std::vector<std::vector<soup::EdgeUse>>* edge_uses = nullptr;
};

struct SolidCheck {
  std::string name;
  std::vector<std::string> files;
  std::size_t triangles = 0;
  std::size_t vertices = 0;     // distinct points used by the triangles (exact coordinates)
  Box3 bbox;

  Defect degenerate;            // triangles: repeated vertex or three collinear points
  Defect duplicate;             // triangles with the vertex set of an earlier one (any order)
  Defect boundary_edges;        // edges used by one triangle
  std::size_t boundary_loops = 0;  // connected components of the boundary-edge graph
  Defect non_manifold_edges;    // edges used by more than two triangles
  Defect non_manifold_vertices; // vertices whose triangle fan is not one edge-connected fan
  Defect inconsistent_edges;    // edges used twice in the same direction
  Defect self_intersections;    // count = triangle pairs that intersect beyond shared features
  std::vector<std::array<std::size_t, 2>> self_intersection_pairs;  // smallest few pairs
  bool self_intersections_checked = false;

  // A solid read from several files that are each closed is checked part by part (a faulted
  // formation: separate bodies, possibly touching each other); otherwise as one surface.
  std::size_t parts = 1;
  Defect overlapping_parts;     // pairs of parts whose interiors intersect

  std::size_t shells = 0;       // edge-connected components (degenerate-free triangles)
  Defect misoriented_shells;    // shells oriented against their nesting depth (inverted shell,
                                // or a positive shell inside another); triangles: one per shell
  bool nesting_checked = false;  // nesting decided (exact); valid() requires it

  double volume = 0;            // divergence theorem; its sign is exact
  int volume_sign = 0;          // -1, 0, +1 (exact)

  bool closed() const { return !boundary_edges.any(); }
  bool manifold() const { return !non_manifold_edges.any() && !non_manifold_vertices.any(); }
  bool oriented() const { return !inconsistent_edges.any(); }
  // Closed, 2-manifold, consistently and outward oriented, free of degenerate, duplicate and
  // self-intersecting triangles, shells oriented by nesting, parts not overlapping.
  bool valid() const;
};

// Checks one solid. The soup need not be welded: points are compared on exact coordinates.
SolidCheck check_solid(const TriangleSoup& soup, const CheckOptions& options = {});

// Two solids whose interiors intersect, with the evidence that proves it.
struct Overlap {
  std::size_t a = 0, b = 0;                 // indices into the solid list, a < b
  std::size_t crossing_pairs = 0;           // triangle pairs whose relative interiors cross
  std::size_t coincident_pairs = 0;         // coplanar triangle pairs overlapping in area, same side
  std::size_t wedge_edges = 0;              // shared edges where one solid's face enters the other
  std::size_t inside_vertices = 0;          // vertices of one found strictly inside the other
  std::size_t witness_points = 0;           // sample points found strictly inside both
  bool a_in_b = false;                      // a vertex of a lies strictly inside b
  bool b_in_a = false;
  std::vector<std::array<std::size_t, 2>> examples;  // (triangle of a, triangle of b), smallest
  std::string kind() const;                 // short human description of the evidence
};

struct OverlapReport {
  std::vector<Overlap> overlaps;
  std::size_t pairs_checked = 0;            // solid pairs with intersecting bounding boxes
  std::vector<std::size_t> skipped;         // solids left out (not closed, oriented 2-manifolds)
};

// Which pairs of solids overlap. Solids touching along shared faces, edges or vertices (adjacent
// formations) do not overlap. `checks[i]` must be check_solid(solids[i]); solids that are not
// closed consistently oriented 2-manifolds are skipped (listed in `skipped`).
OverlapReport check_overlaps(const std::vector<TriangleSoup>& solids,
                             const std::vector<SolidCheck>& checks,
                             const CheckOptions& options = {});
// The same on solids held elsewhere. `inside(i, p)`, when given, is an exact point test of solid
// i (+1 strictly inside, 0 on its surface, -1 outside) used instead of building one (a mesher
// has its BSP trees); it is asked only about solids that are one closed part.
using InsideFn = std::function<int(std::size_t solid, Vec3 p)>;
OverlapReport check_overlaps(const std::vector<const TriangleSoup*>& solids,
                             const std::vector<SolidCheck>& checks, const CheckOptions& options,
                             const InsideFn& inside);

nlohmann::json to_json(const SolidCheck& check);
nlohmann::json to_json(const OverlapReport& report, const std::vector<SolidCheck>& checks);
std::string to_text(const SolidCheck& check);
std::string to_text(const OverlapReport& report, const std::vector<SolidCheck>& checks);

}  // namespace hulk
