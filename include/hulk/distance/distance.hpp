// Surface proximity of one solid: exact "is some triangle within eps" and "does this box meet the
// surface" predicates (CGAL AABB tree, filtered exact predicates), plus approximate distances for
// reporting only.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "hulk/common/geometry.hpp"
#include "hulk/soup/soup.hpp"

namespace hulk {

class SurfaceIndex {
 public:
  // Shares `solid` (the tree refers to its points). Builds the tree eagerly so concurrent const
  // queries are safe. Throws std::invalid_argument for a null soup.
  explicit SurfaceIndex(std::shared_ptr<const TriangleSoup> solid);
  ~SurfaceIndex();
  SurfaceIndex(SurfaceIndex&&) noexcept;
  SurfaceIndex& operator=(SurfaceIndex&&) noexcept;

  // Exact: some triangle has squared distance <= eps_squared from p (closed ball).
  bool within(Vec3 p, double eps_squared) const;
  // Exact: some triangle meets the closed box.
  bool meets(const Box3& box) const;
  // A triangle's index with its bounding box (exact: min and max of its vertices' doubles).
  struct Candidate {
    Box3 box;
    std::uint32_t triangle;
  };
  // The triangles whose bounding boxes meet the closed box `region` (a superset of those meeting
  // it), in tree order: repeated box tests inside `region` need only look at these. False (and
  // `out` cleared) when there are more than `limit`: a scan of that many would cost more than
  // the tree.
  bool candidates(const Box3& region, std::vector<Candidate>& out, std::size_t limit = SIZE_MAX) const;
  // Exact, the same answer as meets(box) when `near` came from candidates() of a region holding
  // the box: some triangle of `near` meets the closed box.
  bool meets(const Box3& box, std::span<const Candidate> near) const;
  // Closest surface point to p (approximate), starting the search from `hint`, a point on this
  // surface (e.g. the previous answer for a nearby query), which skips the k-d tree search and
  // prunes the traversal early.
  Vec3 closest_point(Vec3 p, Vec3 hint) const;
  Vec3 closest_point(Vec3 p) const;
  // Bounded nearest point: when some triangle is closer to p than sqrt(best2), sets best2 to
  // the squared distance of the nearest one, `point` to its closest point, and returns true;
  // otherwise leaves both. Point-triangle distances in doubles (exact up to their rounding),
  // the traversal nearest box first, pruned by the bound as it shrinks.
  bool nearest_within(Vec3 p, double& best2, Vec3& point) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hulk
