// ASCII OFF, read by our own line scanner: CGAL's OFF scanner converts face indices read as
// doubles to size_t unchecked (undefined for a negative or huge index; found by fuzz_off), so a
// hostile file cannot be handed to it safely. The grammar is small: a header ([ST][C][N]OFF), the
// counts, one vertex per line, one face per line ("3 i j k" and optional colour values).
#include <cmath>

#include "hulk/common/error.hpp"
#include "surface_io_internal.hpp"

namespace hulk::surface_io {
namespace {

struct Line {
  std::size_t number;
  std::vector<std::string_view> tokens;
};

// Non-empty lines with comments ('#' to the end of the line) removed.
std::vector<Line> off_lines(std::string_view bytes) {
  std::vector<Line> out;
  std::size_t number = 0;
  for_each_line(bytes, [&](std::string_view text) {
    ++number;
    const std::size_t hash = text.find('#');
    if (hash != std::string_view::npos) text = text.substr(0, hash);
    std::vector<std::string_view> tok = split_ws(text);
    if (!tok.empty()) out.push_back({number, std::move(tok)});
  });
  return out;
}

// OFF, COFF, NOFF, CNOFF, STOFF...: per-vertex extras after x y z are allowed and ignored. 4OFF
// (homogeneous), nOFF (any dimension) and binary OFF are not read.
bool off_keyword(std::string_view k) {
  if (k.size() < 3 || k.substr(k.size() - 3) != "OFF") return false;
  std::string_view prefix = k.substr(0, k.size() - 3);
  if (prefix.substr(0, 2) == "ST") prefix.remove_prefix(2);
  if (!prefix.empty() && prefix[0] == 'C') prefix.remove_prefix(1);
  if (!prefix.empty() && prefix[0] == 'N') prefix.remove_prefix(1);
  return prefix.empty();
}

}  // namespace

IndexedSurface read_off(std::string_view bytes, const std::string& name) {
  const std::vector<Line> lines = off_lines(bytes);
  auto fail = [&](std::size_t line, const std::string& what) -> void {
    throw InputError(name + (line ? ":" + std::to_string(line) : "") + ": not a valid OFF file: " + what);
  };
  if (lines.empty()) fail(0, "no header (the file holds only white space and comments)");
  const Line& head = lines[0];
  if (!off_keyword(head.tokens[0]))
    fail(head.number, "the first word must be OFF (or COFF, NOFF, STOFF...), found '" +
                          std::string(head.tokens[0].substr(0, 40)) + "'");
  // The counts may follow the keyword on its line or stand on the next one.
  std::vector<std::string_view> counts(head.tokens.begin() + 1, head.tokens.end());
  std::size_t next = 1, counts_line = head.number;
  if (counts.size() == 1 && counts[0] == "BINARY") fail(head.number, "binary OFF is not supported; write ASCII OFF");
  if (counts.empty()) {
    if (lines.size() < 2) fail(head.number, "the header has no vertex and face counts");
    counts = lines[1].tokens;
    counts_line = lines[1].number;
    next = 2;
  }
  std::size_t nv = 0, nf = 0, ne = 0;
  if (counts.size() < 2 || counts.size() > 3 || !parse_int(counts[0], nv) || !parse_int(counts[1], nf) ||
      (counts.size() == 3 && !parse_int(counts[2], ne)))
    fail(counts_line, "expected the counts 'vertices faces edges' (non-negative integers)");
  // Every vertex and face takes a line of its own: larger counts cannot be in this file.
  if (nv > lines.size() || nf > lines.size())
    fail(counts_line, "the header counts " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                          " faces but the file has only " + std::to_string(lines.size()) + " lines");

  IndexedSurface out;
  out.points.reserve(nv);
  out.triangles.reserve(nf);
  const std::size_t have = lines.size() - next;
  if (have < nv + nf)
    fail(0, "the file ends after " + std::to_string(std::min(have, nv)) + " vertices and " +
                std::to_string(have > nv ? have - nv : 0) + " faces; its header counts " + std::to_string(nv) +
                " vertices and " + std::to_string(nf) + " faces (truncated, or counts larger than the data)");
  for (std::size_t i = 0; i < nv; ++i) {
    const Line& l = lines[next + i];
    double c[3] = {0, 0, 0};
    if (l.tokens.size() < 3) fail(l.number, "vertex " + std::to_string(i) + " needs x y z");
    for (std::size_t k = 0; k < l.tokens.size(); ++k) {
      double d = 0;
      if (!parse_double(l.tokens[k], d))
        fail(l.number, "vertex " + std::to_string(i) + ": not a number: '" + std::string(l.tokens[k].substr(0, 40)) + "'");
      if (k < 3 && !std::isfinite(d)) fail(l.number, "vertex " + std::to_string(i) + " has a NaN or infinite coordinate");
      if (k < 3) c[k] = d;
    }
    out.points.push_back({c[0], c[1], c[2]});
  }
  for (std::size_t f = 0; f < nf; ++f) {
    const Line& l = lines[next + nv + f];
    std::size_t k = 0;
    if (!parse_int(l.tokens[0], k) || k == 0)
      fail(l.number, "face " + std::to_string(f) + ": the vertex count must be a positive integer, found '" +
                         std::string(l.tokens[0].substr(0, 40)) + "'");
    if (k != 3)
      throw InputError(name + ":" + std::to_string(l.number) + ": face " + std::to_string(f) + " has " +
                       std::to_string(k) + " vertices; only triangles are accepted (triangulate the OFF file first)");
    if (l.tokens.size() < 4 || l.tokens.size() > 8)
      fail(l.number, "face " + std::to_string(f) + " needs 3 vertex indices (and at most 4 colour values)");
    Tri t;
    for (int j = 0; j < 3; ++j) {
      std::size_t v = 0;
      if (!parse_int(l.tokens[1 + j], v))
        fail(l.number, "face " + std::to_string(f) + ": not a vertex index: '" +
                           std::string(l.tokens[1 + j].substr(0, 40)) + "'");
      if (v >= nv)
        throw InputError(name + ":" + std::to_string(l.number) + ": OFF face " + std::to_string(f) + " refers to vertex " +
                         std::to_string(v) + " (0-based) but the file has " + std::to_string(nv) + " vertices");
      t[j] = static_cast<std::uint32_t>(v);
    }
    for (std::size_t j = 4; j < l.tokens.size(); ++j) {
      double d = 0;
      if (!parse_double(l.tokens[j], d))
        fail(l.number, "face " + std::to_string(f) + ": not a colour value: '" + std::string(l.tokens[j].substr(0, 40)) + "'");
    }
    out.triangles.push_back(t);
  }
  if (next + nv + nf < lines.size())
    throw InputError(name + ":" + std::to_string(lines[next + nv + nf].number) +
                     ": OFF data continues after the elements its header counts: the counts in the header are wrong");
  if (out.triangles.empty()) throw InputError(name + ": OFF file holds zero triangles");
  return out;
}

}  // namespace hulk::surface_io
