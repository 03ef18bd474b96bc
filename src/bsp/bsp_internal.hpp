// Internal to the bsp module: plane descriptions and the exact predicates on implicit points.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "common/orient_filter.hpp"
#include "hulk/common/geometry.hpp"

namespace hulk::bspi {

// A plane as the predicates see it: through three input points (a, b, c), or axis-aligned:
// sgn * (x[axis] - value), sgn = +-1. Triangle planes that happen to be axis-aligned use the
// second form, which makes input points exact comparisons (layered models are full of them).
struct PlaneD {
  Vec3 a, b, c;
  int axis = -1;
  int sgn = 1;
  double value = 0;
};

// Sign of a point against an axis-aligned plane (q.axis >= 0): one exact comparison.
inline int side_of_axis_point(const PlaneD& q, Vec3 p) {
  const double v = p[q.axis];
  return v > q.value ? q.sgn : (v < q.value ? -q.sgn : 0);
}
// Sign (+1 front / -1 back / 0 on) of an input point. *fallbacks counts filter failures.
int side_of_point(const PlaneD& q, Vec3 p, std::size_t& fallbacks);
// Sign of the point where input line (a,b) meets plane p (a, b strictly on opposite sides).
int side_of_edge_point(Vec3 a, Vec3 b, const PlaneD& p, const PlaneD& q, std::size_t& fallbacks);
// Sign of the common point of three independent planes.
int side_of_three_point(const PlaneD& f, const PlaneD& p1, const PlaneD& p2, const PlaneD& q,
                        std::size_t& fallbacks);

// CGAL Epick orientation (exact): +1 when p is on the side where (b-a)x(c-a) points.
int orient3d_exact(Vec3 a, Vec3 b, Vec3 c, Vec3 p);

using detail::orient3d_bound_sign;

// The same sign, first from Shewchuk's orient3d with its static error bound (inline: it is the
// inner loop of queries); *fallbacks counts the cases it leaves to the exact evaluation.
inline int orient3d_filtered(Vec3 a, Vec3 b, Vec3 c, Vec3 p, std::size_t& fallbacks) {
  double adx = a.x - p.x, bdx = b.x - p.x, cdx = c.x - p.x;
  double ady = a.y - p.y, bdy = b.y - p.y, cdy = c.y - p.y;
  double adz = a.z - p.z, bdz = b.z - p.z, cdz = c.z - p.z;
  double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  double cdxady = cdx * ady, adxcdy = adx * cdy;
  double adxbdy = adx * bdy, bdxady = bdx * ady;
  double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
  double perm = (std::fabs(bdxcdy) + std::fabs(cdxbdy)) * std::fabs(adz) +
                (std::fabs(cdxady) + std::fabs(adxcdy)) * std::fabs(bdz) +
                (std::fabs(adxbdy) + std::fabs(bdxady)) * std::fabs(cdz);
  if (const int s = orient3d_bound_sign(det, perm)) return -s;  // Shewchuk's sign is the opposite of ours
  ++fallbacks;
  return orient3d_exact(a, b, c, p);
}

// The same determinant in plain doubles, its rounded sign taken as the answer: what a
// floating-point build does, and what the reference build exists to check.
inline int orient3d_double(Vec3 a, Vec3 b, Vec3 c, Vec3 p) {
  double adx = a.x - p.x, bdx = b.x - p.x, cdx = c.x - p.x;
  double ady = a.y - p.y, bdy = b.y - p.y, cdy = c.y - p.y;
  double adz = a.z - p.z, bdz = b.z - p.z, cdz = c.z - p.z;
  double det = adz * (bdx * cdy - cdx * bdy) + bdz * (cdx * ady - adx * cdy) +
               cdz * (adx * bdy - bdx * ady);
  return det < 0 ? 1 : (det > 0 ? -1 : 0);
}

#ifndef HULK_INEXACT
// orient3d_filtered's sign for many points against one plane (a, b, c): the shared filter, and
// the exact evaluation for what it leaves undecided.
struct PointSideFilter : detail::PlaneSideFilter {
  PointSideFilter() = default;
  PointSideFilter(Vec3 pa, Vec3 pb, Vec3 pc) : PlaneSideFilter(pa, pb, pc) {}
  int side(Vec3 p, std::size_t& fallbacks) const {
    if (const int s = proven_side(p)) return s;
    ++fallbacks;
    return orient3d_exact(a, b, c, p);
  }
};
#endif

// The kernel switch. HULK_INEXACT (hulk-fast) is set only on the kernel translation units
// (bsp_predicates, bsp_fragment, bsp_query, distance); the inline namespace gives the two
// variants different symbols, so a common object can never silently pick up the other one.
#ifdef HULK_INEXACT
inline namespace inexact_kernel {
constexpr bool kExactKernel = false;
inline int orient3d(Vec3 a, Vec3 b, Vec3 c, Vec3 p, std::size_t&) { return orient3d_double(a, b, c, p); }
}  // namespace inexact_kernel
#else
inline namespace exact_kernel {
constexpr bool kExactKernel = true;
inline int orient3d(Vec3 a, Vec3 b, Vec3 c, Vec3 p, std::size_t& fallbacks) {
  return orient3d_filtered(a, b, c, p, fallbacks);
}
}  // namespace exact_kernel
#endif

// Sign of the 2D orientation of (a,b,c) projected by dropping `axis`, oriented so that it is the
// `axis` component of (b-a)x(c-a).
int orient2d_axis(Vec3 a, Vec3 b, Vec3 c, int axis);

// Builds the predicate form of a triangle's plane (detects axis-aligned planes).
PlaneD triangle_plane(Vec3 a, Vec3 b, Vec3 c);

// Rounded constructions of the implicit points, in plain doubles. The exact kernel uses them
// for splitter heuristics only; the inexact kernel classifies them as if they were the points.
// Where input line (a,b) meets plane p (clamped to the segment; the midpoint if parallel).
Vec3 edge_plane_point(Vec3 a, Vec3 b, const PlaneD& p);
// The common point of three planes by Cramer's rule; `fallback` if singular or not finite.
Vec3 three_plane_point(const PlaneD& f, const PlaneD& p1, const PlaneD& p2, Vec3 fallback);

}  // namespace hulk::bspi

#include <vector>

#include "hulk/bsp/bsp.hpp"

namespace hulk::bspi {

// Child links: a node index, or one of the two leaf labels.
constexpr std::uint32_t kLeafOut = 0xFFFFFFFEu;
constexpr std::uint32_t kLeafIn = 0xFFFFFFFFu;
// Node::plane with this bit set: index of a free axis-aligned plane; else a triangle index.
constexpr std::uint32_t kFreeBit = 0x80000000u;

struct Node {
  std::uint32_t plane, front, back;  // 12 bytes
};
struct FreePlane {
  double value;
  int axis;
};

// Per-triangle plane shape: -1 general, else axis + 4 if the normal points to -axis.
inline PlaneD plane_of_triangle(const std::vector<Vec3>& pts, const Tri& t, std::int8_t code) {
  PlaneD p;
  p.a = pts[t[0]];
  p.b = pts[t[1]];
  p.c = pts[t[2]];
  if (code >= 0) {
    p.axis = code & 3;
    p.sgn = (code & 4) ? -1 : 1;
    p.value = p.a[p.axis];
  }
  return p;
}
inline PlaneD plane_of_free(const FreePlane& f) {
  PlaneD p;
  p.axis = f.axis;
  p.sgn = 1;
  p.value = f.value;
  return p;
}

}  // namespace hulk::bspi

namespace hulk {
struct BspTree::Impl {
  // Build-time form (freed by finalize()).
  std::vector<Vec3> points;
  std::vector<Tri> tris;            // non-degenerate input triangles; node planes index these
  std::vector<std::int8_t> shape;   // per triangle: plane shape code (see plane_of_triangle)
  std::vector<bspi::Node> nodes;
  std::vector<bspi::FreePlane> free_planes;
  // Query form: nodes in depth-first order carrying their plane inline (three point indices, or
  // an axis and a coordinate), points renumbered in order of first use, so a descent touches
  // about one node record and one run of points per level.
  struct QNode {
    std::uint32_t w[5];  // w[0]: point index, or kAxisTag | axis | 4 if the normal is -axis;
                         // w[1], w[2]: point indices, or the coordinate's bits; w[3], w[4]: links
  };
  static constexpr std::uint32_t kAxisTag = 0x80000000u;
  std::vector<QNode> qnodes;
  std::vector<Vec3> qpoints;
  std::uint32_t root = bspi::kLeafOut;
  Box3 box;  // of the triangles' corners: a point outside it is outside, no descent needed
  BspStats stats;

  void finalize();
  int node_side(const QNode& n, Vec3 p) const;
};
}  // namespace hulk
