// Surface proximity of one solid: exact "is some triangle within eps" and "does this box meet the
// surface" predicates (CGAL AABB tree, filtered exact predicates), plus approximate distances for
// reporting only.
#pragma once
#include <memory>

#include "hulk/common/geometry.hpp"
#include "hulk/surface_io/stl.hpp"

namespace hulk {

class SurfaceIndex {
 public:
  // Keeps a pointer to `solid`: the soup must outlive the index. Builds the tree eagerly so
  // concurrent const queries are safe.
  explicit SurfaceIndex(const TriangleSoup& solid);
  ~SurfaceIndex();
  SurfaceIndex(SurfaceIndex&&) noexcept;
  SurfaceIndex& operator=(SurfaceIndex&&) noexcept;

  // Exact: some triangle has squared distance <= eps_squared from p (closed ball).
  bool within(Vec3 p, double eps_squared) const;
  // Exact: some triangle meets the closed box.
  bool meets(const Box3& box) const;
  // Approximate (rounded) distance from p to the surface, for reports.
  double distance(Vec3 p) const;
  // Closest surface point to p (approximate), starting the search from `hint`, a point on this
  // surface (e.g. the previous answer for a nearby query), which skips the k-d tree search and
  // prunes the traversal early.
  Vec3 closest_point(Vec3 p, Vec3 hint) const;
  Vec3 closest_point(Vec3 p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hulk
