// AABB tree over a solid's triangles, storing only triangle indices (4 bytes a primitive) and
// building Triangle_3 on demand, so a 12-million-triangle model does not hold a second copy.
#include "hulk/distance/distance.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#ifdef HULK_INEXACT
#include <CGAL/Simple_cartesian.h>
#else
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mpzf.h>
#endif

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/orient_filter.hpp"
#include "common/running_error.hpp"

namespace hulk {
namespace {

// A kernel translation unit. Exact (hulk-robust): Epick, whose predicates (sphere and box
// against triangle) are filtered and exact. HULK_INEXACT (hulk-fast): the same tests evaluated
// in plain doubles (rounded squared distance <= eps^2, rounded box-triangle separation tests).
// The eps test is ours (triangle_within below) in both kernels.
#ifdef HULK_INEXACT
using K = CGAL::Simple_cartesian<double>;
#else
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
#endif

struct IdIterator;

struct TrianglePrimitive {
  using Id = std::uint32_t;
  using Point = K::Point_3;
  using Datum = K::Triangle_3;
  using Shared_data = const TriangleSoup*;

  Id index = 0;
  TrianglePrimitive() = default;
  TrianglePrimitive(IdIterator it, Shared_data);
  Id id() const { return index; }
  static Point point(const TriangleSoup* s, std::uint32_t v) {
    const Vec3& p = s->points[v];
    return {p.x, p.y, p.z};
  }
  Datum datum(Shared_data s) const {
    const Tri& t = s->triangles[index];
    return {point(s, t[0]), point(s, t[1]), point(s, t[2])};
  }
  Point reference_point(Shared_data s) const { return point(s, s->triangles[index][0]); }
  static Shared_data construct_shared_data(const TriangleSoup* s) { return s; }
};

using Traits = CGAL::AABB_traits<K, TrianglePrimitive>;
using Tree = CGAL::AABB_tree<Traits>;

struct IdIterator {
  using iterator_category = std::forward_iterator_tag;
  using value_type = std::uint32_t;
  using difference_type = std::ptrdiff_t;
  using pointer = const std::uint32_t*;
  using reference = std::uint32_t;
  std::uint32_t i;
  std::uint32_t operator*() const { return i; }
  IdIterator& operator++() {
    ++i;
    return *this;
  }
  IdIterator operator++(int) { return {i++}; }
  bool operator==(const IdIterator& o) const { return i == o.i; }
  bool operator!=(const IdIterator& o) const { return i != o.i; }
};

TrianglePrimitive::TrianglePrimitive(IdIterator it, Shared_data) : index(*it) {}

// "Triangle abc has a point within sqrt(r2) of p" (closed ball). The closest point of the
// triangle is a vertex, a point inside an edge or a point inside the face, so the answer is the
// disjunction of
//   (i)   r2 - |p - v|^2 >= 0 for a vertex v;
//   (ii)  for an edge x->y (e = y - x != 0, w = p - x): w.e >= 0, e.e - w.e >= 0 and
//         r2 (e.e) - ((w.w)(e.e) - (w.e)^2) >= 0   (p's foot on the segment, near enough);
//   (iii) n = (b - a) x (c - a) != 0, for every edge x->y: -((y - x) x n) . (p - x) >= 0 (the
//         foot inside the face) and r2 (n.n) - (n . (p - a))^2 >= 0:
// polynomials in the input doubles, no division. The last condition of (iii) is necessary for
// all three (the plane is nearer than any point of the triangle), so it goes first, as a quick
// rejection. Evaluated with running error bounds (FD:
// 1 yes, 0 no, 2 undecided), and where those leave it open, exactly with Mpzf.
// (CGAL's do_intersect(Sphere_3, Triangle_3) is not this test: it asks whether the triangle
// meets the sphere's surface, and is false for a triangle strictly inside the ball.)
#ifndef HULK_INEXACT
template <class T>
struct TV {
  T x, y, z;
};
template <class T>
TV<T> tsub(Vec3 p, Vec3 q) {
  return {T(p.x) - T(q.x), T(p.y) - T(q.y), T(p.z) - T(q.z)};
}
template <class T>
TV<T> tsub(const TV<T>& u, const TV<T>& v) {
  return {u.x - v.x, u.y - v.y, u.z - v.z};
}
template <class T>
T tdot(const TV<T>& u, const TV<T>& v) {
  return u.x * v.x + u.y * v.y + u.z * v.z;
}
template <class T>
TV<T> tcross(const TV<T>& u, const TV<T>& v) {
  return {u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
}
// "x >= 0": 1 true, 0 false, 2 undecided.
inline int nonneg(const detail::FD& x) {
  int s = detail::sign_of(x);
  return s == 2 ? 2 : (s > 0 ? 1 : 0);
}
inline int nonneg(const CGAL::Mpzf& x) { return x.sign() >= 0 ? 1 : 0; }
// "x > 0".
inline int positive(const detail::FD& x) {
  int s = detail::sign_of(x);
  return s == 2 ? 2 : (s > 0 ? 1 : 0);
}
inline int positive(const CGAL::Mpzf& x) { return x.sign() > 0 ? 1 : 0; }

// Three-valued conjunction.
struct All {
  int state = 1;  // 1 all true so far, 0 some false, 2 none false but some undecided
  void add(int c) {
    if (state == 0) return;
    if (c == 0) state = 0;
    else if (c == 2) state = 2;
  }
};

template <class T>
int within_eval(Vec3 p, double r2, Vec3 a, Vec3 b, Vec3 c) {
  const T R(r2);
  const TV<T> w[3] = {tsub<T>(p, a), tsub<T>(p, b), tsub<T>(p, c)};
  const TV<T> e[3] = {tsub<T>(b, a), tsub<T>(c, b), tsub<T>(a, c)};
  const TV<T> n = tcross(e[0], tsub<T>(c, a));
  const T h = tdot(n, w[0]);
  const T plane = R * tdot(n, n) - h * h;  // >= 0: the plane is within reach
  const int plane_near = nonneg(plane);
  if (plane_near == 0) return 0;  // the most common answer for the tree's candidates
  bool open = false;
  for (const TV<T>& v : w) {  // (i)
    int k = nonneg(R - tdot(v, v));
    if (k == 1) return 1;
    open |= k == 2;
  }
  for (int k = 0; k < 3; ++k) {  // (ii)
    T t = tdot(w[k], e[k]), ee = tdot(e[k], e[k]);
    All all;
    all.add(positive(ee));  // a zero-length edge is a vertex: (i) said it
    all.add(nonneg(t));
    all.add(nonneg(ee - t));
    if (all.state != 0) all.add(nonneg(R * ee - (tdot(w[k], w[k]) * ee - t * t)));
    if (all.state == 1) return 1;
    open |= all.state == 2;
  }
  {  // (iii)
    All all;
    all.add(plane_near);
    all.add(positive(tdot(n, n)));  // a degenerate triangle has no face: (i), (ii) said it all
    for (int k = 0; k < 3 && all.state != 0; ++k) all.add(nonneg(T(0.0) - tdot(tcross(e[k], n), w[k])));
    if (all.state == 1) return 1;
    open |= all.state == 2;
  }
  return open ? 2 : 0;
}

bool triangle_within(Vec3 p, double r2, Vec3 a, Vec3 b, Vec3 c) {
  int s = within_eval<detail::FD>(p, r2, a, b, c);
  if (s == 2) s = within_eval<CGAL::Mpzf>(p, r2, a, b, c);
  return s == 1;
}
#else
// Plain doubles: the rounded squared distance against eps^2.
bool triangle_within(Vec3 p, double r2, Vec3 a, Vec3 b, Vec3 c) {
  K::Triangle_3 t(K::Point_3(a.x, a.y, a.z), K::Point_3(b.x, b.y, b.z), K::Point_3(c.x, c.y, c.z));
  return CGAL::squared_distance(K::Point_3(p.x, p.y, p.z), t) <= r2;
}
#endif

// AABB traversal for within(): CGAL's node test (the closed ball against the node's box), then
// triangle_within on the primitives, until one answers yes.
class WithinTraversal {
 public:
  using Node = CGAL::AABB_node<Traits>;
  WithinTraversal(const Traits& traits, const TriangleSoup* soup) : traits_(traits), soup_(soup) {}
  bool go_further() const { return !found_; }
  void intersection(const K::Sphere_3& q, const TrianglePrimitive& prim) {
    const Tri& t = soup_->triangles[prim.index];
    const K::Point_3& c = q.center();
    if (triangle_within({c.x(), c.y(), c.z()}, q.squared_radius(), soup_->points[t[0]],
                        soup_->points[t[1]], soup_->points[t[2]]))
      found_ = true;
  }
  bool do_intersect(const K::Sphere_3& q, const Node& node) const {
    return traits_.do_intersect_object()(q, node.bbox());
  }
  bool found() const { return found_; }

 private:
  const Traits& traits_;
  const TriangleSoup* soup_;
  bool found_ = false;
};

// A triangle's bounding box (min and max of its vertices' doubles: exact).
Box3 triangle_box(const TriangleSoup& soup, std::uint32_t index) {
  const Tri& t = soup.triangles[index];
  const Vec3 &a = soup.points[t[0]], &b = soup.points[t[1]], &c = soup.points[t[2]];
  return {{std::min({a.x, b.x, c.x}), std::min({a.y, b.y, c.y}), std::min({a.z, b.z, c.z})},
          {std::max({a.x, b.x, c.x}), std::max({a.y, b.y, c.y}), std::max({a.z, b.z, c.z})}};
}

// Whether the triangle meets the closed box, decided without CGAL where that is cheap and
// exact: a corner inside the box (comparisons), or the box strictly on one side of the
// triangle's plane (the orient3d filter at its 8 corners). Two thirds of the estimate's tests
// are misses, most of them by the plane. The rest is CGAL's exact box-triangle test.
bool triangle_meets_box(const TriangleSoup& soup, std::uint32_t index, const Box3& box, const K::Iso_cuboid_3& q) {
  const Tri& t = soup.triangles[index];
  const Vec3 &a = soup.points[t[0]], &b = soup.points[t[1]], &c = soup.points[t[2]];
#ifndef HULK_INEXACT
  if (box.contains(a) || box.contains(b) || box.contains(c)) return true;
  if (detail::PlaneSideFilter(a, b, c).proven_side(box) != 0) return false;
#else
  (void)box;
#endif
  return CGAL::do_intersect(q, K::Triangle_3({a.x, a.y, a.z}, {b.x, b.y, b.z}, {c.x, c.y, c.z}));
}

// An AABB node's box meets the closed box (comparisons only).
bool node_meets(const CGAL::Bbox_3& n, const Box3& b) {
  return b.meets(Box3{{n.xmin(), n.ymin(), n.zmin()}, {n.xmax(), n.ymax(), n.zmax()}});
}

// AABB traversal for meets(): nodes and triangles are first compared with the closed query box
// by their bounding boxes in doubles (comparisons only, so exact; CGAL's own node test goes
// through interval arithmetic, which dominated the misassigned-volume estimate), then CGAL's
// exact box-triangle test on the primitives left, until one answers yes.
class MeetsTraversal {
 public:
  using Node = CGAL::AABB_node<Traits>;
  MeetsTraversal(const TriangleSoup* soup, const Box3& box) : soup_(soup), box_(box) {}
  bool go_further() const { return !found_; }
  void intersection(const K::Iso_cuboid_3& q, const TrianglePrimitive& prim) {
    if (triangle_box(*soup_, prim.index).meets(box_) && triangle_meets_box(*soup_, prim.index, box_, q)) found_ = true;
  }
  bool do_intersect(const K::Iso_cuboid_3&, const Node& node) const { return node_meets(node.bbox(), box_); }
  bool found() const { return found_; }

 private:
  const TriangleSoup* soup_;
  Box3 box_;
  bool found_ = false;
};

// Collects the primitives whose triangle's bounding box meets the closed query box.
class CandidateTraversal {
 public:
  using Node = CGAL::AABB_node<Traits>;
  CandidateTraversal(const TriangleSoup* soup, const Box3& box, std::vector<SurfaceIndex::Candidate>& out,
                     std::size_t limit)
      : soup_(soup), box_(box), out_(out), limit_(limit) {}
  bool go_further() const { return out_.size() <= limit_; }
  void intersection(const K::Iso_cuboid_3&, const TrianglePrimitive& prim) {
    const Box3 tb = triangle_box(*soup_, prim.index);
    if (tb.meets(box_)) out_.push_back({tb, prim.index});
  }
  bool do_intersect(const K::Iso_cuboid_3&, const Node& node) const { return node_meets(node.bbox(), box_); }

 private:
  const TriangleSoup* soup_;
  Box3 box_;
  std::vector<SurfaceIndex::Candidate>& out_;
  std::size_t limit_;
};

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5): the Voronoi
// region of p among the vertices, edges and face, in doubles.
Vec3 closest_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double den = d1 - d3;
    return den > 0 ? a + (d1 / den) * ab : a;
  }
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double den = d2 - d6;
    return den > 0 ? a + (d2 / den) * ac : a;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double den = (d4 - d3) + (d5 - d6);
    return den > 0 ? b + ((d4 - d3) / den) * (c - b) : b;
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) {  // degenerate (collinear) triangle: the nearest of its three edges' points
    Vec3 best = a;
    double b2 = dot(p - a, p - a);
    const Vec3 v[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      const Vec3 x = v[k], e = v[(k + 1) % 3] - x;
      const double ee = dot(e, e);
      const double t = ee > 0 ? std::clamp(dot(p - x, e) / ee, 0.0, 1.0) : 0.0;
      const Vec3 q = x + t * e;
      if (dot(p - q, p - q) < b2) {
        b2 = dot(p - q, p - q);
        best = q;
      }
    }
    return best;
  }
  const double denom = 1.0 / sum;
  return a + (vb * denom) * ab + (vc * denom) * ac;
}

double box_distance2(const CGAL::Bbox_3& b, Vec3 p) {
  return Box3{{b.xmin(), b.ymin(), b.zmin()}, {b.xmax(), b.ymax(), b.zmax()}}.distance2(p);
}

// AABB traversal for nearest_within(): nearest child first (CGAL's traversal_with_priority),
// nodes at or beyond the current bound skipped, triangles measured in doubles.
class NearestTraversal {
 public:
  using Node = CGAL::AABB_node<Traits>;
  using Priority = double;
  NearestTraversal(const TriangleSoup* soup, Vec3 p, double best2) : soup_(soup), p_(p), best2_(best2) {}
  bool go_further() const { return true; }
  void intersection(const Vec3&, const TrianglePrimitive& prim) {
    const Tri& t = soup_->triangles[prim.index];
    const Vec3 c = closest_on_triangle(p_, soup_->points[t[0]], soup_->points[t[1]], soup_->points[t[2]]);
    const Vec3 d = c - p_;
    const double d2 = dot(d, d);
    if (d2 < best2_) {
      best2_ = d2;
      point_ = c;
      found_ = true;
    }
  }
  bool do_intersect(const Vec3&, const Node& node) const { return box_distance2(node.bbox(), p_) < best2_; }
  std::pair<bool, Priority> do_intersect_with_priority(const Vec3&, const Node& node) const {
    const double d2 = box_distance2(node.bbox(), p_);
    return {d2 < best2_, -d2};
  }
  bool found() const { return found_; }
  double best2() const { return best2_; }
  Vec3 point() const { return point_; }

 private:
  const TriangleSoup* soup_;
  Vec3 p_;
  double best2_;
  Vec3 point_{};
  bool found_ = false;
};

// CGAL's build, the same tree (each node's box, then nth_element along its longest axis by the
// primitives' reference points, triangle corner 0), from per-triangle boxes and reference
// points computed once: CGAL's functors read them through the primitive, triangle and points
// at every level (a third of the pre-pass's AABB time on 12M triangles).
void build_tree(Tree& tree, const TriangleSoup& soup) {
  const std::size_t n = soup.triangles.size();
  std::vector<CGAL::Bbox_3> boxes(n);
  std::vector<Vec3> ref(n);
  for (std::size_t t = 0; t < n; ++t) {
    const Box3 b = triangle_box(soup, static_cast<std::uint32_t>(t));
    boxes[t] = CGAL::Bbox_3(b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
    ref[t] = soup.points[soup.triangles[t][0]];
  }
  auto compute_bbox = [&](auto first, auto beyond) {
    CGAL::Bbox_3 b = boxes[first->index];
    for (++first; first != beyond; ++first) b += boxes[first->index];
    return b;
  };
  auto split = [&](auto first, auto beyond, const CGAL::Bbox_3& box) {
    auto middle = first + (beyond - first) / 2;
    const int axis = static_cast<int>(Traits::longest_axis(box));
    std::nth_element(first, middle, beyond, [&](const TrianglePrimitive& a, const TrianglePrimitive& b) {
      return ref[a.index][axis] < ref[b.index][axis];
    });
  };
  tree.custom_build(compute_bbox, split);
}

}  // namespace

struct SurfaceIndex::Impl {
  std::shared_ptr<const TriangleSoup> soup;  // before the tree: it refers to the soup
  Tree tree;
};

SurfaceIndex::SurfaceIndex(std::shared_ptr<const TriangleSoup> solid) : impl_(std::make_unique<Impl>()) {
  if (!solid) throw std::invalid_argument("SurfaceIndex: no soup");
  impl_->soup = std::move(solid);
  const TriangleSoup* soup = impl_->soup.get();
  auto n = static_cast<std::uint32_t>(soup->triangles.size());
  impl_->tree.insert(IdIterator{0}, IdIterator{n}, soup);
  build_tree(impl_->tree, *soup);
  // No k-d tree of hints up front: the model's searches are bounded (nearest_within); CGAL builds
  // it on the first unhinted closest_point() (under its lock), which only tests call.
}

SurfaceIndex::~SurfaceIndex() = default;
SurfaceIndex::SurfaceIndex(SurfaceIndex&&) noexcept = default;
SurfaceIndex& SurfaceIndex::operator=(SurfaceIndex&&) noexcept = default;

bool SurfaceIndex::within(Vec3 p, double eps_squared) const {
  if (!(eps_squared >= 0)) return false;
  WithinTraversal traversal(impl_->tree.traits(), impl_->soup.get());
  impl_->tree.traversal(K::Sphere_3(K::Point_3(p.x, p.y, p.z), eps_squared), traversal);
  return traversal.found();
}

bool SurfaceIndex::meets(const Box3& b) const {
  if (impl_->tree.empty()) return false;
  MeetsTraversal traversal(impl_->soup.get(), b);
  impl_->tree.traversal(K::Iso_cuboid_3(b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z), traversal);
  return traversal.found();
}

bool SurfaceIndex::candidates(const Box3& region, std::vector<Candidate>& out, std::size_t limit) const {
  out.clear();
  if (impl_->tree.empty()) return true;
  CandidateTraversal traversal(impl_->soup.get(), region, out, limit);
  impl_->tree.traversal(K::Iso_cuboid_3(region.lo.x, region.lo.y, region.lo.z, region.hi.x, region.hi.y, region.hi.z),
                        traversal);
  if (out.size() <= limit) return true;
  out.clear();
  return false;
}

bool SurfaceIndex::meets(const Box3& b, std::span<const Candidate> near) const {
  const TriangleSoup& soup = *impl_->soup;
  const K::Iso_cuboid_3 q(b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
  for (const Candidate& c : near) {
    if (c.box.meets(b) && triangle_meets_box(soup, c.triangle, b, q)) return true;
  }
  return false;
}

Vec3 SurfaceIndex::closest_point(Vec3 p, Vec3 hint) const {
  K::Point_3 c = impl_->tree.closest_point(K::Point_3(p.x, p.y, p.z), K::Point_3(hint.x, hint.y, hint.z));
  return {c.x(), c.y(), c.z()};
}

bool SurfaceIndex::nearest_within(Vec3 p, double& best2, Vec3& point) const {
  const Tree& tree = impl_->tree;
  if (tree.empty()) return false;
  NearestTraversal traversal(impl_->soup.get(), p, best2);
  if (!(box_distance2(tree.bbox(), p) < best2)) return false;  // the whole surface is too far
  tree.traversal_with_priority(p, traversal);
  if (!traversal.found()) return false;
  best2 = traversal.best2();
  point = traversal.point();
  return true;
}

Vec3 SurfaceIndex::closest_point(Vec3 p) const {
  K::Point_3 c = impl_->tree.closest_point(K::Point_3(p.x, p.y, p.z));
  return {c.x(), c.y(), c.z()};
}

}  // namespace hulk
