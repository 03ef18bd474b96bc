// Repair steps that use CGAL templates: hole triangulation (Liepa, no new vertices) and the
// shell nesting that decides which way each shell must face. Kept in one translation unit.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <numeric>
#include <unordered_map>

#include "repair_internal.hpp"

namespace hulk::repair_detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P3 = K::Point_3;
using Mesh = CGAL::Surface_mesh<P3>;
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

void orient_outward(Work& w, RepairReport& r) {
  // Shells: edge-connected components.
  const std::size_t nt = w.tris.size();
  std::vector<std::uint32_t> comp(nt);
  std::iota(comp.begin(), comp.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (comp[x] != x) x = comp[x] = comp[comp[x]];
    return x;
  };
  auto uses = edge_uses(w);
  for (std::size_t i = 1; i < uses.size(); ++i)
    if (uses[i].a == uses[i - 1].a && uses[i].b == uses[i - 1].b) {
      auto x = find(uses[i].t), y = find(uses[i - 1].t);
      if (x != y) comp[std::max(x, y)] = std::min(x, y);
    }
  std::vector<std::uint32_t> shell_of(nt), root_to_shell(nt, 0xffffffffu);
  std::vector<std::vector<Tri>> shells;
  for (std::uint32_t t = 0; t < nt; ++t) {
    auto root = find(t);
    if (root_to_shell[root] == 0xffffffffu) {
      root_to_shell[root] = static_cast<std::uint32_t>(shells.size());
      shells.emplace_back();
    }
    shell_of[t] = root_to_shell[root];
    shells[shell_of[t]].push_back(w.tris[t]);
  }
  r.shells = shells.size();
  const std::size_t ns = shells.size();
  // Only closed shells have an inside; open ones (holes left) keep their orientation.
  std::vector<std::uint8_t> open(ns, 0);
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].a == uses[i].a && uses[j].b == uses[i].b) ++j;
    if (j - i == 1) open[shell_of[uses[i].t]] = 1;
    i = j;
  }
  std::vector<double> vol(ns);
  for (std::size_t s = 0; s < ns; ++s) vol[s] = signed_volume(w.points, shells[s]);

  // Nesting depth: how many other closed shells strictly contain a vertex of this one.
  std::vector<int> depth(ns, 0);
  if (ns > 1) {
    std::vector<Mesh> meshes(ns);
    std::vector<bool> closed(ns, false);
    std::vector<Box3> boxes(ns);
    for (std::size_t s = 0; s < ns; ++s) {
      std::vector<P3> pts;
      std::vector<std::vector<std::size_t>> polys;
      std::unordered_map<std::uint32_t, std::size_t> local;
      for (const Tri& t : shells[s]) {
        std::vector<std::size_t> poly;
        for (auto v : t) {
          auto [it, fresh] = local.emplace(v, pts.size());
          if (fresh) {
            pts.push_back(p3(w.points[v]));
            boxes[s].add(w.points[v]);
          }
          poly.push_back(it->second);
        }
        polys.push_back(std::move(poly));
      }
      if (!PMP::is_polygon_soup_a_polygon_mesh(polys)) continue;
      PMP::polygon_soup_to_polygon_mesh(pts, polys, meshes[s]);
      closed[s] = CGAL::is_closed(meshes[s]);
    }
    for (std::size_t j = 0; j < ns; ++j) {
      if (!closed[j]) continue;
      CGAL::Side_of_triangle_mesh<Mesh, K> side(meshes[j]);
      for (std::size_t i = 0; i < ns; ++i) {
        if (i == j) continue;
        for (const Tri& t : shells[i]) {
          bool decided = false;
          for (auto v : t) {
            const Vec3& p = w.points[v];
            if (!boxes[j].contains(p)) {
              decided = true;
              break;
            }
            auto where = side(p3(p));
            if (where == CGAL::ON_BOUNDARY) continue;
            if (where == CGAL::ON_BOUNDED_SIDE) ++depth[i];
            decided = true;
            break;
          }
          if (decided) break;
        }
      }
    }
  }
  std::vector<std::uint8_t> invert(ns, 0);
  for (std::size_t s = 0; s < ns; ++s) {
    const bool want_positive = depth[s] % 2 == 0;
    if (!open[s] && vol[s] != 0 && (vol[s] > 0) != want_positive) {
      invert[s] = 1;
      ++r.shells_inverted;
    }
  }
  for (std::uint32_t t = 0; t < nt; ++t)
    if (invert[shell_of[t]]) std::swap(w.tris[t][1], w.tris[t][2]);
}

}  // namespace hulk::repair_detail
