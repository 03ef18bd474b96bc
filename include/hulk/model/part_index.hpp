// A static bounding-volume hierarchy over the bounding boxes of a model's parts, so that the
// point and box queries of the model touch the parts near the query, not all of them (a model
// of 10,000 small solids). It only narrows the candidates: every decision stays with the exact
// per-part predicates, and callers that need priority order sort the candidates they get.
#pragma once
#include <cstdint>
#include <vector>

#include "hulk/common/geometry.hpp"

namespace hulk {

class PartIndex {
 public:
  PartIndex() = default;
  // boxes[i] is the box of item ids[i]. The tree depends only on the boxes and ids.
  PartIndex(const std::vector<Box3>& boxes, const std::vector<std::uint32_t>& ids);

  bool empty() const { return nodes_.empty(); }
  std::size_t size() const { return ids_.size(); }

  // f(id) for every item whose closed box contains p, in no particular order.
  template <class F>
  void containing(Vec3 p, F&& f) const {
    if (nodes_.empty()) return;
    std::uint32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top) {
      const Node& n = nodes_[stack[--top]];
      if (!n.box.contains(p)) continue;
      if (n.count) {
        for (std::uint32_t k = n.first; k < n.first + n.count; ++k)
          if (boxes_[k].contains(p)) f(ids_[k]);
      } else {
        stack[top++] = n.first;
        stack[top++] = n.first + 1;
      }
    }
  }

  // f(id) for every item whose closed box meets the closed box b, until f returns true (stop).
  // Returns whether f stopped it.
  template <class F>
  bool meeting(const Box3& b, F&& f) const {
    if (nodes_.empty()) return false;
    std::uint32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top) {
      const Node& n = nodes_[stack[--top]];
      if (!n.box.meets(b)) continue;
      if (n.count) {
        for (std::uint32_t k = n.first; k < n.first + n.count; ++k)
          if (boxes_[k].meets(b) && f(ids_[k])) return true;
      } else {
        stack[top++] = n.first;
        stack[top++] = n.first + 1;
      }
    }
    return false;
  }

  // Nearest-first search: f(id) for the items whose box lies closer than sqrt(bound2) to p
  // (box.distance2(p) < bound2), nearer boxes first; f may lower bound2 as it finds
  // nearer things, which prunes the rest. Boxes at or beyond the bound are skipped, so a caller
  // that must not miss an item at exactly the bound passes a slightly larger one.
  template <class F>
  void nearest(Vec3 p, double& bound2, F&& f) const {
    if (nodes_.empty()) return;
    struct Entry {
      std::uint32_t node;
      double d2;
    };
    Entry stack[64];
    int top = 0;
    stack[top++] = {0, nodes_[0].box.distance2(p)};
    while (top) {
      const Entry e = stack[--top];
      if (!(e.d2 < bound2)) continue;
      const Node& n = nodes_[e.node];
      if (n.count) {
        for (std::uint32_t k = n.first; k < n.first + n.count; ++k)
          if (boxes_[k].distance2(p) < bound2) f(ids_[k]);
      } else {
        const double a = nodes_[n.first].box.distance2(p), c = nodes_[n.first + 1].box.distance2(p);
        // The nearer child is pushed last, so it is searched first.
        if (a <= c) {
          stack[top++] = {n.first + 1, c};
          stack[top++] = {n.first, a};
        } else {
          stack[top++] = {n.first, a};
          stack[top++] = {n.first + 1, c};
        }
      }
    }
  }

 private:
  // Inner node: children at first, first + 1 (count 0). Leaf: items [first, first + count).
  struct Node {
    Box3 box;
    std::uint32_t first = 0, count = 0;
  };
  void build(std::uint32_t node, std::uint32_t begin, std::uint32_t end, int depth);
  std::vector<Node> nodes_;
  std::vector<Box3> boxes_;         // in leaf order
  std::vector<std::uint32_t> ids_;  // in leaf order
};

}  // namespace hulk
