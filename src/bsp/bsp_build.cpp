// BSP construction: plane classes, splitter choice, and the depth-first partition loop.
// Fragment storage and cutting live in bsp_fragment.cpp (FragmentStore).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "bsp_fragment.hpp"
#include "hulk/common/error.hpp"

namespace hulk {
namespace {
using namespace bspi;

constexpr std::uint32_t kNone = 0xFFFFFFFFu;
// Hybrid: below this many fragments a random splitter is as good as the best of k (measured:
// about 1-6 % more nodes, 10-25 % less build time than scoring from 8 fragments up).
constexpr std::size_t kScoreMin = 12;

// Pending subtree: its fragments and where to hook it into the tree.
struct Item {
  std::vector<std::uint32_t> buf;
  std::uint32_t count = 0;
  std::uint32_t depth = 0;
  std::uint32_t parent = kNone;  // kNone: root
  bool back = false;             // which child of parent
};

class Builder {
 public:
  Builder(BspTree::Impl& d, const BspOptions& o) : D(d), opt(o), F(d), rng(o.seed * 0x9E3779B97F4A7C15ull + 7) {}

  void run() {
    F.prepare();
    peak_bytes_ = F.prepare_bytes + D.points.capacity() * sizeof(Vec3) + D.tris.capacity() * (sizeof(Tri) + 1);
    Item root;
    root.buf.reserve(8 * D.tris.size());
    for (std::uint32_t t = 0; t < D.tris.size(); ++t) F.push_triangle(root.buf, t);
    root.count = static_cast<std::uint32_t>(D.tris.size());
    std::vector<Item> stack;
    live_ = root.buf.size();
    stack.push_back(std::move(root));
    while (!stack.empty()) {
      Item it = std::move(stack.back());
      stack.pop_back();
      process(it, stack);
      live_ -= it.buf.size();
      std::vector<std::uint32_t>().swap(it.buf);
    }
    BspStats& s = D.stats;
    s.nodes = D.nodes.size();
    s.mean_leaf_depth = s.leaves ? static_cast<double>(depth_sum_) / static_cast<double>(s.leaves) : 0;
    s.exact_fallbacks = F.fallbacks;
    s.split_vertices = F.split_vertex_count();
    s.peak_transient_bytes = peak_bytes_;
  }

 private:
  BspTree::Impl& D;
  const BspOptions& opt;
  FragmentStore F;
  SplitMix rng;
  std::size_t live_ = 0, peak_bytes_ = 0, depth_sum_ = 0;
  std::vector<std::uint32_t> offsets_;

  void link(const Item& it, std::uint32_t v) {
    if (it.parent == kNone)
      D.root = v;
    else if (it.back)
      D.nodes[it.parent].back = v;
    else
      D.nodes[it.parent].front = v;
  }

  void process(Item& it, std::vector<Item>& stack) {
    BspStats& st = D.stats;
    if (it.count == 0) {
      link(it, it.back ? kLeafIn : kLeafOut);
      ++st.leaves;
      depth_sum_ += it.depth;
      st.max_depth = std::max<std::size_t>(st.max_depth, it.depth);
      return;
    }
    auto id = static_cast<std::uint32_t>(D.nodes.size());
    D.nodes.push_back({0, kLeafOut, kLeafIn});
    link(it, id);
    Item front, back;
    front.parent = back.parent = id;
    back.back = true;
    front.depth = back.depth = it.depth + 1;
    bool done = false;
    if (opt.order == BspOrder::Hybrid && it.count > opt.free_split_threshold) done = free_split(it, front, back, id);
    if (!done) {
      std::uint32_t s = choose(it);
      D.nodes[id].plane = s;
      Partition p = F.partition(it.buf, s, front.buf, back.buf);
      front.count = p.front;
      back.count = p.back;
    }
    live_ += front.buf.size() + back.buf.size();
    // Everything the build holds beyond the caller's soup: fragments, cut vertices, classes and
    // memos, the tree's own geometry copy and its nodes.
    std::size_t held = live_ * 4 + F.bytes() + D.points.capacity() * sizeof(Vec3) +
                       D.tris.capacity() * (sizeof(Tri) + 1) + D.nodes.capacity() * sizeof(Node) +
                       stack.capacity() * sizeof(Item);
    peak_bytes_ = std::max(peak_bytes_, held);
    stack.push_back(std::move(back));
    stack.push_back(std::move(front));
  }

  // Free axis-aligned split near the median of fragment centroids, tried along the axes by
  // decreasing extent; accepted only when both sides receive fragments and none lies in it.
  bool free_split(Item& it, Item& front, Item& back, std::uint32_t id) {
    F.offsets(it.buf, offsets_);
    Box3 box;
    std::vector<Vec3> cen(offsets_.size());
    for (std::size_t i = 0; i < offsets_.size(); ++i) {
      cen[i] = F.centroid(&it.buf[offsets_[i]]);
      box.add(cen[i]);
    }
    Vec3 ext = box.extent();
    int axes[3] = {0, 1, 2};
    std::sort(axes, axes + 3, [&](int a, int b) { return ext[a] > ext[b]; });
    std::vector<double> vals(cen.size());
    for (int axis : axes) {
      if (!(ext[axis] > 0)) break;
      for (std::size_t i = 0; i < cen.size(); ++i) vals[i] = cen[i][axis];
      auto mid = vals.begin() + static_cast<std::ptrdiff_t>(vals.size() / 2);
      std::nth_element(vals.begin(), mid, vals.end());
      double m = *mid;
      double lo, hi;
      F.coordinate_bracket(it.buf, axis, m, lo, hi);
      if (!std::isfinite(lo) || !std::isfinite(hi)) continue;
      double c = lo + (hi - lo) * 0.5;
      if (!(lo < c && c < hi)) c = hi;
      front.buf.clear();
      back.buf.clear();
      Partition p = F.partition_free(it.buf, axis, c, front.buf, back.buf);
      if (p.front > 0 && p.back > 0 && p.coplanar == 0) {
        D.nodes[id].plane = kFreeBit | static_cast<std::uint32_t>(D.free_planes.size() - 1);
        front.count = p.front;
        back.count = p.back;
        ++D.stats.free_splits;
        return true;
      }
      F.undo_free();
    }
    front.buf.clear();
    back.buf.clear();
    return false;
  }

  std::uint32_t choose(const Item& it) {
    F.offsets(it.buf, offsets_);
    const std::size_t m = offsets_.size();
    switch (opt.order) {
      case BspOrder::Input: {
        std::uint32_t best = kNone;
        for (std::uint32_t o : offsets_) best = std::min(best, it.buf[o]);
        return best;
      }
      case BspOrder::Random:
        return it.buf[offsets_[rng.below(m)]];
      case BspOrder::Hybrid:
        break;
    }
    if (m < kScoreMin || opt.candidates <= 1) return it.buf[offsets_[rng.below(m)]];
    std::uint32_t best = kNone;
    double best_score = 0;
    F.gather(it.buf, offsets_);
    for (int k = 0; k < opt.candidates; ++k) {
      std::uint32_t t = it.buf[offsets_[rng.below(m)]];
      double score = F.score(t);
      if (best == kNone || score < best_score) {
        best = t;
        best_score = score;
      }
    }
    return best;
  }
};

}  // namespace

BspTree BspTree::build(const TriangleSoup& solid, const BspOptions& options) {
  using namespace bspi;
  auto t0 = std::chrono::steady_clock::now();
  BspTree tree;
  Impl& d = *tree.impl_;
  d.points = solid.points;
  d.tris.reserve(solid.triangles.size());
  for (const Tri& t : solid.triangles) {
    for (auto v : t)
      if (v >= solid.points.size()) throw ModelError("bsp: triangle refers to a missing point in solid '" + solid.name + "'");
    Vec3 a = solid.points[t[0]], b = solid.points[t[1]], c = solid.points[t[2]];
    bool degenerate = orient2d_axis(a, b, c, 0) == 0 && orient2d_axis(a, b, c, 1) == 0 &&
                      orient2d_axis(a, b, c, 2) == 0;
    if (degenerate) {
      ++d.stats.dropped_degenerate;
      continue;
    }
    PlaneD p = triangle_plane(a, b, c);
    d.tris.push_back(t);
    d.shape.push_back(static_cast<std::int8_t>(p.axis < 0 ? -1 : p.axis + (p.sgn < 0 ? 4 : 0)));
  }
  if (d.tris.size() >= kFreeBit) throw ModelError("bsp: too many triangles in solid '" + solid.name + "'");
  d.stats.triangles = d.tris.size();
  Builder(d, options).run();
  d.finalize();
  d.stats.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return tree;
}

}  // namespace hulk
