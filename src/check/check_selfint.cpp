// Self-intersections (box intersection + exact triangle predicates) and exact-sign volumes.
#include <CGAL/Interval_nt.h>
#include <CGAL/Mpzf.h>

#include "check_internal.hpp"
#include "check_kernel.hpp"

namespace hulk::detail {
namespace {

IdTri id_tri(const Prepared& prep, std::size_t t) {
  const Tri& f = prep.tris[t];
  return {{to_p3(prep.points[f[0]]), to_p3(prep.points[f[1]]), to_p3(prep.points[f[2]])}, f};
}

void merge(PairList& into, const PairList& part, std::size_t examples) {
  into.count += part.count;
  for (auto& e : part.smallest) keep_smallest(into.smallest, e, examples);
}

}  // namespace

PairList find_self_intersections(const Prepared& prep, std::size_t examples, unsigned threads) {
  std::vector<Box3> boxes;
  std::vector<std::uint32_t> tri;
  boxes.reserve(prep.tris.size());
  tri.reserve(prep.tris.size());
  for (std::size_t t = 0; t < prep.tris.size(); ++t) {
    if (prep.skip[t]) continue;
    const Tri& f = prep.tris[t];
    Box3 b;
    for (int c = 0; c < 3; ++c) b.add(prep.points[f[c]]);
    boxes.push_back(b);
    tri.push_back(static_cast<std::uint32_t>(t));
  }
  threads = std::max(1u, threads);
  std::vector<PairList> part(threads);
  for_box_pairs(boxes, {}, threads, [&](unsigned th, std::uint32_t i, std::uint32_t j) {
    const std::uint32_t a = tri[i], b = tri[j];
    if (!intersect_beyond_shared(id_tri(prep, a), id_tri(prep, b))) return;
    ++part[th].count;
    keep_smallest(part[th].smallest, {std::size_t(std::min(a, b)), std::size_t(std::max(a, b))}, examples);
  });
  PairList result;
  for (auto& p : part) merge(result, p, examples);
  return result;
}

// Volume = sum over triangles of det(a-o, b-o, c-o) / 6 with o a vertex of the soup. Interval
// arithmetic decides the sign almost always; when zero is inside the interval the sum is
// recomputed exactly with CGAL::Mpzf (exact dyadic arithmetic: the inputs are doubles).
Volumes exact_volumes(const Prepared& prep) {
  Volumes v;
  const std::size_t ns = prep.shells;
  v.shell.assign(ns, 0.0);
  v.shell_sign.assign(ns, 0);
  if (prep.points.empty()) return v;
  const Vec3 o = prep.points.front();
  using I = CGAL::Interval_nt<false>;
  std::vector<I> sums(ns, I(0));
  I total(0);
  {
    CGAL::Protect_FPU_rounding<true> guard;
    for (std::size_t t = 0; t < prep.tris.size(); ++t) {
      if (prep.shell[t] == kNone) continue;
      const Tri& f = prep.tris[t];
      I c[3][3];
      for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 3; ++d) c[k][d] = I(prep.points[f[k]][d]) - I(o[d]);
      I det = c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1]) -
              c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0]) +
              c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0]);
      sums[prep.shell[t]] += det;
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
  for (std::size_t t = 0; t < prep.tris.size(); ++t) {
    std::uint32_t s = prep.shell[t];
    if (s == kNone || !(need_exact[s] || need_exact[ns])) continue;
    const Tri& f = prep.tris[t];
    E c[3][3];
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) c[k][d] = E(prep.points[f[k]][d]) - E(o[d]);
    E det = c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1]) -
            c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0]) +
            c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0]);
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

}  // namespace hulk::detail
