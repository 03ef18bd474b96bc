// Shared by the surface readers: text scanning helpers and the per-format parsers.
#pragma once
#include <charconv>
#include <string>
#include <string_view>
#include <vector>

#include "hulk/surface_io/surface_io.hpp"

namespace hulk::surface_io {

// 1-based line number of byte offset `pos`.
inline std::size_t line_of(std::string_view bytes, std::size_t pos) {
  std::size_t line = 1;
  for (std::size_t i = 0; i < pos && i < bytes.size(); ++i) line += bytes[i] == '\n';
  return line;
}

// Calls f(line) for every line (without its "\n" or "\r\n").
template <class F>
void for_each_line(std::string_view bytes, F&& f) {
  std::size_t b = 0;
  while (b < bytes.size()) {
    std::size_t e = bytes.find('\n', b);
    if (e == std::string_view::npos) e = bytes.size();
    std::string_view line = bytes.substr(b, e - b);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    f(line);
    b = e + 1;
  }
}

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

inline std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    std::size_t b = i;
    while (i < s.size() && !is_space(s[i])) ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

// The whole token as a double (from_chars: no locale, "nan"/"inf" parse and are checked by callers).
inline bool parse_double(std::string_view tok, double& out) {
  auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), out);
  return ec == std::errc() && end == tok.data() + tok.size();
}

template <class Int>
bool parse_int(std::string_view tok, Int& out) {
  if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
  auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), out);
  return ec == std::errc() && end == tok.data() + tok.size();
}

IndexedSurface read_off(std::string_view bytes, const std::string& name);
IndexedSurface read_obj(std::string_view bytes, const std::string& name);
IndexedSurface read_ply(std::string_view bytes, const std::string& name);

}  // namespace hulk::surface_io

namespace hulk::surface_io {

// The bytes of a regular file (FIFOs and devices are refused before opening them).
std::string file_bytes(const std::string& path);

}  // namespace hulk::surface_io
