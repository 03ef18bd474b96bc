#include "hulk/generate/model_of.hpp"

namespace hulk {

Model model_of(const GeneratedModel& g, const ModelOptions& options) {
  std::vector<SolidInput> solids;
  for (const auto& s : g.solids) {
    SolidInput in{s.name, s.material, {}};
    for (const auto& p : s.parts) in.parts.push_back(p.soup);
    solids.push_back(std::move(in));
  }
  Model m = Model::from_solids(std::move(solids), options, g.background_material);
  m.set_box(g.box);
  return m;
}

}  // namespace hulk
