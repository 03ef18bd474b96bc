// Exact auto-partition BSP tree of one closed, outward-oriented solid: side(point) is decided by
// exact predicates on the input doubles only (split vertices stay implicit, never rounded).
// The hulk_fast library (hulk-fast) builds the same code with the inexact kernel instead:
// rounded predicates and split vertices, so its answers may differ near the surface.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "hulk/common/geometry.hpp"
#include "hulk/soup/soup.hpp"
#include "hulk/soup/topology.hpp"

namespace hulk {

enum class Side { Outside, Inside, OnBoundary };

// Hybrid: free axis-aligned median splits while a node holds many fragments, then best-of-k
// auto-partition. Input: the paper's procedure (splitters in input order). Random: random order.
// All orders give identical side() answers; they differ in build time and query cost.
enum class BspOrder { Hybrid, Random, Input };

struct BspOptions {
  BspOrder order = BspOrder::Hybrid;
  unsigned seed = 1;
  // Hybrid: free splits while a node holds more fragments. 32 rather than 24: 6% fewer nodes and
  // 8% fewer split vertices, the 12M pre-pass 20.3 -> 20.2 s (bench_bsp_files: 40 alike, 16, 48
  // and 64 slower), mean depth 23.5 -> 23.8 on the faulted parts.
  std::size_t free_split_threshold = 32;
  // Hybrid: random splitter candidates scored per node. 4 rather than 8: 7% less build time for
  // 1% more nodes, the same mean depth (dike-1M, utm-1M and a faulted part, bench_bsp_files).
  int candidates = 4;
  // Build threads: the top of the tree is split into subtrees built as independent tasks. The
  // subtrees and their order depend on the input only, so the tree is the same for any count.
  unsigned threads = 1;
  // The soup's edge uses, sorted by someone else already (the check): taken when they are
  // exactly soup::edge_uses of the soup's triangles and every edge has two uses (checked, in
  // one pass), else the build sorts its own. The same tree either way.
  const std::vector<soup::EdgeUse>* edge_uses = nullptr;
};

// Calls of one build-time predicate and how many the floating-point filter left to exact
// arithmetic.
struct PredicateCount {
  std::size_t calls = 0, fallbacks = 0;
  PredicateCount& operator+=(const PredicateCount& o) {
    calls += o.calls;
    fallbacks += o.fallbacks;
    return *this;
  }
};

struct BspStats {
  std::size_t triangles = 0;        // non-degenerate input triangles used
  std::size_t dropped_degenerate = 0;
  std::size_t plane_classes = 0;    // groups of edge-adjacent, exactly coplanar triangles
  std::size_t nodes = 0;            // inner nodes (triangle and free splits)
  std::size_t leaves = 0;
  std::size_t free_splits = 0;      // inner nodes with an axis-aligned plane
  std::size_t split_fragments = 0;  // fragments cut in two by a plane
  std::size_t split_vertices = 0;   // implicit vertices created by cuts
  std::size_t max_depth = 0;
  double mean_leaf_depth = 0;
  std::size_t exact_fallbacks = 0;  // build-time predicates the floating-point filter could not decide
  PredicateCount point_predicates;        // input point vs plane (orient3d or axis compare)
  PredicateCount edge_predicates;         // input edge x plane vs plane
  PredicateCount three_plane_predicates;  // three planes' common point vs plane
  std::size_t subtree_tasks = 0;          // subtrees built as independent tasks
  bool edge_uses_given = false;           // BspOptions::edge_uses matched and were taken
  double build_seconds = 0;
  std::size_t memory_bytes = 0;     // retained by the tree (20-byte nodes + the points they use)
  std::size_t peak_transient_bytes = 0;  // build high-water mark beyond the input soup
};

class BspTree {
 public:
  BspTree();
  ~BspTree();
  BspTree(BspTree&&) noexcept;
  BspTree& operator=(BspTree&&) noexcept;

  // `solid` must be closed and outward oriented (repair first). Degenerate (zero-area)
  // triangles are ignored. The tree keeps its own copy of the geometry.
  static BspTree build(const TriangleSoup& solid, const BspOptions& options = {});

  // Exact. Thread-safe (no mutable state).
  Side side(Vec3 p) const;
  // Where queries for points of a closed box may start: the first node, descending from `from`
  // (the root by default), whose plane does not leave the whole box strictly on one side (all 8
  // corners, exactly). Every point of the box takes the same path down to it, so
  // side(p, entry(box)) == side(p) for p in the box. Many queries in one small box (the
  // misassigned-volume samples of a cell) skip the top of the tree.
  using NodeId = std::uint32_t;
  NodeId entry(const Box3& box) const;
  NodeId entry(const Box3& box, NodeId from) const;
  Side side(Vec3 p, NodeId entry) const;
  // side(points[k], entry) for every k, into out[k] (out.size() == points.size()): one descent
  // for all of them, which splits the set where a plane separates it, so each node's plane is
  // set up once for the points that reach it. For many points in one small box.
  void sides(std::span<const Vec3> points, NodeId entry, std::span<Side> out) const;
  // The same for the points points[ids[k]] only, as bits of seen[ids[k]] (which the call
  // clears first): 1 an in leaf reached, 2 an out leaf; 3 is OnBoundary, 1 Inside, 0 or 2
  // Outside. No copies of the points and no Side array: the sampler's inner loop.
  void sides(std::span<const Vec3> points, std::span<const std::uint32_t> ids, NodeId entry,
             std::span<std::uint8_t> seen) const;
  const BspStats& stats() const;
  // Bounding box of the triangles; side() is Outside for every point not in it (closed box).
  const Box3& bounds() const;
  // Number of tree nodes side(p) evaluates (for benchmarks).
  std::size_t query_nodes_visited(Vec3 p) const;

 struct Impl;  // defined inside the module only

 private:
  std::unique_ptr<Impl> impl_;
};

// The predicate kernel this library was built with: "exact" (hulk, hulk-robust) or "inexact"
// (hulk_fast, hulk-fast: plain double predicates and rounded split vertices, for comparison).
const char* kernel_name();

// "hybrid" | "random" | "input"; throws InputError otherwise.
BspOrder parse_bsp_order(const std::string& name);
const char* to_string(BspOrder order);
const char* to_string(Side side);

// Exact predicates on implicit points, exposed for tests. Signs follow CGAL::orientation:
// +1 when the point lies on the positive side of plane (q0,q1,q2) (where (q1-q0)x(q2-q0) points).
namespace bsp_detail {
struct Plane3 {
  Vec3 a, b, c;
};
// Sign of the point where line (a,b) meets plane p (a, b strictly on opposite sides of p).
int side_of_edge_plane_point(Vec3 a, Vec3 b, const Plane3& p, const Plane3& q);
// Sign of the common point of three planes f, p1, p2 (independent) w.r.t. plane q.
int side_of_three_plane_point(const Plane3& f, const Plane3& p1, const Plane3& p2,
                              const Plane3& q);
// Exact orientation of an input point.
int orientation(Vec3 a, Vec3 b, Vec3 c, Vec3 p);
// The same through the per-plane filter the build uses (the plane's part computed once);
// *fallbacks counts the points it left to the exact evaluation.
int orientation_per_plane(Vec3 a, Vec3 b, Vec3 c, Vec3 p, std::size_t* fallbacks = nullptr);
}  // namespace bsp_detail

}  // namespace hulk
