// OFF, OBJ and PLY through CGAL's readers, wrapped by the checks those readers leave out
// (measured in docs/INPUTS.md): indices out of range (PLY), NaN coordinates (binary PLY), faces
// that are not triangles, data after the counted elements (OFF, PLY), and, for OBJ, lines that
// CGAL skips or half-reads without failing. CGAL types stay in this file.
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/Simple_cartesian.h>

#include <charconv>
#include <cmath>
#include <sstream>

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

}  // namespace

IndexedSurface read_off(std::string_view bytes, const std::string& name) {
  std::istringstream is{std::string(bytes)};
  CgalSoup s;
  if (!CGAL::IO::read_OFF(is, s.points, s.polygons))
    throw InputError(name + ": not a valid OFF file: CGAL's OFF reader failed after " + std::to_string(s.points.size()) +
                     " vertices and " + std::to_string(s.polygons.size()) + " faces" + where(stop_line(is, bytes)) +
                     " (truncated, a count larger than the data, a non-numeric or NaN value, or a bad index)");
  expect_no_trailing_data(is, bytes, name, "OFF", false);
  return checked(s, name, "OFF");
}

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
  std::istringstream is{std::string(bytes), std::ios::in | std::ios::binary};
  CgalSoup s;
  if (!CGAL::IO::read_PLY(is, s.points, s.polygons))
    throw InputError(name + ": not a valid PLY file: CGAL's PLY reader failed after " + std::to_string(s.points.size()) +
                     " vertices and " + std::to_string(s.polygons.size()) + " faces" +
                     " (bad header, truncated data, counts larger than the data, or a non-numeric value)");
  const bool binary = bytes.find("format binary") != std::string_view::npos &&
                      bytes.find("format binary") < bytes.find("end_header");
  expect_no_trailing_data(is, bytes, name, "PLY", binary);
  return checked(s, name, "PLY");
}

}  // namespace hulk::surface_io
