// Internal pieces of the repair module shared by src/repair*.cpp (plain types only, no CGAL).
#pragma once
#include <cstdint>
#include <vector>

#include "hulk/repair/repair.hpp"
#include "hulk/soup/topology.hpp"

namespace hulk::repair_detail {

// The solid being repaired: indexed triangles with their patch ids (when the soup had them).
struct Work {
  std::vector<Vec3> points;
  std::vector<Tri> tris;
  std::vector<std::uint32_t> patch;  // empty, or one per triangle
  bool has_patch() const { return !patch.empty(); }
  void add(const Tri& t, std::uint32_t patch_id) {
    tris.push_back(t);
    if (has_patch()) patch.push_back(patch_id);
  }
  std::uint32_t patch_of(std::size_t t) const { return has_patch() ? patch[t] : 0; }
  // Removes the triangles with keep[t] == 0, preserving order.
  void keep_only(const std::vector<std::uint8_t>& keep);
  // Drops unused points, keeping the others in their order.
  void compact();
};

// All edge uses sorted by edge: uses of one edge are adjacent.
using soup::EdgeUse;
inline std::vector<EdgeUse> edge_uses(const Work& w) { return soup::edge_uses(w.tris); }

// 1. weld
void weld_exact(Work& w, RepairReport& r);
// Shortest edge between distinct points (0 if none).
double shortest_edge(const std::vector<Vec3>& points, const std::vector<Tri>& tris);
inline double shortest_edge(const Work& w) { return shortest_edge(w.points, w.tris); }
void weld_tolerance(Work& w, double tol, RepairReport& r);

// 2. degenerate (repeated vertex, exactly collinear) and duplicate triangles
void drop_degenerate_and_duplicates(Work& w, RepairReport& r);

// 2b. needle slivers (opt-in)
void collapse_needles(Work& w, double ratio, RepairReport& r);

// 3. consistent orientation per edge-connected component (fewest flips)
void orient_consistently(Work& w, RepairReport& r);

// A hole: v[i] -> v[i+1 mod n] is the boundary edge of triangle owner[i], third vertex third[i].
// The loop runs along the surrounding triangles' orientation; a patch must run against it.
struct Loop {
  std::vector<std::uint32_t> v, owner, third;
  std::size_t size() const { return v.size(); }
};
std::vector<Loop> boundary_loops(const Work& w);
bool collinear_loop(const Work& w, const Loop& loop);
// Closes a zero-area slit by splitting the triangles along its long side at the loop vertices
// lying inside their edges. Skips triangles marked in `touched` (and marks those it splits).
// Returns the number of triangles split.
std::size_t zip_collinear_loop(Work& w, const Loop& loop, std::vector<std::uint8_t>& touched);

// 4. CGAL hole filling without new vertices; returns the triangles added (0: failed)
std::size_t fill_hole(Work& w, const Loop& loop);

// 3b. shells turned outward (positive volume; nested shells alternate)
void orient_outward(Work& w, RepairReport& r);

}  // namespace hulk::repair_detail
