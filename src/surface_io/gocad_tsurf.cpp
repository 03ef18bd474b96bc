// GOCAD TSurf reader, written here rather than taken from CGAL: CGAL::IO::read_GOCAD (5.5)
// ignores VRTX ids (it numbers vertices by position), does not know ATOM/PATOM (so a triangle
// on an ATOM gets the wrong vertex), does not check TRGL indices and skips unknown or junk
// lines, all while returning success (measured in docs/INPUTS.md). A Model3d (.ml) is a
// sequence of TSurf objects too, so one parser serves both.
#include <cmath>
#include <unordered_map>

#include "gocad_text.hpp"
#include "hulk/common/error.hpp"
#include "hulk/surface_io/gocad.hpp"
#include "surface_io_internal.hpp"

namespace hulk::surface_io {

bool is_gocad_keyword(std::string_view tok) {
  if (tok.empty() || !(tok[0] >= 'A' && tok[0] <= 'Z')) return false;
  for (char c : tok)
    if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

std::vector<GocadObject> split_gocad_objects(std::string_view bytes, const std::string& name) {
  if (bytes.empty()) throw InputError(name + ": empty file");
  std::vector<GocadObject> objects;
  bool inside = false;
  int braces = 0;            // depth of HEADER { } / PROPERTY_CLASS_HEADER { } blocks
  bool coordinate_block = false;
  std::size_t line = 0, brace_line = 0;
  for_each_line(bytes, [&](std::string_view text) {
    ++line;
    auto fail = [&](const std::string& what) { throw InputError(name + ":" + std::to_string(line) + ": " + what); };
    for (char c : text)
      if (c == '\0' || (static_cast<unsigned char>(c) < 32 && !is_space(c)))
        fail("binary data in a GOCAD ASCII file");
    std::vector<std::string_view> tok = split_ws(text);
    if (tok.empty() || tok[0][0] == '#') return;
    if (braces > 0) {
      for (char c : text) braces += c == '{' ? 1 : c == '}' ? -1 : 0;
      if (braces < 0) braces = 0;
      if (tok[0].substr(0, 5) == "name:" && objects.back().name.empty()) {
        std::string_view v = text.substr(text.find(':') + 1);
        auto t = split_ws(v);
        if (!t.empty()) objects.back().name = std::string(t[0]);
      }
      return;
    }
    if (!inside) {
      if (tok[0] != "GOCAD" || tok.size() < 2)
        fail("expected a 'GOCAD <type>' header, found '" + std::string(tok[0].substr(0, 40)) + "'");
      inside = true;
      objects.push_back({std::string(tok[1]), "", line, {}});
      return;
    }
    if (coordinate_block) {
      if (tok[0] == "END_ORIGINAL_COORDINATE_SYSTEM") coordinate_block = false;
      return;
    }
    if (tok[0] == "GOCAD_ORIGINAL_COORDINATE_SYSTEM") {
      coordinate_block = true;
      return;
    }
    if (tok[0] == "END" && tok.size() == 1) {
      inside = false;
      return;
    }
    if (text.find('{') != std::string_view::npos) {
      brace_line = line;
      for (char c : text) braces += c == '{' ? 1 : c == '}' ? -1 : 0;
      if (braces < 0) braces = 0;
      return;
    }
    objects.back().records.push_back({line, std::move(tok)});
  });
  if (braces > 0) throw InputError(name + ":" + std::to_string(brace_line) + ": '{' block never closed");
  if (objects.empty()) throw InputError(name + ": no GOCAD object in the file");
  if (inside || coordinate_block)
    throw InputError(name + ":" + std::to_string(line) + ": file ends inside GOCAD " + objects.back().type +
                     " object from line " + std::to_string(objects.back().line) + " (no END: truncated?)");
  return objects;
}

TSurf parse_tsurf(const GocadObject& obj, const std::string& name) {
  TSurf ts;
  ts.name = obj.name;
  ts.line = obj.line;
  std::unordered_map<long long, std::uint32_t> index_of_id;
  struct PendingTri {
    std::size_t line;
    long long id[3];
  };
  std::vector<std::vector<PendingTri>> faces;
  for (const GocadRecord& r : obj.records) {
    auto fail = [&](const std::string& what) { throw InputError(name + ":" + std::to_string(r.line) + ": " + what); };
    const std::string_view key = r.tokens[0];
    auto id_at = [&](std::size_t k) {
      long long id = 0;
      if (k >= r.tokens.size() || !parse_int(r.tokens[k], id))
        fail(std::string(key) + ": expected an integer vertex id, found '" +
             (k < r.tokens.size() ? std::string(r.tokens[k].substr(0, 40)) : std::string("end of line")) + "'");
      return id;
    };
    auto define = [&](long long id, std::uint32_t index) {
      if (!index_of_id.emplace(id, index).second) fail(std::string(key) + ": vertex id " + std::to_string(id) + " defined twice");
    };
    if (key == "TFACE") {
      faces.emplace_back();
    } else if (key == "VRTX" || key == "PVRTX") {
      if (r.tokens.size() < 5 || (key == "VRTX" && r.tokens.size() != 5))
        fail(std::string(key) + " needs an id and x y z" + (key == "VRTX" ? " (and nothing else)" : ""));
      long long id = id_at(1);
      Vec3 p;
      for (int c = 0; c < 3; ++c) {
        if (!parse_double(r.tokens[2 + c], p[c])) fail("not a number: '" + std::string(r.tokens[2 + c].substr(0, 40)) + "'");
        if (!std::isfinite(p[c])) fail("vertex " + std::to_string(id) + " has a NaN or infinite coordinate");
      }
      define(id, static_cast<std::uint32_t>(ts.points.size()));
      ts.points.push_back(p);
    } else if (key == "ATOM" || key == "PATOM") {
      if (r.tokens.size() < 3 || (key == "ATOM" && r.tokens.size() != 3))
        fail(std::string(key) + " needs an id and the id of the vertex it repeats");
      long long id = id_at(1), ref = id_at(2);
      auto it = index_of_id.find(ref);
      if (it == index_of_id.end()) fail(std::string(key) + " " + std::to_string(id) + " repeats vertex " + std::to_string(ref) + ", which is not defined before it");
      define(id, it->second);
    } else if (key == "TRGL") {
      if (r.tokens.size() != 4) fail("TRGL needs exactly three vertex ids");
      if (faces.empty()) faces.emplace_back();  // a TSurf without TFACE: one implicit part
      faces.back().push_back({r.line, {id_at(1), id_at(2), id_at(3)}});
    } else if (!is_gocad_keyword(key)) {
      fail("not a GOCAD record: '" + std::string(key.substr(0, 40)) + "'");
    }
    // Other keywords (BSTONE, BORDER, PROPERTIES, GEOLOGICAL_FEATURE, ...) carry no geometry.
  }
  for (auto& face : faces) {
    std::vector<Tri> tris;
    tris.reserve(face.size());
    for (const PendingTri& t : face) {
      Tri tri;
      for (int k = 0; k < 3; ++k) {
        auto it = index_of_id.find(t.id[k]);
        if (it == index_of_id.end())
          throw InputError(name + ":" + std::to_string(t.line) + ": TRGL refers to vertex " + std::to_string(t.id[k]) +
                           ", which the TSurf does not define");
        tri[k] = it->second;
      }
      tris.push_back(tri);
    }
    ts.faces.push_back(std::move(tris));
  }
  return ts;
}

}  // namespace hulk::surface_io

namespace hulk {

std::vector<TSurf> parse_tsurfs(std::string_view bytes, const std::string& name) {
  std::vector<TSurf> out;
  for (const auto& obj : surface_io::split_gocad_objects(bytes, name)) {
    if (obj.type != "TSurf")
      throw InputError(name + ":" + std::to_string(obj.line) + ": GOCAD " + obj.type +
                       " object where a TSurf was expected" +
                       (obj.type == "Model3d" ? " (a whole model: give the .ml file as the model, not as a solid)" : ""));
    out.push_back(surface_io::parse_tsurf(obj, name));
  }
  return out;
}

}  // namespace hulk
