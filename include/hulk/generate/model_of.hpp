// A generated model as a Model (tests, benchmarks): the generator depends on the model module,
// never the other way round.
#pragma once
#include "hulk/generate/generate.hpp"
#include "hulk/model/model.hpp"

namespace hulk {

// Its solids, parts, materials and box.
Model model_of(const GeneratedModel& g, const ModelOptions& options = {});

}  // namespace hulk
