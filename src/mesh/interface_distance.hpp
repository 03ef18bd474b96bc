// The report's distance figures: mean and max distance from interface-cell centres to the
// surface of their own formation (to every solid for background cells), kept cheap across
// cycles. A leaf that is the same cell with the same material as in the previous cycle keeps its
// distance (same centre, same surface: the same number); every other interface cell is searched,
// starting from the previous cycle's nearest point of the cell it came from (its parent, or the
// first of the merged children), which bounds the search tightly, and within twice the cell's
// diagonal (where a neighbour of another material puts the surface when solids do not overlap),
// widened to the whole model when nothing is that near. Seed and bound change the cost only,
// not the answer: the search always returns the nearest point (distances in doubles, exact up
// to their rounding). When more cells need a search than `sample`, only a deterministic sample
// of them is searched (distance_sample.hpp) and the mean is an estimate with a stated interval.
#pragma once
#include <cstdint>
#include <vector>

#include "hulk/forest/forest.hpp"
#include "hulk/model/model.hpp"
#include "distance_sample.hpp"

namespace hulk::mesh_detail {

struct DistanceFigures : DistanceEstimate {
  std::size_t searched = 0;  // interface cells whose nearest point was searched this cycle
  std::size_t kept = 0;      // unchanged interface cells that kept the previous cycle's distance
  std::size_t widened = 0;   // searched cells whose surface was not within twice their diagonal
};

class InterfaceDistances {
 public:
  // `from`: provenance of f's leaves from the previous cycle's forest (nullptr on the first);
  // `sample`: cells searched at most (0: all, exact figures).
  DistanceFigures update(const Forest& f, const std::vector<std::int32_t>& mat,
                         const std::vector<std::uint8_t>& interface_cell, const std::vector<Provenance>* from,
                         const Model& model, int cycle, std::size_t sample, unsigned threads);

 private:
  static constexpr std::uint32_t kNoPart = 0xFFFFFFFFu;
  struct Nearest {
    double distance = 0;
    Vec3 point;
    std::uint32_t part = kNoPart;  // kNoPart: not computed (not an interface cell)
    std::int32_t material = 0;
  };
  // The previous cycle's computed (kept or searched) cells: leaf indices, ascending, and values.
  std::vector<std::uint32_t> prev_leaf_;
  std::vector<Nearest> prev_;
};

}  // namespace hulk::mesh_detail
