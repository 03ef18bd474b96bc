#include "hulk/io/read_points.hpp"

#include <charconv>
#include <cmath>

#include "hulk/common/error.hpp"

namespace hulk::io {

namespace {
bool separator(char c) { return c == ' ' || c == ',' || c == ';' || c == '\t' || c == '\r'; }
}  // namespace

std::vector<Vec3> parse_points(std::string_view text, const std::string& name) {
  std::vector<Vec3> pts;
  std::size_t lineno = 0, pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    const char* p = text.data() + pos;
    const char* end = text.data() + eol;
    pos = eol + 1;
    ++lineno;
    while (p < end && separator(*p)) ++p;
    if (p == end || *p == '#') continue;
    double v[3];
    bool ok = true;
    for (int k = 0; k < 3 && ok; ++k) {
      while (p < end && separator(*p)) ++p;
      auto [q, ec] = std::from_chars(p, end, v[k]);
      ok = ec == std::errc() && (q == end || separator(*q)) && std::isfinite(v[k]);
      p = q;
    }
    if (!ok) {
      if (pts.empty() && lineno == 1) continue;  // a header line such as "x,y,z"
      throw InputError(name + ":" + std::to_string(lineno) + ": expected three finite numbers x,y,z");
    }
    while (p < end && separator(*p)) ++p;
    if (p != end) throw InputError(name + ":" + std::to_string(lineno) + ": more than three values");
    pts.push_back({v[0], v[1], v[2]});
  }
  return pts;
}

}  // namespace hulk::io
