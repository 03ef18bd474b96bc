// AABB tree over a solid's triangles, storing only triangle indices (4 bytes a primitive) and
// building Triangle_3 on demand, so a 12-million-triangle model does not hold a second copy.
#include "hulk/distance.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#ifdef HULK_INEXACT
#include <CGAL/Simple_cartesian.h>
#else
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#endif

#include <cmath>

namespace hulk {
namespace {

// A kernel translation unit. Exact (hulk-robust): Epick, whose predicates (sphere and box
// against triangle) are filtered and exact. HULK_INEXACT (hulk-fast): the same tests evaluated
// in plain doubles (rounded squared distance <= eps^2, rounded box-triangle separation tests).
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

}  // namespace

struct SurfaceIndex::Impl {
  Tree tree;
};

SurfaceIndex::SurfaceIndex(const TriangleSoup& solid) : impl_(std::make_unique<Impl>()) {
  auto n = static_cast<std::uint32_t>(solid.triangles.size());
  impl_->tree.insert(IdIterator{0}, IdIterator{n}, &solid);
  impl_->tree.build();
  impl_->tree.accelerate_distance_queries();
}

SurfaceIndex::~SurfaceIndex() = default;
SurfaceIndex::SurfaceIndex(SurfaceIndex&&) noexcept = default;
SurfaceIndex& SurfaceIndex::operator=(SurfaceIndex&&) noexcept = default;

bool SurfaceIndex::within(Vec3 p, double eps_squared) const {
  return impl_->tree.do_intersect(K::Sphere_3(K::Point_3(p.x, p.y, p.z), eps_squared));
}

bool SurfaceIndex::meets(const Box3& b) const {
  return impl_->tree.do_intersect(K::Iso_cuboid_3(b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z));
}

double SurfaceIndex::distance(Vec3 p) const {
  return std::sqrt(CGAL::to_double(impl_->tree.squared_distance(K::Point_3(p.x, p.y, p.z))));
}

Vec3 SurfaceIndex::closest_point(Vec3 p, Vec3 hint) const {
  K::Point_3 c = impl_->tree.closest_point(K::Point_3(p.x, p.y, p.z), K::Point_3(hint.x, hint.y, hint.z));
  return {c.x(), c.y(), c.z()};
}

Vec3 SurfaceIndex::closest_point(Vec3 p) const {
  K::Point_3 c = impl_->tree.closest_point(K::Point_3(p.x, p.y, p.z));
  return {c.x(), c.y(), c.z()};
}

}  // namespace hulk
