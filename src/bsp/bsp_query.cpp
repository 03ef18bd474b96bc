// BSP queries: exact side of a point, with both-sides descent for points in a node's plane.
#include <cstring>
#include <span>
#include <stdexcept>
#include <vector>
#include <string>

#include "bsp_internal.hpp"
#include "hulk/common/error.hpp"

namespace hulk {
using namespace bspi;

BspTree::BspTree() : impl_(std::make_unique<Impl>()) {}
BspTree::~BspTree() = default;
BspTree::BspTree(BspTree&&) noexcept = default;
BspTree& BspTree::operator=(BspTree&&) noexcept = default;

const BspStats& BspTree::stats() const { return impl_->stats; }
const Box3& BspTree::bounds() const { return impl_->box; }

void BspTree::Impl::finalize() {
  std::vector<std::uint32_t> remap(points.size(), kLeafIn);
  qnodes.resize(nodes.size());
  qpoints.clear();
  auto axis_node = [](QNode& q, int axis, bool neg, double value) {
    q.w[0] = kAxisTag | static_cast<std::uint32_t>(axis) | (neg ? 4u : 0u);
    std::memcpy(&q.w[1], &value, sizeof value);
  };
  box = Box3{};
  for (const Tri& t : tris)
    for (auto v : t) box.add(points[v]);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    QNode& q = qnodes[i];
    q.w[3] = n.front;
    q.w[4] = n.back;
    if (n.plane & kFreeBit) {
      const FreePlane& f = free_planes[n.plane & ~kFreeBit];
      axis_node(q, f.axis, false, f.value);
      continue;
    }
    const Tri& t = tris[n.plane];
    std::int8_t code = shape[n.plane];
    if (code >= 0) {
      axis_node(q, code & 3, (code & 4) != 0, points[t[0]][code & 3]);
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      std::uint32_t& r = remap[t[k]];
      if (r == kLeafIn) {
        r = static_cast<std::uint32_t>(qpoints.size());
        qpoints.push_back(points[t[k]]);
      }
      q.w[k] = r;
    }
  }
  std::vector<Vec3>().swap(points);
  std::vector<Tri>().swap(tris);
  std::vector<std::int8_t>().swap(shape);
  std::vector<Node>().swap(nodes);
  std::vector<FreePlane>().swap(free_planes);
  qpoints.shrink_to_fit();
  stats.memory_bytes = qnodes.size() * sizeof(QNode) + qpoints.size() * sizeof(Vec3);
}

namespace {
// An axis-aligned query node's plane: x[axis] = value, its positive side where flip * (x[axis] -
// value) > 0.
struct AxisPlane {
  int axis, flip;
  double value;
};
AxisPlane axis_plane(const BspTree::Impl::QNode& n) {
  AxisPlane a{static_cast<int>(n.w[0] & 3u), (n.w[0] & 4u) ? -1 : 1, 0.0};
  std::memcpy(&a.value, &n.w[1], sizeof a.value);
  return a;
}
}  // namespace

int BspTree::Impl::node_side(const QNode& n, Vec3 p) const {
  if (n.w[0] & kAxisTag) {
    const AxisPlane a = axis_plane(n);
    const double v = p[a.axis];
    return a.flip * ((v > a.value) - (v < a.value));
  }
  std::size_t fb = 0;
  return orient3d(qpoints[n.w[0]], qpoints[n.w[1]], qpoints[n.w[2]], p, fb);
}

namespace {
// Pending back links of nodes whose plane holds the query point.
class LinkStack {
 public:
  void push(std::uint32_t v) {
    if (n_ < kSmall)
      small_[n_++] = v;
    else
      big_.push_back(v);
  }
  bool pop(std::uint32_t& v) {
    if (!big_.empty()) {
      v = big_.back();
      big_.pop_back();
      return true;
    }
    if (n_ == 0) return false;
    v = small_[--n_];
    return true;
  }

 private:
  static constexpr int kSmall = 64;
  std::uint32_t small_[kSmall];
  int n_ = 0;
  std::vector<std::uint32_t> big_;
};

// Visits every leaf whose closed cell holds p; the answer is the union of their labels.
template <class OnNode>
Side descend(const BspTree::Impl& d, Vec3 p, std::uint32_t link, OnNode&& on_node) {
  LinkStack stack;
  bool in = false, out = false;
  if (!d.box.contains(p)) return Side::Outside;
  for (;;) {
    while (link < kLeafOut) {
      const BspTree::Impl::QNode& n = d.qnodes[link];
      // The next record is needed after the plane test: start both loads now.
      if (n.w[3] < kLeafOut) __builtin_prefetch(&d.qnodes[n.w[3]]);
      if (n.w[4] < kLeafOut) __builtin_prefetch(&d.qnodes[n.w[4]]);
      on_node();
      int s = d.node_side(n, p);
      if (s > 0) {
        link = n.w[3];
      } else if (s < 0) {
        link = n.w[4];
      } else {
        stack.push(n.w[4]);
        link = n.w[3];
      }
    }
    (link == kLeafIn ? in : out) = true;
    if (in && out) return Side::OnBoundary;
    if (!stack.pop(link)) break;
  }
  return in ? Side::Inside : Side::Outside;
}
}  // namespace

Side BspTree::side(Vec3 p) const {
  return descend(*impl_, p, impl_->root, [] {});
}

Side BspTree::side(Vec3 p, NodeId entry) const {
  return descend(*impl_, p, entry, [] {});
}

namespace {
// The batch descent: ids_[begin, end) reach `link`. Each point's reached leaves are OR-ed into
// seen_ (1: an in leaf, 2: an out leaf), the union side() takes. Points in a node's plane go
// down both sides, as in descend().
class ManyDescent {
 public:
  // The buffers are the thread's, kept between calls (no allocation per batch).
  struct Buffers {
    std::vector<std::uint32_t> ids;
    std::vector<std::int8_t> sign;
  };
  // Reached leaves are OR-ed into seen[id] for the point ids given to run().
  ManyDescent(const BspTree::Impl& d, std::span<const Vec3> pts, std::span<std::uint8_t> seen, Buffers& b)
      : d_(d), pts_(pts), ids_(b.ids), seen_(seen), sign_(b.sign) {
    ids_.clear();
  }
  std::vector<std::uint32_t>& ids() { return ids_; }

  // `box` holds the points ids_[begin, end): a plane that leaves it strictly on one side sends
  // them all that way without a test per point.
  void run(std::uint32_t link, std::size_t begin, std::size_t end, const Box3& box) {
    while (link < kLeafOut) {
      const BspTree::Impl::QNode& n = d_.qnodes[link];
      if (n.w[3] < kLeafOut) __builtin_prefetch(&d_.qnodes[n.w[3]]);
      if (n.w[4] < kLeafOut) __builtin_prefetch(&d_.qnodes[n.w[4]]);
      const int s = decide(n, begin, end, box);
      if (s > 0) {
        link = n.w[3];
      } else if (s < 0) {
        link = n.w[4];
      } else {
        // Split: the front set (s >= 0) and the back set (s <= 0) appended, then each descended.
        const std::size_t f0 = ids_.size();
        ids_.resize(f0 + 2 * (end - begin));  // room for both sets (points in the plane go to both)
        std::uint32_t* ids = ids_.data();
        const std::int8_t* sign = sign_.data();
        Box3 front, back;
        std::size_t f1 = f0;
        for (std::size_t k = begin; k < end; ++k)
          if (sign[k - begin] >= 0) {
            ids[f1++] = ids[k];
            front.add(pts_[ids[k]]);
          }
        std::size_t f2 = f1;
        for (std::size_t k = begin; k < end; ++k)
          if (sign[k - begin] <= 0) {
            ids[f2++] = ids[k];
            back.add(pts_[ids[k]]);
          }
        ids_.resize(f2);
        if (f1 > f0) run(n.w[3], f0, f1, front);
        if (f2 > f1) run(n.w[4], f1, f2, back);
        ids_.resize(f0);
        return;
      }
    }
    const std::uint8_t bit = link == kLeafIn ? 1 : 2;
    for (std::size_t k = begin; k < end; ++k) seen_[ids_[k]] |= bit;
  }

 private:
  // Below this many points a plane is tested at the points themselves, not at the box corners.
  static constexpr std::size_t kBoxMin = 8;

  // Where node n sends the points ids_[begin, end): 1 all to the front, -1 all to the back, 0
  // split (then sign_ holds each point's side). The whole (closed) box is tested first: an axis
  // plane compares its extent; a triangle's plane needs all 8 corners on one side, each proven
  // by the filter alone (the plane is affine, so the box is then on that side too). The inexact
  // kernel keeps its per-point rounded signs.
  int decide(const BspTree::Impl::QNode& n, std::size_t begin, std::size_t end, const Box3& box) {
    int pos = 0, neg = 0;
    auto count = [&](std::size_t k, int s) {
      sign_[k - begin] = static_cast<std::int8_t>(s);
      pos += s > 0;
      neg += s < 0;
    };
    auto result = [&] {
      const int all = static_cast<int>(end - begin);
      return pos == all ? 1 : (neg == all ? -1 : 0);
    };
    if (n.w[0] & BspTree::Impl::kAxisTag) {  // the node decoded once for all the points
      const AxisPlane a = axis_plane(n);
      if (box.lo[a.axis] > a.value) return a.flip;
      if (box.hi[a.axis] < a.value) return -a.flip;
      for (std::size_t k = begin; k < end; ++k) {
        const double v = pts_[ids_[k]][a.axis];
        count(k, a.flip * ((v > a.value) - (v < a.value)));
      }
      return result();
    }
#ifndef HULK_INEXACT
    if (end - begin > 1) {
      // The plane's half of the determinant once for all the points here.
      const PointSideFilter f(d_.qpoints[n.w[0]], d_.qpoints[n.w[1]], d_.qpoints[n.w[2]]);
      if (end - begin >= kBoxMin) {
        if (const int s = f.proven_side(box)) return s;
      }
      std::size_t fb = 0;
      for (std::size_t k = begin; k < end; ++k) count(k, f.side(pts_[ids_[k]], fb));
      return result();
    }
#else
    (void)box;
#endif
    for (std::size_t k = begin; k < end; ++k) count(k, d_.node_side(n, pts_[ids_[k]]));
    return result();
  }

  const BspTree::Impl& d_;
  std::span<const Vec3> pts_;
  std::vector<std::uint32_t>& ids_;
  std::span<std::uint8_t> seen_;
  std::vector<std::int8_t>& sign_;
};
}  // namespace

void BspTree::sides(std::span<const Vec3> points, std::span<const std::uint32_t> ids, NodeId entry,
                    std::span<std::uint8_t> seen) const {
  const Impl& d = *impl_;
  thread_local ManyDescent::Buffers buffers;
  ManyDescent run(d, points, seen, buffers);
  std::vector<std::uint32_t>& in_box = run.ids();
  Box3 box;
  for (std::uint32_t id : ids) {
    if (id >= points.size() || id >= seen.size()) throw std::invalid_argument("BspTree::sides: point id out of range");
    seen[id] = 0;
    const Vec3& p = points[id];
    if (!d.box.contains(p)) continue;  // outside the triangles' box: outside
    in_box.push_back(id);
    box.add(p);
  }
  const std::size_t n = in_box.size();
  if (buffers.sign.size() < n) buffers.sign.resize(n);
  if (n) run.run(entry, 0, n, box);
}

void BspTree::sides(std::span<const Vec3> points, NodeId entry, std::span<Side> out) const {
  if (out.size() != points.size()) throw std::invalid_argument("BspTree::sides: output size differs");
  thread_local std::vector<std::uint32_t> ids;
  thread_local std::vector<std::uint8_t> seen;
  ids.resize(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) ids[k] = static_cast<std::uint32_t>(k);
  seen.resize(points.size());
  sides(points, ids, entry, seen);
  for (std::size_t k = 0; k < points.size(); ++k)
    out[k] = seen[k] == 3 ? Side::OnBoundary : (seen[k] == 1 ? Side::Inside : Side::Outside);
}

BspTree::NodeId BspTree::entry(const Box3& box) const { return entry(box, impl_->root); }

BspTree::NodeId BspTree::entry(const Box3& box, NodeId from) const {
  const Impl& d = *impl_;
  std::uint32_t link = from;
  while (link < kLeafOut) {
    const Impl::QNode& n = d.qnodes[link];
    int s;
    if (n.w[0] & Impl::kAxisTag) {
      // Axis plane: the box's extent along the axis decides it (the corners share those values).
      const AxisPlane a = axis_plane(n);
      s = a.flip * (box.lo[a.axis] > a.value ? 1 : (box.hi[a.axis] < a.value ? -1 : 0));
    } else {
      s = d.node_side(n, box.lo);
      for (int k = 1; k < 8 && s != 0; ++k) {
        const Vec3 corner{(k & 1) ? box.hi.x : box.lo.x, (k & 2) ? box.hi.y : box.lo.y,
                          (k & 4) ? box.hi.z : box.lo.z};
        if (d.node_side(n, corner) != s) s = 0;
      }
    }
    if (s == 0) break;
    link = s > 0 ? n.w[3] : n.w[4];
  }
  return link;
}

std::size_t BspTree::query_nodes_visited(Vec3 p) const {
  std::size_t n = 0;
  descend(*impl_, p, impl_->root, [&] { ++n; });
  return n;
}

BspOrder parse_bsp_order(const std::string& name) {
  if (name == "hybrid") return BspOrder::Hybrid;
  if (name == "random") return BspOrder::Random;
  if (name == "input") return BspOrder::Input;
  throw InputError("unknown BSP order '" + name + "' (expected hybrid, random or input)");
}

const char* to_string(BspOrder order) {
  switch (order) {
    case BspOrder::Hybrid: return "hybrid";
    case BspOrder::Random: return "random";
    case BspOrder::Input: return "input";
  }
  return "?";
}

const char* to_string(Side side) {
  switch (side) {
    case Side::Outside: return "outside";
    case Side::Inside: return "inside";
    case Side::OnBoundary: return "boundary";
  }
  return "?";
}

}  // namespace hulk
