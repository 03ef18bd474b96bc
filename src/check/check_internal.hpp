// Internal pieces of the check module shared by src/check_*.cpp (plain types only, no CGAL).
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "hulk/check/check.hpp"
#include "hulk/soup/nesting.hpp"
#include "hulk/soup/topology.hpp"
#include "hulk/soup/volume.hpp"

namespace hulk::detail {

constexpr std::uint32_t kNone = soup::kNoShell;

// A soup re-indexed on exact coordinates, with per-triangle flags the later stages need.
struct Prepared {
  std::vector<Vec3> points;              // distinct points, in order of first use
  std::vector<Tri> tris;                 // indices into points, same order as the input
  std::vector<std::uint8_t> degenerate;  // repeated vertex or collinear
  std::vector<std::uint8_t> skip;        // degenerate or a later duplicate: not intersected
  std::vector<std::uint32_t> shell;      // shell id, kNone for triangles with a repeated vertex
  std::size_t shells = 0;
  std::vector<soup::EdgeUse> edges;      // kept only for CheckOptions::edge_uses
};

// Welds (unless `welded`: the soup's points are distinct already), finds degenerate/duplicate
// triangles and the edge/vertex topology, fills `out`.
void analyze_topology(const TriangleSoup& soup, const CheckOptions& opt, Prepared& prep,
                      SolidCheck& out, bool welded = false);
// The geometric stages after the topology: volumes, self-intersections, shell nesting.
void check_geometry(const Prepared& prep, const CheckOptions& opt, SolidCheck& out);

// A defect the topology stage finds.
inline bool topology_defect(const SolidCheck& c) {
  return c.degenerate.any() || c.duplicate.any() || !c.closed() || !c.manifold() || !c.oriented();
}
// What stop_at_first_defect stops at: a topology defect, or a volume that is not positive
// (0 also when the check stopped before the volumes).
inline bool early_defect(const SolidCheck& c) { return topology_defect(c) || c.volume_sign <= 0; }

// check_solid on one surface (no splitting into parts).
SolidCheck check_part(const TriangleSoup& soup, const CheckOptions& opt);

// The files of a multi-file solid as separate parts, when each file is a closed surface on its
// own; empty otherwise (one file, or files that are patches of one surface). The soup is welded
// once (`weld`, when parts are returned); each part's topology comes with it.
struct Part {
  TriangleSoup soup;               // re-indexed on the (distinct) points it uses
  std::vector<std::uint32_t> tri;  // index in the whole soup of each part triangle
  Prepared prep;                   // its topology stage (analyze_topology)
  SolidCheck check;                // what that stage found
};
std::vector<Part> split_parts(const TriangleSoup& soup, const CheckOptions& opt, WeldMap* weld = nullptr);

// Pairs of non-skipped triangles that intersect beyond the vertices/edge they share.
struct PairList {
  std::size_t count = 0;
  std::vector<std::array<std::size_t, 2>> smallest;  // ascending (i < j)
};
PairList find_self_intersections(const Prepared& prep, std::size_t examples, unsigned threads);

// Reversed twins across units: two triangles of different units on the same three points (ids
// shared across units) in opposite cyclic order, as at a conforming interface. Per unit, per
// triangle: the unit holding its twin, or kNone. Only exact pairs are marked (three or more
// triangles on one point set mark nothing); skipped triangles take no part.
//
// Why the overlap check may leave a twin out: let ta in A repeat tm in B reversed. Every
// predicate it asks of (ta, tb), tb in B, depends on the point sets and shared corners only, not
// on the corners' order, so it has the answer it has for (tm, tb), two triangles of B. When B's
// check found no self-intersection, degenerate or duplicate triangle (asking the same
// predicates), those meet in nothing beyond shared corners and edges, and tb = tm only with the
// opposite orientation to ta: the pair classifies as no contact, and no evidence is lost.
std::vector<std::vector<std::uint32_t>> reversed_twins(const std::vector<const std::vector<Tri>*>& tris,
                                                       const std::vector<const std::vector<std::uint8_t>*>& skip);

// Calls f(thread, i, j), i < j, once for every pair of boxes that meet (closed boxes); with a
// non-empty `group`, only for pairs in different groups. f runs on up to `threads` threads.
void for_box_pairs(const std::vector<Box3>& boxes, const std::vector<std::uint8_t>& group,
                   unsigned threads, const std::function<void(unsigned, std::uint32_t, std::uint32_t)>& f);

// Signed volume of every shell and of the whole soup; signs are exact.
using Volumes = soup::ShellVolumes;
inline Volumes exact_volumes(const Prepared& prep) {
  return soup::exact_volumes(prep.points, prep.tris, prep.shell, prep.shells);
}

using soup::InsideTester;

// Keeps the k smallest values seen (deterministic examples whatever the enumeration order).
template <class T>
void keep_smallest(std::vector<T>& v, const T& x, std::size_t k) {
  if (k == 0) return;
  if (v.size() == k && !(x < v.back())) return;
  auto it = std::lower_bound(v.begin(), v.end(), x);
  if (it != v.end() && *it == x) return;
  v.insert(it, x);
  if (v.size() > k) v.pop_back();
}

}  // namespace hulk::detail
