// Generated models as GOCAD TSurf and Model3d files (self-contained exact test data).
#include <filesystem>

#include <nlohmann/json.hpp>

#include "hulk/common/error.hpp"
#include "hulk/generate/generate.hpp"
#include "hulk/io/writer.hpp"
#include "hulk/surface_io/gocad.hpp"

namespace hulk {

std::string write_model_gocad(const GeneratedModel& model, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create directory: " + ec.message());
  nlohmann::ordered_json j;
  j["hulk_model"] = 1;
  j["kind"] = model.kind;
  const Box3& b = model.box;
  j["box"] = {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z};
  j["background_material"] = model.background_material;
  j["solids"] = nlohmann::ordered_json::array();
  std::vector<GocadSolid> solids;
  for (const auto& s : model.solids) {
    nlohmann::ordered_json js;
    js["name"] = s.name;
    js["material"] = s.material;
    js["files"] = nlohmann::ordered_json::array();
    GocadSolid gs{s.name, {}};
    for (const auto& p : s.parts) {
      std::string file = fs::path(p.file).replace_extension(".ts").string();
      write_tsurf((fs::path(dir) / file).string(), p.soup);
      js["files"].push_back(file);
      gs.parts.push_back(&p.soup);
    }
    js["volume"] = s.volume;
    j["solids"].push_back(std::move(js));
    solids.push_back(std::move(gs));
  }
  io::AtomicFile manifest((fs::path(dir) / "model_ts.json").string());
  manifest.write(j.dump(2) + "\n");
  manifest.commit();
  std::string ml = (fs::path(dir) / "model.ml").string();
  write_gocad_model(ml, model.kind, solids);
  return ml;
}

}  // namespace hulk
