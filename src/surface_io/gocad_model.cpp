// GOCAD Model3d (.ml): the model section names TFACE parts (TFACE id type surface + three key
// vertices giving the part's orientation), REGIONs as signed lists of parts and LAYERs as
// lists of regions; the TSurf objects after it hold the triangles, one TFACE block per part in
// the order the model lists them. A region becomes one closed surface, oriented outward: the
// key triangle's normal of a part listed with '+' points out of the region, with '-' into it
// (flipped). A part listed with both signs lies inside the region (a fault that ends in it)
// and is dropped from its shell.
#include <array>
#include <map>

#include "gocad_text.hpp"
#include "hulk/common/error.hpp"
#include "hulk/surface_io/gocad.hpp"
#include "surface_io_internal.hpp"

namespace hulk {
namespace {

using surface_io::GocadRecord;

struct PartRef {
  std::string surface;
  std::size_t ordinal = 0;  // index among the TFACEs of that surface
  std::size_t line = 0;
  std::vector<Vec3> key;    // the three key vertices
};

struct RegionDef {
  int id = 0;
  std::string name;
  std::size_t line = 0;
  std::vector<long long> signed_parts;
};

// Reads the integers following a keyword record until the terminating 0.
std::vector<long long> id_list(const std::vector<GocadRecord>& recs, std::size_t& i, const std::string& file,
                               const std::string& what) {
  std::vector<long long> ids;
  const std::size_t start = recs[i].line;
  for (++i; i < recs.size(); ++i) {
    const auto& r = recs[i];
    if (surface_io::is_gocad_keyword(r.tokens[0])) break;
    for (auto tok : r.tokens) {
      long long v = 0;
      if (!surface_io::parse_int(tok, v))
        throw InputError(file + ":" + std::to_string(r.line) + ": " + what + ": not an integer: '" +
                         std::string(tok.substr(0, 40)) + "'");
      if (v == 0) {
        ++i;
        return ids;
      }
      ids.push_back(v);
    }
  }
  throw InputError(file + ":" + std::to_string(start) + ": " + what + ": list not terminated by 0");
}

// The orientation of `tris` relative to the key triangle: +1 same, -1 reversed.
int key_orientation(const std::vector<Tri>& tris, const std::vector<Vec3>& pts, const std::vector<Vec3>& key) {
  for (const Tri& t : tris)
    for (int r = 0; r < 3; ++r) {
      if (pts[t[r]] != key[0]) continue;
      if (pts[t[(r + 1) % 3]] == key[1] && pts[t[(r + 2) % 3]] == key[2]) return 1;
      if (pts[t[(r + 1) % 3]] == key[2] && pts[t[(r + 2) % 3]] == key[1]) return -1;
    }
  return 0;
}

}  // namespace

GocadModel parse_gocad_model(std::string_view bytes, const std::string& file) {
  auto objects = surface_io::split_gocad_objects(bytes, file);
  if (objects[0].type != "Model3d")
    throw InputError(file + ":" + std::to_string(objects[0].line) + ": GOCAD " + objects[0].type +
                     " object where a Model3d (.ml) was expected");
  GocadModel model;
  model.name = objects[0].name;
  std::map<long long, PartRef> parts;
  std::map<std::string, std::size_t> parts_per_surface;
  std::vector<RegionDef> regions;
  std::map<long long, std::string> layer_of_region;
  const auto& recs = objects[0].records;
  for (std::size_t i = 0; i < recs.size();) {
    const GocadRecord& r = recs[i];
    auto fail = [&](const std::string& what) { throw InputError(file + ":" + std::to_string(r.line) + ": " + what); };
    const std::string_view key = r.tokens[0];
    if (key == "TFACE") {
      long long id = 0;
      if (r.tokens.size() < 4 || !surface_io::parse_int(r.tokens[1], id))
        fail("TFACE needs an id, a type and a surface name");
      PartRef ref{std::string(r.tokens[3]), 0, r.line, {}};
      ref.ordinal = parts_per_surface[ref.surface]++;
      for (++i; i < recs.size() && ref.key.size() < 3 && !surface_io::is_gocad_keyword(recs[i].tokens[0]); ++i) {
        Vec3 p;
        if (recs[i].tokens.size() != 3 || !surface_io::parse_double(recs[i].tokens[0], p.x) ||
            !surface_io::parse_double(recs[i].tokens[1], p.y) || !surface_io::parse_double(recs[i].tokens[2], p.z))
          throw InputError(file + ":" + std::to_string(recs[i].line) + ": TFACE " + std::to_string(id) +
                           ": a key vertex needs three numbers");
        ref.key.push_back(p);
      }
      if (ref.key.size() != 3) fail("TFACE " + std::to_string(id) + " needs three key vertices");
      if (!parts.emplace(id, std::move(ref)).second) fail("TFACE id " + std::to_string(id) + " defined twice");
    } else if (key == "REGION" || key == "MODEL_REGION") {
      RegionDef def;
      if (r.tokens.size() < 3 || !surface_io::parse_int(r.tokens[1], def.id)) fail(std::string(key) + " needs an id and a name");
      def.name = std::string(r.tokens[2]);
      def.line = r.line;
      def.signed_parts = id_list(recs, i, file, "REGION " + def.name);
      regions.push_back(std::move(def));
    } else if (key == "LAYER") {
      if (r.tokens.size() < 2) fail("LAYER needs a name");
      std::string layer(r.tokens[1]);
      for (long long id : id_list(recs, i, file, "LAYER " + layer)) layer_of_region[id] = layer;
    } else if (key == "SURFACE" || key == "FAULT_BLOCK" || key == "CONTACT" || key == "BOUNDARY") {
      if (i + 1 < recs.size() && !surface_io::is_gocad_keyword(recs[i + 1].tokens[0]))
        id_list(recs, i, file, std::string(key));
      else
        ++i;
    } else if (!surface_io::is_gocad_keyword(key)) {
      fail("not a GOCAD record: '" + std::string(key.substr(0, 40)) + "'");
    } else {
      ++i;  // TSURF names, ZPOSITIVE and the like: the TSurf objects carry what is needed
    }
  }
  // The TSurf objects, by name (HEADER name:).
  std::map<std::string, TSurf> surfaces;
  for (std::size_t o = 1; o < objects.size(); ++o) {
    if (objects[o].type != "TSurf") continue;
    TSurf ts = surface_io::parse_tsurf(objects[o], file);
    std::string sname = ts.name;
    if (!surfaces.emplace(sname, std::move(ts)).second)
      throw InputError(file + ":" + std::to_string(objects[o].line) + ": a second TSurf named '" + sname + "'");
  }
  // Each part: its triangles, oriented so that its key triangle keeps the file's order.
  struct Part {
    const TSurf* surface = nullptr;
    const std::vector<Tri>* tris = nullptr;
    int orientation = 1;
  };
  std::map<long long, Part> resolved;
  for (const auto& [id, ref] : parts) {
    auto it = surfaces.find(ref.surface);
    const std::string at = file + ":" + std::to_string(ref.line) + ": TFACE " + std::to_string(id);
    if (it == surfaces.end()) throw InputError(at + ": its surface '" + ref.surface + "' is not in the file");
    if (ref.ordinal >= it->second.faces.size())
      throw InputError(at + " is part " + std::to_string(ref.ordinal + 1) + " of '" + ref.surface + "', whose TSurf has only " +
                       std::to_string(it->second.faces.size()) + " TFACE block(s)");
    Part p{&it->second, &it->second.faces[ref.ordinal], 0};
    if (p.tris->empty()) throw InputError(at + ": its TFACE block in '" + ref.surface + "' has no triangles");
    p.orientation = key_orientation(*p.tris, it->second.points, ref.key);
    if (p.orientation == 0)
      throw InputError(at + ": its three key vertices are not a triangle of that part of '" + ref.surface + "'");
    resolved[id] = p;
  }
  std::size_t universes = 0;
  for (const RegionDef& def : regions) {
    if (def.name == "Universe") {  // the outside of the model
      ++universes;
      continue;
    }
    std::map<long long, int> signs;  // bit 1: '+', bit 2: '-'
    for (long long s : def.signed_parts) signs[s < 0 ? -s : s] |= s > 0 ? 1 : 2;
    GocadRegion region;
    region.id = def.id;
    region.name = def.name;
    if (auto l = layer_of_region.find(def.id); l != layer_of_region.end()) region.layer = l->second;
    region.soup.name = def.name;
    region.soup.files = {file};
    std::vector<Vec3> corners;                // of every part's triangles, in order
    std::vector<std::uint32_t> corner_patch;  // per triangle
    for (long long s : def.signed_parts) {
      long long id = s < 0 ? -s : s;
      if (signs[id] == 3) {
        if (s > 0) region.dropped_parts.push_back(static_cast<int>(id));
        continue;
      }
      auto it = resolved.find(id);
      if (it == resolved.end())
        throw InputError(file + ":" + std::to_string(def.line) + ": REGION " + def.name + " lists TFACE " +
                         std::to_string(id) + ", which the model does not define");
      const Part& p = it->second;
      // Outward: '+' keeps the key triangle's orientation, '-' reverses it.
      const bool flip = (p.orientation * (s > 0 ? 1 : -1)) < 0;
      auto patch = static_cast<std::uint32_t>(region.soup.patch_names.size());
      region.soup.patch_names.push_back(parts.at(id).surface + ":" + std::to_string(id));
      region.soup.file_of_patch.push_back(0);
      for (const Tri& t : *p.tris) {
        for (int k : flip ? std::array<int, 3>{0, 2, 1} : std::array<int, 3>{0, 1, 2})
          corners.push_back(p.surface->points[t[k]]);
        corner_patch.push_back(patch);
      }
    }
    // One weld for the whole region: a weld per part re-hashed the region's points each time,
    // quadratic in the number of parts (a fuzzed region listing one part hundreds of times).
    if (!corners.empty()) {
      const std::size_t before = region.soup.triangles.size();
      weld_into(region.soup, corners);
      for (std::size_t t = before; t < region.soup.triangles.size(); ++t) region.soup.patch[t] = corner_patch[t - before];
    }
    if (region.soup.triangles.empty())
      throw InputError(file + ":" + std::to_string(def.line) + ": REGION " + def.name + " has no surface parts" +
                       (region.dropped_parts.empty() ? "" : " left after dropping the ones listed with both signs"));
    if (!region.dropped_parts.empty()) {
      std::string ids;
      for (int d : region.dropped_parts) ids += (ids.empty() ? "" : " ") + std::to_string(d);
      model.notes.push_back("region '" + def.name + "': dropped " + std::to_string(region.dropped_parts.size()) +
                            " internal part(s) listed with both signs (TFACE " + ids + ")");
    }
    model.regions.push_back(std::move(region));
  }
  if (universes) model.notes.push_back("region 'Universe' (the outside of the model) left out");
  if (model.regions.empty()) throw InputError(file + ": the model defines no REGION besides the Universe");
  return model;
}

GocadModel read_gocad_model(const std::string& path) {
  std::string bytes = surface_io::file_bytes(path);
  return parse_gocad_model(bytes, path);
}

}  // namespace hulk
