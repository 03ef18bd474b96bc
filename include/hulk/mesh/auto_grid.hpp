// The automatic background grid of `adaptive`: flat root cells where the model is layered and
// much wider than thick, and enough of them that the thinnest formation gets several cells
// across at the finest level.
#pragma once
#include <array>
#include <cstddef>
#include <map>
#include <string>

#include "hulk/common/geometry.hpp"
#include "hulk/model/model.hpp"

namespace hulk {

// Mean thickness per material: 2 x volume / surface area (exact for a flat sheet, whose two
// faces carry almost all of its area; an under-estimate for compact bodies).
std::map<int, double> formation_thickness(const Model& model);

struct GridChoice {
  std::array<int, 3> roots{};
  std::string reason;  // one line: what was chosen and why
};

// Roots for `box` such that the background grid (roots refined R times) has about `cells` cells
// (more when the thinnest formation needs it, at most max_cells / 8), with cells flattened along
// the box's thinnest axis by up to 8:1 when the formations are layered.
GridChoice automatic_roots(const Box3& box, const Model& model, const std::map<int, double>& thickness,
                           std::size_t cells, int initial_refinement, int levels_below_background,
                           std::size_t max_cells);

}  // namespace hulk
