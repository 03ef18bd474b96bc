// PartIndex: median splits of the box centres along the widest axis, a few items per leaf.
#include "hulk/model/part_index.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace hulk {
namespace {

constexpr std::uint32_t kLeafSize = 4;

Vec3 centre(const Box3& b) { return 0.5 * (b.lo + b.hi); }

}  // namespace

PartIndex::PartIndex(const std::vector<Box3>& boxes, const std::vector<std::uint32_t>& ids) {
  if (boxes.size() != ids.size()) throw std::invalid_argument("PartIndex: one box per id");
  if (boxes.empty()) return;
  std::vector<std::uint32_t> order(boxes.size());
  std::iota(order.begin(), order.end(), 0u);
  boxes_.reserve(boxes.size());
  ids_.reserve(ids.size());
  for (auto i : order) {
    boxes_.push_back(boxes[i]);
    ids_.push_back(ids[i]);
  }
  nodes_.reserve(2 * boxes.size() / kLeafSize + 2);
  nodes_.emplace_back();
  build(0, 0, static_cast<std::uint32_t>(boxes_.size()), 0);
}

void PartIndex::build(std::uint32_t node, std::uint32_t begin, std::uint32_t end, int depth) {
  Box3 box, centres;
  for (std::uint32_t k = begin; k < end; ++k) {
    box.add(boxes_[k]);
    centres.add(centre(boxes_[k]));
  }
  nodes_[node].box = box;
  // Depth 40 holds 2^40 leaves, far more than fit in memory: a guard for the fixed query stacks.
  if (end - begin <= kLeafSize || depth >= 40) {
    nodes_[node].first = begin;
    nodes_[node].count = end - begin;
    return;
  }
  const Vec3 e = centres.extent();
  const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
  // Sort this range by centre along the axis (ties by id: the tree depends on the input only).
  std::vector<std::uint32_t> perm(end - begin);
  std::iota(perm.begin(), perm.end(), begin);
  const std::uint32_t mid_rank = (end - begin) / 2;
  std::nth_element(perm.begin(), perm.begin() + mid_rank, perm.end(), [&](std::uint32_t a, std::uint32_t b) {
    const double ca = boxes_[a].lo[axis] + boxes_[a].hi[axis], cb = boxes_[b].lo[axis] + boxes_[b].hi[axis];
    return ca < cb || (ca == cb && ids_[a] < ids_[b]);
  });
  std::vector<Box3> bx;
  std::vector<std::uint32_t> id;
  bx.reserve(perm.size());
  id.reserve(perm.size());
  for (auto k : perm) {
    bx.push_back(boxes_[k]);
    id.push_back(ids_[k]);
  }
  std::copy(bx.begin(), bx.end(), boxes_.begin() + begin);
  std::copy(id.begin(), id.end(), ids_.begin() + begin);
  const auto children = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  nodes_.emplace_back();
  nodes_[node].first = children;
  nodes_[node].count = 0;
  build(children, begin, begin + mid_rank, depth + 1);
  build(children + 1, begin + mid_rank, end, depth + 1);
}

}  // namespace hulk
