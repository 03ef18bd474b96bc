// Generated models as GOCAD TSurf and Model3d files (self-contained exact test data).
#include <filesystem>

#include <nlohmann/json.hpp>

#include "generate_detail.hpp"
#include "hulk/common/error.hpp"
#include "hulk/generate/generate.hpp"
#include "hulk/io/writer.hpp"
#include "hulk/surface_io/gocad.hpp"

namespace hulk {

std::string write_model_gocad(const GeneratedModel& model, const std::string& dir) {
  namespace fs = std::filesystem;
  gen::write_manifest(model, dir, "model_ts.json", [&](const GeneratedPart& p) {
    std::string file = fs::path(p.file).replace_extension(".ts").string();
    write_tsurf((fs::path(dir) / file).string(), p.soup);
    return file;
  });
  std::vector<GocadSolid> solids;
  for (const auto& s : model.solids) {
    GocadSolid gs{s.name, {}};
    for (const auto& p : s.parts) gs.parts.push_back(&p.soup);
    solids.push_back(std::move(gs));
  }
  std::string ml = (fs::path(dir) / "model.ml").string();
  write_gocad_model(ml, model.kind, solids);
  return ml;
}

}  // namespace hulk
