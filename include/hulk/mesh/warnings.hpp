// End-of-run warnings: every formation out of target (or with no cells at all), with its
// figures, its mean thickness against its finest cells, what stopped the run and what would help.
#pragma once
#include <string>
#include <vector>

#include "hulk/mesh/mesher.hpp"

namespace hulk {

std::vector<std::string> accuracy_warnings(const MeshResult& result);

}  // namespace hulk
