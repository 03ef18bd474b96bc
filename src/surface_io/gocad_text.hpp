// GOCAD ASCII files as a list of objects ("GOCAD Type version" ... "END"), each a list of
// records (one line, split into tokens) with their line numbers; HEADER { } and other brace
// blocks, coordinate-system blocks and comments are consumed here.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "hulk/surface_io/gocad.hpp"

namespace hulk::surface_io {

struct GocadRecord {
  std::size_t line = 0;
  std::vector<std::string_view> tokens;  // views into the file bytes
};

struct GocadObject {
  std::string type;        // "TSurf", "Model3d", ...
  std::string name;        // HEADER name:, else empty
  std::size_t line = 0;    // line of the "GOCAD" header
  std::vector<GocadRecord> records;
};

// Splits the file. Throws InputError (file:line) on text before the first "GOCAD" header, an
// object without END, an unclosed brace block, binary bytes, or an empty file.
std::vector<GocadObject> split_gocad_objects(std::string_view bytes, const std::string& name);

// A record keyword: upper-case letters, digits and '_', starting with a letter.
bool is_gocad_keyword(std::string_view tok);

// The vertices and TFACE parts of one TSurf object (errors name file and line).
TSurf parse_tsurf(const GocadObject& obj, const std::string& name);

}  // namespace hulk::surface_io
