// Point-in-solid tests for the check module: CGAL Side_of_triangle_mesh on a Surface_mesh
// built from (a subset of) a soup. Kept in its own translation unit (AABB tree templates).
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <unordered_map>

#include "check_internal.hpp"
#include "check_kernel.hpp"

namespace hulk::detail {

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
        it->second = impl_->mesh.add_vertex(to_p3(points[f[c]]));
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
  switch ((*impl_->side)(to_p3(p))) {
    case CGAL::ON_BOUNDED_SIDE: return 1;
    case CGAL::ON_BOUNDARY: return 0;
    default: return -1;
  }
}

}  // namespace hulk::detail
