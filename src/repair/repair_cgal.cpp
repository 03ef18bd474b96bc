// Hole triangulation with CGAL (Liepa, no new vertices): kept in its own translation unit.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>

#include <algorithm>

#include "repair_internal.hpp"

namespace hulk::repair_detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P3 = K::Point_3;
namespace PMP = CGAL::Polygon_mesh_processing;

P3 p3(const Vec3& v) { return {v.x, v.y, v.z}; }

}  // namespace

std::size_t fill_hole(Work& w, const Loop& loop) {
  const std::size_t n = loop.size();
  std::vector<P3> pts, third;
  pts.reserve(n);
  third.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts.push_back(p3(w.points[loop.v[i]]));
    third.push_back(p3(w.points[loop.third[i]]));  // third point of the triangle on edge i
  }
  std::vector<CGAL::Triple<int, int, int>> patch;
  // The third points make the cost see the dihedral angles to the surrounding surface.
  PMP::triangulate_hole_polyline(pts, third, std::back_inserter(patch));
  if (patch.empty()) return 0;
  // Every loop edge must appear once in the patch; its direction says whether to flip the
  // patch so that it runs against the loop (the surrounding triangles run along it).
  bool flip = false;
  for (const auto& t : patch) {
    const int c[3] = {t.first, t.second, t.third};
    for (int k = 0; k < 3; ++k)
      if (c[k] == 0 && c[(k + 1) % 3] == 1) flip = true;
  }
  const std::uint32_t patch_id = w.patch_of(loop.owner[0]);
  for (const auto& t : patch) {
    Tri tri{loop.v[t.first], loop.v[t.second], loop.v[t.third]};
    if (flip) std::swap(tri[1], tri[2]);
    w.add(tri, patch_id);
  }
  return patch.size();
}

}  // namespace hulk::repair_detail
