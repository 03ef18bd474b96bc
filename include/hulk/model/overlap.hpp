// Overlapping solids in a model to be meshed: the exact test of `check` (interiors intersect;
// formations sharing an interface only touch), run over every part of every solid.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hulk/forest/forest.hpp"
#include "hulk/model/model.hpp"

namespace hulk {

struct SolidOverlap {
  std::size_t a = 0, b = 0;  // solid indices, a < b (a wins: first listed)
  std::string evidence;      // what proves it (crossing triangles, a vertex inside, ...)
  Vec3 where{};              // a point of the evidence (centroid of an example triangle of a)
};

// Pairs of solids whose interiors overlap, in (a, b) order.
std::vector<SolidOverlap> find_overlaps(const Model& model, unsigned threads);

// Solid b loses to an earlier solid a the cells whose centres lie in both: volume per solid
// (index) of the cells that went to an earlier solid while their centre is also inside b.
std::vector<double> overlap_losses(const Model& model, const std::vector<SolidOverlap>& overlaps,
                                   const Forest& forest, const std::vector<std::int32_t>& material,
                                   unsigned threads);

}  // namespace hulk
