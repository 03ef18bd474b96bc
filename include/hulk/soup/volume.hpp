// Enclosed volume of a triangle set by the divergence theorem: a rounded value for reports and
// volume figures, and per-shell values whose signs are exact (orientation decisions).
#pragma once
#include <cstdint>
#include <vector>

#include "hulk/common/geometry.hpp"

namespace hulk::soup {

// Signed volume, Neumaier-summed tetrahedra against the centre of the bounding box (0 if empty).
double rounded_volume(const std::vector<Vec3>& points, const std::vector<Tri>& tris);

// Signed volume of every shell and of all shelled triangles together. The signs are exact
// (interval arithmetic, CGAL::Mpzf when zero is in the interval); values are rounded.
struct ShellVolumes {
  double total = 0;
  int total_sign = 0;
  std::vector<double> shell;
  std::vector<int> shell_sign;
};
// shell[t] in [0, shells) or kNoShell (left out).
ShellVolumes exact_volumes(const std::vector<Vec3>& points, const std::vector<Tri>& tris,
                           const std::vector<std::uint32_t>& shell, std::size_t shells);

}  // namespace hulk::soup
