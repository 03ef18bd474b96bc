// BSP construction: plane classes, splitter choice, and the depth-first partition loop.
// Fragment storage and cutting live in bsp_fragment.cpp (FragmentStore).
#include <algorithm>
#include <atomic>
#include <exception>
#include <memory>
#include <chrono>
#include <cmath>
#include <numeric>
#include <limits>
#include <optional>

#include "bsp_fragment.hpp"
#include "hulk/common/error.hpp"
#include "hulk/common/morton.hpp"
#include "hulk/common/parallel.hpp"

namespace hulk {
namespace {
using namespace bspi;

constexpr std::uint32_t kNone = 0xFFFFFFFFu;
// Hybrid: below this many fragments a random splitter is as good as the best of k (measured:
// about 1-6 % more nodes, 10-25 % less build time than scoring from 8 fragments up).
constexpr std::size_t kScoreMin = 12;
// Free splits: candidate planes per axis between the quartiles of the fragment centres. Above
// kFreeSample fragments the plane is chosen from an evenly strided sample of them (the score
// ranks planes, so a sample ranks them alike; the partition itself is exact and sees them all):
// the heuristic then costs O(kFreeSample) per node instead of O(fragments), which makes the
// free-split levels linear in the input instead of n log n (measured on upsampled real exports:
// a third of the build was these passes over every fragment at every level). 128 rather than
// 256: 2.8% less build time on dike-1M and three 1.2M faulted parts (alternating runs), node
// counts within 1%; 64 and 32 were no better.
constexpr int kFreeBins = 32;
constexpr std::size_t kFreeSample = 128;
constexpr std::size_t kQuartileSample = 16;  // centres the quartiles are taken from
// Solids of at least kParallelMin triangles are built as a top part and subtrees of about
// 1/kTaskShare of the triangles each (enough tasks to balance two to eight workers).
constexpr std::size_t kParallelMin = 20000;
constexpr std::size_t kTaskShare = 32;

std::uint64_t builder_seed(unsigned seed, std::size_t task) {
  return seed * 0x9E3779B97F4A7C15ull + 7 + task * 0xD1B54A32D192ED03ull;
}

// Pending subtree: its fragments and where to hook it into the tree.
struct Item {
  std::vector<std::uint32_t> buf;
  std::uint32_t count = 0;
  std::uint32_t depth = 0;
  std::uint32_t parent = kNone;  // kNone: root
  bool back = false;             // which child of parent
};

// Where one builder puts its part of the tree: nodes (children: local node indices or leaf
// labels), the free planes its store appends to, and its share of the statistics.
struct Subtree {
  std::vector<Node> nodes;
  std::uint32_t root = kLeafOut;
  std::size_t leaves = 0, depth_sum = 0, max_depth = 0, free_splits = 0, peak_bytes = 0;
};

// Builds the subtree of one item depth-first. With defer_at > 0, items of at most defer_at (and
// at least defer_at / kTaskShare) fragments are not built but handed back in `deferred`, to be
// built as independent tasks; which items those are depends on the input only.
class Builder {
 public:
  Builder(const BspTree::Impl& d, const BspOptions& o, FragmentStore& f, std::vector<FreePlane>& free_planes,
          Subtree& out, std::uint64_t seed, std::size_t defer_at = 0)
      : D(d), opt(o), F(f), free_(free_planes), out_(out), rng(seed), defer_at_(defer_at) {}

  std::vector<Item> deferred;

  // `base_bytes`: what the caller holds besides this builder (for the high-water mark).
  void run(Item root, std::size_t base_bytes) {
    base_bytes_ = base_bytes;
    std::vector<Item> stack;
    live_ = root.buf.size();
    stack.push_back(std::move(root));
    while (!stack.empty()) {
      Item it = std::move(stack.back());
      stack.pop_back();
      if (defer_at_ && it.count <= defer_at_ && it.count >= defer_at_ / kTaskShare && it.count > 0) {
        deferred.push_back(std::move(it));  // still counted in live_: it is held until its task runs
        continue;
      }
      process(it, stack);
      live_ -= it.buf.size();
      give(it.buf);
    }
  }
  std::size_t live_bytes() const { return live_ * 4; }

 private:
  const BspTree::Impl& D;
  const BspOptions& opt;
  FragmentStore& F;
  std::vector<FreePlane>& free_;
  Subtree& out_;
  SplitMix rng;
  std::size_t defer_at_ = 0, live_ = 0, base_bytes_ = 0;
  std::vector<std::uint32_t> offsets_;
  std::vector<Box3> boxes_;
  std::vector<Vec3> inputs_;  // input points among the sampled fragments' vertices
  std::vector<double> vals_;
  // Small fragment buffers are reused rather than freed and allocated again for each node's two
  // children (nearly every node is small; 1-2% of a build, measured on faulted parts).
  static constexpr std::size_t kPoolCapacity = 1024;
  std::vector<std::vector<std::uint32_t>> pool_;

  std::vector<std::uint32_t> take(std::size_t want) {
    std::vector<std::uint32_t> v;
    if (want <= kPoolCapacity && !pool_.empty()) {
      v = std::move(pool_.back());
      pool_.pop_back();
    } else {
      v.reserve(want <= kPoolCapacity ? kPoolCapacity : want);
    }
    return v;
  }
  void give(std::vector<std::uint32_t>& v) {
    if (v.capacity() == kPoolCapacity && pool_.size() < 64) {
      v.clear();
      pool_.push_back(std::move(v));
    } else {
      std::vector<std::uint32_t>().swap(v);
    }
  }

  void link(const Item& it, std::uint32_t v) {
    if (it.parent == kNone)
      out_.root = v;
    else if (it.back)
      out_.nodes[it.parent].back = v;
    else
      out_.nodes[it.parent].front = v;
  }

  void process(Item& it, std::vector<Item>& stack) {
    if (it.count == 0) {
      link(it, it.back ? kLeafIn : kLeafOut);
      ++out_.leaves;
      out_.depth_sum += it.depth;
      out_.max_depth = std::max<std::size_t>(out_.max_depth, it.depth);
      return;
    }
    auto id = static_cast<std::uint32_t>(out_.nodes.size());
    out_.nodes.push_back({0, kLeafOut, kLeafIn});
    link(it, id);
    Item front, back;
    // Each side gets about half the fragments plus the cut pieces.
    front.buf = take(it.buf.size() * 5 / 8 + 16);
    back.buf = take(it.buf.size() * 5 / 8 + 16);
    front.parent = back.parent = id;
    back.back = true;
    front.depth = back.depth = it.depth + 1;
    bool done = false;
    if (opt.order == BspOrder::Hybrid && it.count > opt.free_split_threshold) done = free_split(it, front, back, id);
    if (!done) {
      std::uint32_t s = choose(it);
      out_.nodes[id].plane = s;
      Partition p = F.partition(it.buf, s, front.buf, back.buf);
      front.count = p.front;
      back.count = p.back;
    }
    live_ += front.buf.size() + back.buf.size();
    // Everything this builder holds: fragments, cut vertices, classes and memos, its nodes.
    std::size_t held = base_bytes_ + live_ * 4 + F.bytes() + out_.nodes.capacity() * sizeof(Node) +
                       stack.capacity() * sizeof(Item);
    out_.peak_bytes = std::max(out_.peak_bytes, held);
    stack.push_back(std::move(back));
    stack.push_back(std::move(front));
  }

  // Free axis-aligned split. Along each axis, kFreeBins planes between the quartiles of the
  // fragments' box centres are scored like splitters (3 x cuts + imbalance, from the fragments'
  // rounded extents: a heuristic, the partition itself is exact); long thin triangles make a
  // plain median split cut far more. The best plane is moved between two input vertex
  // coordinates and accepted only when both sides receive fragments and none lies in it.
  bool free_split(Item& it, Item& front, Item& back, std::uint32_t id) {
    F.offsets(it.buf, offsets_);
    const std::size_t m = offsets_.size();
    if (m > kFreeSample) {  // keep every (m / kFreeSample)-th fragment: deterministic, input only
      const std::size_t stride = m / kFreeSample;
      std::size_t k = 0;
      for (std::size_t i = 0; i < m; i += stride) offsets_[k++] = offsets_[i];
      offsets_.resize(k);
    }
    F.sample(it.buf, offsets_, boxes_, inputs_);
    struct Pick {
      double score, x;
      int axis;
    };
    std::array<Pick, 3> picks;
    std::size_t n_picks = 0;
    for (int axis = 0; axis < 3; ++axis)
      if (auto p = best_free_plane(axis)) picks[n_picks++] = {p->first, p->second, axis};
    auto before = [](const Pick& a, const Pick& b) { return a.score < b.score || (a.score == b.score && a.axis < b.axis); };
    // At most three, by insertion: std::sort on this array trips GCC 12's -Warray-bounds (a false
    // positive in its 16-element insertion step).
    for (std::size_t i = 1; i < n_picks; ++i)
      for (std::size_t j = i; j > 0 && before(picks[j], picks[j - 1]); --j) std::swap(picks[j], picks[j - 1]);
    for (std::size_t k = 0; k < n_picks; ++k) {
      const Pick& pk = picks[k];
      // Between the sampled fragments' input coordinates: an unsampled vertex may still lie in
      // the plane (harmless: only a fragment wholly in it makes the split fail and the next pick
      // be tried).
      double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
      for (const Vec3& q : inputs_) {
        const double x = q[pk.axis];
        if (x <= pk.x)
          lo = std::max(lo, x);
        else
          hi = std::min(hi, x);
      }
      if (!std::isfinite(lo) || !std::isfinite(hi)) continue;
      // Not at the midpoint on every axis: on grids (generated, or midpoint-upsampled exports)
      // the x and y midpoints of a cell meet on its diagonal, so every cut vertex made there by
      // one free plane lay exactly in the other, and each took an exact evaluation to say so
      // (measured: all edge-point fallbacks of the utm model, 19% of those predicates).
      static constexpr double kAt[3] = {0.5, 0.4375, 0.5625};
      double c = lo + (hi - lo) * kAt[pk.axis];
      if (!(lo < c && c < hi)) c = hi;
      front.buf.clear();
      back.buf.clear();
      Partition p = F.partition_free(it.buf, pk.axis, c, front.buf, back.buf);
      if (p.front > 0 && p.back > 0 && p.coplanar == 0) {
        out_.nodes[id].plane = kFreeBit | static_cast<std::uint32_t>(free_.size() - 1);
        front.count = p.front;
        back.count = p.back;
        ++out_.free_splits;
        return true;
      }
      F.undo_free();
    }
    front.buf.clear();
    back.buf.clear();
    return false;
  }

  // Lowest-scoring of the binned planes along `axis` over boxes_: (score, position).
  std::optional<std::pair<double, double>> best_free_plane(int axis) {
    const std::size_t m = boxes_.size();
    // Quartiles of at most about kQuartileSample of the sampled centres (a heuristic window).
    const std::size_t stride = std::max<std::size_t>(1, m / kQuartileSample);
    vals_.clear();
    for (std::size_t i = 0; i < m; i += stride) vals_.push_back(0.5 * (boxes_[i].lo[axis] + boxes_[i].hi[axis]));
    // At most about 2 kQuartileSample values: one sort is cheaper than two nth_element calls
    // and picks the same quartiles.
    const std::size_t n = vals_.size();
    std::sort(vals_.begin(), vals_.end());
    double a = vals_[n / 4], b = vals_[(3 * n) / 4];
    if (!(a < b)) {  // half the centres share one coordinate: widen to all of them
      a = vals_.front();
      b = vals_.back();
      if (!(a < b)) return std::nullopt;
    }
    // Plane j (1..kFreeBins-1) at a + (b - a) j / kFreeBins. For each fragment: kl planes at or
    // below its low end, kh planes below its high end; it is cut by planes kl+1..kh.
    // Without branches: on these data they are taken at random, and mispredicted half the time.
    const double scale = kFreeBins / (b - a);
    auto planes_below = [&](double x, bool strict) {
      const double t = std::min(std::max((x - a) * scale, 0.0), double(kFreeBins));
      int k = static_cast<int>(t);  // planes 1..k are at or below x (k == t: plane k at x)
      k -= static_cast<int>(strict & (k == t));
      return std::clamp(k, 0, kFreeBins - 1);
    };
    std::array<int, kFreeBins + 1> cut_start{}, cut_end{}, right{};
    for (const Box3& fb : boxes_) {
      const int kl = planes_below(fb.lo[axis], false), kh = planes_below(fb.hi[axis], true);
      const int cut = kh > kl;
      cut_start[kl + 1] += cut;
      cut_end[kh + 1] += cut;
      ++right[kl];  // wholly at or above planes 1..kl
    }
    std::optional<std::pair<double, double>> best;
    int cuts = 0, above = static_cast<int>(m);
    for (int j = 1; j < kFreeBins; ++j) {
      cuts += cut_start[j] - cut_end[j];
      above -= right[j - 1];
      int below = static_cast<int>(m) - above - cuts;
      double score = 3.0 * cuts + std::abs(above - below);
      if (!best || score < best->first) best = std::make_pair(score, a + (b - a) * j / kFreeBins);
    }
    return best;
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
      double score = F.score(t, best == kNone ? std::numeric_limits<double>::infinity() : best_score);
      if (best == kNone || score < best_score) {
        best = t;
        best_score = score;
      }
    }
    return best;
  }
};

// The top of the tree on this thread, then the deferred subtrees as tasks (biggest first) on
// opt.threads workers, each with a fork of the fragment store; the results are stitched in task
// order, so the tree does not depend on the thread count or on scheduling.
void build_tree(BspTree::Impl& D, const BspOptions& opt, const std::vector<std::uint32_t>& placed) {
  FragmentStore F(D, D.free_planes);
  F.prepare(opt.edge_uses, placed);
  const std::size_t fixed =
      F.prepare_bytes + D.points.capacity() * sizeof(Vec3) + D.tris.capacity() * (sizeof(Tri) + 1);
  const std::size_t n = D.tris.size();
  Item root;
  root.buf.reserve(8 * n);
  for (std::uint32_t t = 0; t < n; ++t) F.push_triangle(root.buf, t);
  root.count = static_cast<std::uint32_t>(n);
  Subtree top;
  Builder main(D, opt, F, D.free_planes, top, builder_seed(opt.seed, 0), n >= kParallelMin ? n / kTaskShare : 0);
  main.run(std::move(root), fixed);
  const std::size_t at_fork = fixed + main.live_bytes() + F.bytes() + top.nodes.capacity() * sizeof(Node);

  std::vector<Item> tasks = std::move(main.deferred);
  std::vector<std::pair<std::uint32_t, bool>> hooks;
  for (Item& it : tasks) {
    hooks.emplace_back(it.parent, it.back);
    it.parent = kNone;  // a task's root is its subtree's root; the stitch hooks it in
  }
  std::vector<std::size_t> order(tasks.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return tasks[a].count > tasks[b].count; });
  const auto F0 = static_cast<std::uint32_t>(D.free_planes.size());
  std::vector<Subtree> sub(tasks.size());
  std::vector<std::vector<FreePlane>> sub_free(tasks.size());
  std::vector<std::size_t> sub_vertices(tasks.size(), 0);
  struct Worker {
    std::vector<FreePlane> free;
    std::optional<FragmentStore> store;
  };
  const unsigned workers = static_cast<unsigned>(std::min<std::size_t>(std::max(1u, opt.threads), tasks.size()));
  std::vector<std::unique_ptr<Worker>> ws;
  for (unsigned k = 0; k < workers; ++k) ws.push_back(std::make_unique<Worker>());
  std::vector<std::exception_ptr> errors(workers);
  std::atomic<std::size_t> next{0};
  auto work = [&](unsigned k) {
    try {
      Worker& me = *ws[k];
      me.store.emplace(F.fork(me.free));
      for (std::size_t i; (i = next++) < order.size();) {
        std::size_t t = order[i];
        Builder b(D, opt, *me.store, me.free, sub[t], builder_seed(opt.seed, t + 1));
        b.run(std::move(tasks[t]), 0);
        sub_free[t].assign(me.free.begin() + F0, me.free.end());
        sub_vertices[t] = me.store->own_split_vertices();
        me.store->rewind();
      }
    } catch (...) {
      errors[k] = std::current_exception();
    }
  };
  if (!tasks.empty()) run_workers(workers, work);
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);

  // Stitch: task nodes after the top's, free planes renumbered past the top's.
  BspStats& st = D.stats;
  D.nodes = std::move(top.nodes);
  D.root = top.root;
  std::size_t leaves = top.leaves, depth_sum = top.depth_sum, max_depth = top.max_depth;
  std::size_t free_splits = top.free_splits, split_vertices = F.split_vertex_count();
  std::vector<std::size_t> task_peaks;
  for (std::size_t t = 0; t < sub.size(); ++t) {
    const auto offset = static_cast<std::uint32_t>(D.nodes.size());
    const auto fbase = static_cast<std::uint32_t>(D.free_planes.size());
    auto relink = [&](std::uint32_t v) { return v >= kLeafOut ? v : v + offset; };
    for (Node nd : sub[t].nodes) {
      if ((nd.plane & kFreeBit) && (nd.plane & ~kFreeBit) >= F0) nd.plane = kFreeBit | ((nd.plane & ~kFreeBit) - F0 + fbase);
      nd.front = relink(nd.front);
      nd.back = relink(nd.back);
      D.nodes.push_back(nd);
    }
    D.free_planes.insert(D.free_planes.end(), sub_free[t].begin(), sub_free[t].end());
    auto [parent, back] = hooks[t];
    std::uint32_t r = relink(sub[t].root);
    if (parent == kNone)
      D.root = r;
    else
      (back ? D.nodes[parent].back : D.nodes[parent].front) = r;
    leaves += sub[t].leaves;
    depth_sum += sub[t].depth_sum;
    max_depth = std::max(max_depth, sub[t].max_depth);
    free_splits += sub[t].free_splits;
    split_vertices += sub_vertices[t];
    task_peaks.push_back(sub[t].peak_bytes);
  }
  st.nodes = D.nodes.size();
  st.leaves = leaves;
  st.max_depth = max_depth;
  st.mean_leaf_depth = leaves ? static_cast<double>(depth_sum) / static_cast<double>(leaves) : 0;
  st.free_splits = free_splits;
  st.plane_classes = F.plane_classes();
  st.split_vertices = split_vertices;
  st.subtree_tasks = tasks.size();
  st.split_fragments = F.splits;
  st.point_predicates = F.point_count;
  st.edge_predicates = F.edge_count;
  st.three_plane_predicates = F.three_count;
  for (const auto& w : ws) {
    if (!w->store) continue;
    st.split_fragments += w->store->splits;
    st.point_predicates += w->store->point_count;
    st.edge_predicates += w->store->edge_count;
    st.three_plane_predicates += w->store->three_count;
  }
  st.exact_fallbacks = st.point_predicates.fallbacks + st.edge_predicates.fallbacks + st.three_plane_predicates.fallbacks;
  // Tasks run `workers` at a time: bound the high-water mark by the largest ones together.
  std::sort(task_peaks.rbegin(), task_peaks.rend());
  std::size_t concurrent = at_fork;
  for (std::size_t k = 0; k < task_peaks.size() && k < std::max(1u, workers); ++k) concurrent += task_peaks[k];
  st.peak_transient_bytes = std::max(top.peak_bytes, tasks.empty() ? 0 : concurrent);
}

// Puts the triangles in Morton order of their centroids and the points in order of first use.
// A node's fragments then refer to nearby memory (points, vertex memos, classes), which the
// partition passes touch at every level: on upsampled real exports, whose triangle order has
// no locality, this cut the build by about 30% (the generated grids were already in scan order).
// Heuristic keys from rounded centroids; the order is a function of the input only.
// Returns where each triangle went (new index by old).
std::vector<std::uint32_t> spatial_order(BspTree::Impl& d) {
  const std::size_t n = d.tris.size();
  std::vector<std::uint32_t> placed(n);
  for (std::uint32_t i = 0; i < n; ++i) placed[i] = i;
  if (n < 2) return placed;
  Box3 b;
  for (const Tri& t : d.tris)
    for (auto v : t) b.add(d.points[v]);
  const double ext = std::max(b.max_extent(), 1e-300);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> key(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const Tri& t = d.tris[i];
    std::uint64_t code = 0;
    for (int c = 0; c < 3; ++c) {
      double u = ((d.points[t[0]][c] + d.points[t[1]][c] + d.points[t[2]][c]) / 3 - b.lo[c]) / ext;
      auto q = static_cast<std::uint64_t>(std::clamp(u, 0.0, 1.0) * 2097151.0);
      code |= spread3(q) << c;
    }
    key[i] = {code, i};
  }
  std::sort(key.begin(), key.end());
  std::vector<Tri> tris(n);
  std::vector<std::int8_t> shape(n);
  std::vector<std::uint32_t> remap(d.points.size(), kNone);
  std::vector<Vec3> pts;
  pts.reserve(std::min(d.points.size(), 3 * n));
  for (std::size_t k = 0; k < n; ++k) {
    placed[key[k].second] = static_cast<std::uint32_t>(k);
    Tri t = d.tris[key[k].second];
    for (auto& v : t) {
      if (remap[v] == kNone) {
        remap[v] = static_cast<std::uint32_t>(pts.size());
        pts.push_back(d.points[v]);
      }
      v = remap[v];
    }
    tris[k] = t;
    shape[k] = d.shape[key[k].second];
  }
  d.tris = std::move(tris);
  d.shape = std::move(shape);
  d.points = std::move(pts);
  return placed;
}

// True when a component of (b - a) x (c - a) is nonzero by Shewchuk's static orient2d bound, so
// the triangle is not degenerate; false leaves it to the exact 2D orientations.
bool surely_a_triangle(Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 u = b - a, v = c - a;
  constexpr double eps = 0x1p-53;
  constexpr double bound = (3.0 + 16.0 * eps) * eps;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double l = u[i] * v[j], r = u[j] * v[i];
    const double sum = std::fabs(l) + std::fabs(r);
    if (sum > 1e-250 && std::fabs(l - r) > bound * sum) return true;  // below 1e-250, underflow
  }
  return false;
}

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
    bool degenerate = !surely_a_triangle(a, b, c) && orient2d_axis(a, b, c, 0) == 0 &&
                      orient2d_axis(a, b, c, 1) == 0 && orient2d_axis(a, b, c, 2) == 0;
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
  // Edge uses sorted elsewhere number the soup's triangles: usable while none was dropped.
  BspOptions opt = options;
  if (opt.edge_uses && (d.stats.dropped_degenerate || !soup::are_manifold_edge_uses_of(*opt.edge_uses, solid.triangles)))
    opt.edge_uses = nullptr;
  d.stats.edge_uses_given = opt.edge_uses != nullptr;
  const std::vector<std::uint32_t> placed = spatial_order(d);
  build_tree(d, opt, placed);
  d.finalize();
  d.stats.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return tree;
}

}  // namespace hulk
