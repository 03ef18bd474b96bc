// Self-intersections: box intersection, then exact triangle predicates.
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

}  // namespace hulk::detail
