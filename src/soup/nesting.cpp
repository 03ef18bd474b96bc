// Shell nesting and point-in-surface tests: CGAL Side_of_triangle_mesh (exact predicates) on a
// Surface_mesh per closed shell; candidate pairs by CGAL's box intersection. Kept in its own
// translation unit (AABB tree templates).
#include "hulk/soup/nesting.hpp"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <unordered_map>

#include "hulk/soup/topology.hpp"

namespace hulk::soup {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P3 = K::Point_3;
using Mesh = CGAL::Surface_mesh<P3>;

struct InsideTester::Impl {
  Mesh mesh;
  std::unique_ptr<CGAL::Side_of_triangle_mesh<Mesh, K>> side;
};

InsideTester::InsideTester(const std::vector<Vec3>& points, const std::vector<Tri>& tris,
                           const std::vector<std::uint32_t>& subset)
    : impl_(std::make_unique<Impl>()) {
  std::unordered_map<std::uint32_t, Mesh::Vertex_index> vmap;
  const std::size_t n = subset.empty() ? tris.size() : subset.size();
  bool good = n > 0;
  for (std::size_t i = 0; i < n && good; ++i) {
    const Tri& f = tris[subset.empty() ? i : subset[i]];
    Mesh::Vertex_index v[3];
    for (int c = 0; c < 3; ++c) {
      auto [it, fresh] = vmap.try_emplace(f[c]);
      if (fresh) {
        it->second = impl_->mesh.add_vertex(P3(points[f[c]].x, points[f[c]].y, points[f[c]].z));
        box_.add(points[f[c]]);
      }
      v[c] = it->second;
    }
    good = impl_->mesh.add_face(v[0], v[1], v[2]) != Mesh::null_face();
  }
  if (good) impl_->side = std::make_unique<CGAL::Side_of_triangle_mesh<Mesh, K>>(impl_->mesh);
}

InsideTester::~InsideTester() = default;

bool InsideTester::ok() const { return impl_->side != nullptr; }

int InsideTester::side(Vec3 p) const {
  if (!box_.contains(p)) return -1;
  switch ((*impl_->side)(P3(p.x, p.y, p.z))) {
    case CGAL::ON_BOUNDED_SIDE: return 1;
    case CGAL::ON_BOUNDARY: return 0;
    default: return -1;
  }
}

ShellNesting shell_nesting(const std::vector<Vec3>& points, const std::vector<Tri>& tris,
                           const std::vector<std::uint32_t>& shell, std::size_t ns) {
  ShellNesting out;
  out.depth.assign(ns, 0);
  if (ns < 2) return out;
  std::vector<std::vector<std::uint32_t>> members(ns);
  std::vector<Box3> boxes(ns);
  for (std::size_t t = 0; t < tris.size(); ++t) {
    if (shell[t] == kNoShell) continue;
    members[shell[t]].push_back(static_cast<std::uint32_t>(t));
    for (auto v : tris[t]) boxes[shell[t]].add(points[v]);
  }
  // Only a closed shell has an inside.
  std::vector<std::uint8_t> closed_shell(ns, 0);
  for (std::size_t s = 0; s < ns; ++s) {
    std::vector<Tri> own;
    own.reserve(members[s].size());
    for (auto t : members[s]) own.push_back(tris[t]);
    closed_shell[s] = closed(own);
    if (!closed_shell[s]) out.decided = false;
  }
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::uint32_t>;
  auto bbox = [](const Box3& b) { return CGAL::Bbox_3(b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z); };
  std::vector<Box> containers, shells;
  for (std::uint32_t s = 0; s < ns; ++s) {
    shells.emplace_back(bbox(boxes[s]), s);
    if (closed_shell[s]) containers.emplace_back(bbox(boxes[s]), s);
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> candidates;  // (container, shell)
  CGAL::box_intersection_d(containers.begin(), containers.end(), shells.begin(), shells.end(),
                           [&](const Box& c, const Box& s) {
                             if (c.info() != s.info() && boxes[c.info()].contains(boxes[s.info()].lo) &&
                                 boxes[c.info()].contains(boxes[s.info()].hi))
                               candidates.push_back({c.info(), s.info()});
                           });
  std::sort(candidates.begin(), candidates.end());
  std::unique_ptr<InsideTester> tester;
  std::uint32_t tester_of = kNoShell;
  for (auto [c, s] : candidates) {
    if (tester_of != c) {
      tester = std::make_unique<InsideTester>(points, tris, members[c]);
      tester_of = c;
    }
    if (!tester->ok()) {
      out.decided = false;
      continue;
    }
    // The first vertex of s off c's surface tells; shells may touch at some vertices.
    int where = 0;
    for (std::size_t i = 0; i < members[s].size() && where == 0; ++i)
      for (int k = 0; k < 3 && where == 0; ++k) where = tester->side(points[tris[members[s][i]][k]]);
    if (where == 0) out.decided = false;
    if (where > 0) ++out.depth[s];
  }
  return out;
}

}  // namespace hulk::soup
