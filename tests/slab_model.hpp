// Lattice-aligned test models made of boxes: closed, outward-oriented, exact.
#pragma once
#include <string>
#include <vector>

#include "hulk/model/model.hpp"

namespace hulk::test {

// Closed box [lo, hi] as 12 outward-oriented triangles.
inline TriangleSoup box_soup(const Box3& b, const std::string& name) {
  TriangleSoup s;
  s.name = name;
  for (int k = 0; k < 8; ++k) s.points.push_back({k & 1 ? b.hi.x : b.lo.x, k & 2 ? b.hi.y : b.lo.y, k & 4 ? b.hi.z : b.lo.z});
  const std::uint32_t q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (auto& f : q) {
    s.triangles.push_back({f[0], f[1], f[2]});
    s.triangles.push_back({f[0], f[2], f[3]});
  }
  s.patch.assign(s.triangles.size(), 0);
  s.patch_names = {name};
  return s;
}

// Horizontal slabs tiling the box, cut at the given depths (material 1 at the bottom).
inline Model slabs(const Box3& box, const std::vector<double>& cuts) {
  std::vector<SolidInput> solids;
  std::vector<double> z{box.lo.z};
  z.insert(z.end(), cuts.begin(), cuts.end());
  z.push_back(box.hi.z);
  for (std::size_t i = 0; i + 1 < z.size(); ++i) {
    const std::string name = "slab" + std::to_string(i + 1);
    solids.push_back({name, int(i + 1), {box_soup(Box3{{box.lo.x, box.lo.y, z[i]}, {box.hi.x, box.hi.y, z[i + 1]}}, name)}});
  }
  Model m = Model::from_solids(std::move(solids), {}, 0);
  m.set_box(box);
  return m;
}

}  // namespace hulk::test
