// Divergence-theorem volumes: rounded (Neumaier) for figures, exact-sign per shell for decisions.
#include "hulk/soup/volume.hpp"

#include <CGAL/Interval_nt.h>
#include <CGAL/Mpzf.h>

#include <cmath>

#include "hulk/soup/topology.hpp"

namespace hulk::soup {

double rounded_volume(const std::vector<Vec3>& points, const std::vector<Tri>& tris) {
  Box3 b;
  for (const Tri& t : tris)
    for (auto v : t) b.add(points[v]);
  if (b.empty()) return 0;
  const Vec3 c = 0.5 * (b.lo + b.hi);
  double sum = 0, comp = 0;
  for (const Tri& t : tris) {
    Vec3 a = points[t[0]] - c, p = points[t[1]] - c, q = points[t[2]] - c;
    double v = dot(a, cross(p, q)) / 6.0;
    double s = sum + v;
    comp += std::abs(sum) >= std::abs(v) ? (sum - s) + v : (v - s) + sum;
    sum = s;
  }
  return sum + comp;
}

namespace {
template <class N>
N det_from(const std::vector<Vec3>& points, const Tri& f, const Vec3& o) {
  N c[3][3];
  for (int k = 0; k < 3; ++k)
    for (int d = 0; d < 3; ++d) c[k][d] = N(points[f[k]][d]) - N(o[d]);
  return c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1]) - c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0]) +
         c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0]);
}
}  // namespace

// Volume = sum over triangles of det(a-o, b-o, c-o) / 6 with o a vertex of the soup. Interval
// arithmetic decides the sign almost always; when zero is inside the interval the sum is
// recomputed exactly with CGAL::Mpzf (exact dyadic arithmetic: the inputs are doubles).
ShellVolumes exact_volumes(const std::vector<Vec3>& points, const std::vector<Tri>& tris,
                           const std::vector<std::uint32_t>& shell, std::size_t ns) {
  ShellVolumes v;
  v.shell.assign(ns, 0.0);
  v.shell_sign.assign(ns, 0);
  if (points.empty()) return v;
  const Vec3 o = points.front();
  using I = CGAL::Interval_nt<false>;
  std::vector<I> sums(ns, I(0));
  I total(0);
  {
    CGAL::Protect_FPU_rounding<true> guard;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      if (shell[t] == kNoShell) continue;
      const I det = det_from<I>(points, tris[t], o);
      sums[shell[t]] += det;
      total += det;
    }
  }
  std::vector<char> need_exact(ns + 1, 0);
  bool any_exact = false;
  for (std::size_t s = 0; s < ns; ++s) {
    if (sums[s].inf() > 0) v.shell_sign[s] = 1;
    else if (sums[s].sup() < 0) v.shell_sign[s] = -1;
    else need_exact[s] = any_exact = true;
    v.shell[s] = (sums[s].inf() + sums[s].sup()) / 12.0;
  }
  if (total.inf() > 0) v.total_sign = 1;
  else if (total.sup() < 0) v.total_sign = -1;
  else need_exact[ns] = any_exact = true;
  v.total = (total.inf() + total.sup()) / 12.0;
  if (!any_exact) return v;

  using E = CGAL::Mpzf;
  std::vector<E> esum(ns, E(0));
  E etotal(0);
  for (std::size_t t = 0; t < tris.size(); ++t) {
    const std::uint32_t s = shell[t];
    if (s == kNoShell || !(need_exact[s] || need_exact[ns])) continue;
    const E det = det_from<E>(points, tris[t], o);
    if (need_exact[s]) esum[s] = esum[s] + det;
    if (need_exact[ns]) etotal = etotal + det;
  }
  for (std::size_t s = 0; s < ns; ++s)
    if (need_exact[s]) {
      v.shell_sign[s] = static_cast<int>(esum[s].sign());
      v.shell[s] = CGAL::to_double(esum[s]) / 6.0;
    }
  if (need_exact[ns]) {
    v.total_sign = static_cast<int>(etotal.sign());
    v.total = CGAL::to_double(etotal) / 6.0;
  }
  return v;
}

}  // namespace hulk::soup
