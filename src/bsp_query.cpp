// BSP queries: exact side of a point, with both-sides descent for points in a node's plane.
#include <string>

#include "bsp_internal.hpp"
#include "hulk/error.hpp"

namespace hulk {
using namespace bspi;

BspTree::BspTree() : impl_(std::make_unique<Impl>()) {}
BspTree::~BspTree() = default;
BspTree::BspTree(BspTree&&) noexcept = default;
BspTree& BspTree::operator=(BspTree&&) noexcept = default;

const BspStats& BspTree::stats() const { return impl_->stats; }

int BspTree::Impl::node_side(const Node& n, Vec3 p) const {
  if (n.plane & kFreeBit) {
    const FreePlane& f = free_planes[n.plane & ~kFreeBit];
    double v = p[f.axis];
    return v > f.value ? 1 : (v < f.value ? -1 : 0);
  }
  const Tri& t = tris[n.plane];
  std::int8_t code = shape[n.plane];
  if (code >= 0) {
    int axis = code & 3;
    double v = p[axis], c = points[t[0]][axis];
    int s = v > c ? 1 : (v < c ? -1 : 0);
    return (code & 4) ? -s : s;
  }
  std::size_t fb = 0;
  return orient3d(points[t[0]], points[t[1]], points[t[2]], p, fb);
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
Side descend(const BspTree::Impl& d, Vec3 p, OnNode&& on_node) {
  LinkStack stack;
  bool in = false, out = false;
  std::uint32_t link = d.root;
  for (;;) {
    while (link < kLeafOut) {
      const Node& n = d.nodes[link];
      on_node();
      int s = d.node_side(n, p);
      if (s > 0) {
        link = n.front;
      } else if (s < 0) {
        link = n.back;
      } else {
        stack.push(n.back);
        link = n.front;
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
  return descend(*impl_, p, [] {});
}

std::size_t BspTree::query_nodes_visited(Vec3 p) const {
  std::size_t n = 0;
  descend(*impl_, p, [&] { ++n; });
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
