// OBJ and PLY through CGAL's readers, wrapped by the checks those readers leave out (measured in
// docs/INPUTS.md): indices out of range (PLY), NaN coordinates (binary PLY), faces that are not
// triangles, data after the counted elements (PLY), a header CGAL's parser mishandles (PLY), and,
// for OBJ, lines that CGAL skips or half-reads without failing. CGAL types stay in this file.
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/Simple_cartesian.h>

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "hulk/common/error.hpp"
#include "surface_io_internal.hpp"

namespace hulk::surface_io {
namespace {

using CgalPoint = CGAL::Simple_cartesian<double>::Point_3;
using Polygon = std::vector<std::size_t>;

struct CgalSoup {
  std::vector<CgalPoint> points;
  std::vector<Polygon> polygons;
};

// Where the stream stopped, as a line of `bytes` (1-based); 0 when the position is unknown.
std::size_t stop_line(std::istream& is, std::string_view bytes) {
  is.clear();
  auto pos = is.tellg();
  if (pos < 0) return 0;
  return line_of(bytes, static_cast<std::size_t>(pos));
}

std::string where(std::size_t line) { return line ? " (stopped near line " + std::to_string(line) + ")" : ""; }

// Nothing but white space may follow the elements the header counted.
void expect_no_trailing_data(std::istream& is, std::string_view bytes, const std::string& name,
                             const char* format, bool binary) {
  is.clear();
  auto pos = is.tellg();
  if (pos < 0) return;
  auto p = static_cast<std::size_t>(pos);
  std::size_t q = p;
  if (!binary)
    while (q < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[q]))) ++q;
  if (q < bytes.size())
    throw InputError(name + (binary ? "" : ":" + std::to_string(line_of(bytes, q))) + ": " + format +
                     " data continues after the elements its header counts (from byte offset " +
                     std::to_string(q) + "): the counts in the header are wrong");
}

// The checks every reader's output gets: finite points, triangles only, indices in range.
IndexedSurface checked(const CgalSoup& s, const std::string& name, const char* format,
                       const std::vector<std::size_t>* vertex_lines = nullptr,
                       const std::vector<std::size_t>* face_lines = nullptr) {
  auto at = [](const std::vector<std::size_t>* lines, std::size_t i, const char* what) {
    if (lines && i < lines->size()) return ":" + std::to_string((*lines)[i]) + ": " + what + " " + std::to_string(i);
    return std::string(": ") + what + " " + std::to_string(i) + " (0-based)";
  };
  IndexedSurface out;
  out.points.reserve(s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const CgalPoint& p = s.points[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw InputError(name + at(vertex_lines, i, "vertex") + " has a NaN or infinite coordinate");
    out.points.push_back({p.x(), p.y(), p.z()});
  }
  out.triangles.reserve(s.polygons.size());
  for (std::size_t f = 0; f < s.polygons.size(); ++f) {
    const Polygon& poly = s.polygons[f];
    if (poly.size() != 3)
      throw InputError(name + at(face_lines, f, "face") + " has " + std::to_string(poly.size()) +
                       " vertices; only triangles are accepted (triangulate the " + format + " file first)");
    Tri t;
    for (int k = 0; k < 3; ++k) {
      if (poly[k] >= out.points.size())
        throw InputError(name + at(face_lines, f, "face") + " refers to vertex " + std::to_string(poly[k]) +
                         " (0-based) but the file has " + std::to_string(out.points.size()) + " vertices");
      t[k] = static_cast<std::uint32_t>(poly[k]);
    }
    out.triangles.push_back(t);
  }
  if (out.triangles.empty()) throw InputError(name + ": " + format + " file holds zero triangles");
  return out;
}

// OBJ: CGAL skips unknown lines and reads "f 1 2 x" as the face (1, 2), so every record is
// checked here first, with its line, and CGAL's counts must then agree with ours.
struct ObjLines {
  std::vector<std::size_t> vertex_lines, face_lines;
};

bool obj_index(std::string_view tok) {
  // v, v/vt, v//vn, v/vt/vn with v a non-zero integer (negative = relative).
  std::size_t slash = tok.find('/');
  std::string_view v = tok.substr(0, slash);
  long long i = 0;
  auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), i);
  if (ec != std::errc() || end != v.data() + v.size() || i == 0) return false;
  if (slash == std::string_view::npos) return true;
  for (char c : tok.substr(slash))
    if (c != '/' && c != '-' && !std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

ObjLines scan_obj(std::string_view bytes, const std::string& name) {
  ObjLines out;
  std::size_t line = 0;
  for_each_line(bytes, [&](std::string_view text) {
    ++line;
    std::vector<std::string_view> tok = split_ws(text);
    if (tok.empty() || tok[0][0] == '#') return;
    auto fail = [&](const std::string& what) { throw InputError(name + ":" + std::to_string(line) + ": " + what); };
    const std::string_view key = tok[0];
    if (key == "v") {
      if (tok.size() != 4 && tok.size() != 5 && tok.size() != 7)
        fail("a vertex needs x y z (and optionally w, or r g b): found " + std::to_string(tok.size() - 1) + " values");
      for (std::size_t k = 1; k < tok.size(); ++k) {
        double d = 0;
        if (!parse_double(tok[k], d)) fail("not a number: '" + std::string(tok[k]) + "'");
        if (!std::isfinite(d)) fail("vertex has a NaN or infinite coordinate");
      }
      out.vertex_lines.push_back(line);
    } else if (key == "f") {
      if (tok.size() < 4) fail("a face needs at least 3 vertices, found " + std::to_string(tok.size() - 1));
      for (std::size_t k = 1; k < tok.size(); ++k)
        if (!obj_index(tok[k])) fail("not a vertex reference: '" + std::string(tok[k]) + "'");
      out.face_lines.push_back(line);
    } else if (key != "vt" && key != "vn" && key != "vp" && key != "o" && key != "g" && key != "s" &&
               key != "usemtl" && key != "mtllib" && key != "l" && key != "p") {
      fail("not an OBJ record: '" + std::string(key.substr(0, 40)) + "'");
    }
  });
  return out;
}

// CGAL's PLY reader indexes the last element for a property that comes before any element,
// reserves what counts claim, and casts the vertex coordinates (and halfedge fields) to the
// types it expects without checking them: the header is checked line by line first.
void check_ply_header(std::string_view bytes, const std::string& name) {
  auto fail = [&](std::size_t line, const std::string& what) {
    throw InputError(name + ":" + std::to_string(line) + ": not a valid PLY header: " + what);
  };
  static const char* const kTypes[] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double",
                                       "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  auto known = [](std::string_view t) {
    for (const char* k : kTypes)
      if (t == k) return true;
    return false;
  };
  std::size_t line = 0, b = 0;
  bool format = false, element = false, vertex = false;
  while (true) {
    if (b >= bytes.size()) fail(line, "no end_header line");
    std::size_t e = bytes.find('\n', b);
    if (e == std::string_view::npos) e = bytes.size();
    std::string_view text = bytes.substr(b, e - b);
    b = e + 1;
    ++line;
    const std::vector<std::string_view> tok = split_ws(text);
    if (line == 1) {
      if (tok.size() != 1 || tok[0] != "ply") fail(line, "the first line must be 'ply'");
      continue;
    }
    if (tok.empty()) fail(line, "empty header line");
    const std::string_view key = tok[0];
    if (key == "end_header") break;
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      if (format || element) fail(line, "'format' must come once, before the elements");
      if (tok.size() != 3 || (tok[1] != "ascii" && tok[1] != "binary_little_endian" && tok[1] != "binary_big_endian"))
        fail(line, "expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      format = true;
    } else if (key == "element") {
      std::size_t count = 0;
      if (!format) fail(line, "'element' before 'format'");
      if (tok.size() != 3 || !parse_int(tok[2], count)) fail(line, "expected 'element NAME COUNT'");
      if (count > bytes.size())
        fail(line, "element '" + std::string(tok[1].substr(0, 40)) + "' counts " + std::string(tok[2]) +
                       " items but the file has only " + std::to_string(bytes.size()) + " bytes");
      if (tok[1] == "halfedge") fail(line, "element 'halfedge' is not read (a surface is vertices and faces)");
      element = true;
      vertex = tok[1] == "vertex" || tok[1] == "vertices";
    } else if (key == "property") {
      if (!element) fail(line, "'property' before any 'element'");
      const bool list = tok.size() == 5 && tok[1] == "list";
      if (list ? !known(tok[2]) || !known(tok[3]) : tok.size() != 3 || !known(tok[1]))
        fail(line, "expected 'property TYPE NAME' or 'property list COUNT_TYPE ITEM_TYPE NAME' with a PLY type");
      // CGAL sizes a list by its count before reading it: 32-bit counts let a few bytes claim gigabytes.
      // A signed count of -1 becomes a size of 2^64 - 1.
      if (list && tok[2] != "uchar" && tok[2] != "uint8" && tok[2] != "ushort" && tok[2] != "uint16")
        fail(line, "list counts must be unsigned 8- or 16-bit (e.g. 'property list uchar int vertex_indices'), found '" +
                       std::string(tok[2]) + "'");
      const std::string_view prop = tok.back();
      if (vertex && (prop == "x" || prop == "y" || prop == "z") &&
          (list || (tok[1] != "float" && tok[1] != "float32" && tok[1] != "double" && tok[1] != "float64")))
        fail(line, "vertex coordinate '" + std::string(prop) + "' must be float or double");
    } else {
      fail(line, "unknown header keyword '" + std::string(key.substr(0, 40)) + "'");
    }
  }
  if (!format) fail(line, "no 'format' line");
}

}  // namespace

IndexedSurface read_obj(std::string_view bytes, const std::string& name) {
  ObjLines lines = scan_obj(bytes, name);
  std::istringstream is{std::string(bytes)};
  CgalSoup s;
  if (!CGAL::IO::read_OBJ(is, s.points, s.polygons))
    throw InputError(name + ": not a valid OBJ file: CGAL's OBJ reader failed after " + std::to_string(s.points.size()) +
                     " vertices and " + std::to_string(s.polygons.size()) + " faces" + where(stop_line(is, bytes)) +
                     " (a face refers to a vertex that does not exist?)");
  if (s.points.size() != lines.vertex_lines.size() || s.polygons.size() != lines.face_lines.size())
    throw InputError(name + ": OBJ file has " + std::to_string(lines.vertex_lines.size()) + " vertex and " +
                     std::to_string(lines.face_lines.size()) + " face lines but CGAL's reader returned " +
                     std::to_string(s.points.size()) + " vertices and " + std::to_string(s.polygons.size()) +
                     " faces; refusing an ambiguous file");
  return checked(s, name, "OBJ", &lines.vertex_lines, &lines.face_lines);
}

IndexedSurface read_ply(std::string_view bytes, const std::string& name) {
  check_ply_header(bytes, name);
  std::istringstream is{std::string(bytes), std::ios::in | std::ios::binary};
  CgalSoup s;
  bool ok = false;
  try {
    ok = CGAL::IO::read_PLY(is, s.points, s.polygons);
  } catch (const std::length_error&) {  // a list count no vector can hold
    ok = false;
  }
  if (!ok)
    throw InputError(name + ": not a valid PLY file: CGAL's PLY reader failed after " + std::to_string(s.points.size()) +
                     " vertices and " + std::to_string(s.polygons.size()) + " faces" +
                     " (bad header, truncated data, counts larger than the data, or a non-numeric value)");
  const bool binary = bytes.find("format binary") != std::string_view::npos &&
                      bytes.find("format binary") < bytes.find("end_header");
  expect_no_trailing_data(is, bytes, name, "PLY", binary);
  return checked(s, name, "PLY");
}

}  // namespace hulk::surface_io
