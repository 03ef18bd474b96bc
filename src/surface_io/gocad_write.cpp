// GOCAD TSurf and Model3d writers (test data: hulk-gen writes its models in these formats too).
// Coordinates in shortest round-trip form, so reading back gives the same doubles.
#include <charconv>

#include "hulk/io/writer.hpp"
#include "hulk/surface_io/gocad.hpp"

namespace hulk {
namespace {

// Streams a TSurf in blocks (models reach millions of triangles).
class TSurfText {
 public:
  explicit TSurfText(io::AtomicFile& f) : f_(f) {}
  void put(std::string_view s) {
    buf_ += s;
    if (buf_.size() > (1u << 20)) flush();
  }
  void number(double v) {
    char b[32];
    auto [end, ec] = std::to_chars(b, b + sizeof b, v);
    buf_.append(b, end);
  }
  void integer(std::size_t v) { buf_ += std::to_string(v); }
  void surface(const std::string& name, const TriangleSoup& soup) {
    put("GOCAD TSurf 1\nHEADER {\nname:" + name + "\n}\nTFACE\n");
    for (std::size_t i = 0; i < soup.points.size(); ++i) {
      put("VRTX ");
      integer(i + 1);
      for (int c = 0; c < 3; ++c) {
        put(" ");
        number(soup.points[i][c]);
      }
      put("\n");
    }
    for (const Tri& t : soup.triangles) {
      put("TRGL ");
      integer(t[0] + 1);
      put(" ");
      integer(t[1] + 1);
      put(" ");
      integer(t[2] + 1);
      put("\n");
    }
    put("END\n");
  }
  void flush() {
    f_.write(buf_);
    buf_.clear();
  }

 private:
  io::AtomicFile& f_;
  std::string buf_;
};

}  // namespace

void write_tsurf(const std::string& path, const TriangleSoup& soup) {
  io::AtomicFile f(path);
  TSurfText out(f);
  out.surface(soup.name.empty() ? "surface" : soup.name, soup);
  out.flush();
  f.commit();
}

void write_gocad_model(const std::string& path, const std::string& model_name, const std::vector<GocadSolid>& solids) {
  io::AtomicFile f(path);
  TSurfText out(f);
  struct Entry {
    std::string region, surface;
    const TriangleSoup* soup;
  };
  std::vector<Entry> entries;
  for (const auto& s : solids)
    for (std::size_t p = 0; p < s.parts.size(); ++p) {
      std::string region = s.parts.size() == 1 ? s.name : s.name + "_" + std::to_string(p + 1);
      entries.push_back({region, region + "_boundary", s.parts[p]});
    }
  out.put("GOCAD Model3d 1\nHEADER {\nname:" + model_name + "\n}\n");
  for (const auto& e : entries) out.put("TSURF " + e.surface + "\n");
  // TFACE ids 1..n, one per part; its key vertices are the part's first triangle, whose normal
  // points out of the region, so each region lists its part with '+' and the Universe with '-'.
  for (std::size_t i = 0; i < entries.size(); ++i) {
    out.put("TFACE " + std::to_string(i + 1) + " boundary " + entries[i].surface + "\n");
    const TriangleSoup& soup = *entries[i].soup;
    for (int k = 0; k < 3; ++k) {
      Vec3 p = soup.points[soup.triangles.at(0)[k]];
      for (int c = 0; c < 3; ++c) {
        out.put(c ? " " : "  ");
        out.number(p[c]);
      }
      out.put("\n");
    }
  }
  const std::size_t n = entries.size();
  out.put("REGION " + std::to_string(n + 1) + " Universe\n ");
  for (std::size_t i = 0; i < n; ++i) out.put(" -" + std::to_string(i + 1));
  out.put(" 0\n");
  for (std::size_t i = 0; i < n; ++i)
    out.put("REGION " + std::to_string(n + 2 + i) + " " + entries[i].region + "\n  +" + std::to_string(i + 1) + " 0\n");
  std::size_t r = 0;
  for (const auto& s : solids) {
    out.put("LAYER " + s.name + "\n ");
    for (std::size_t p = 0; p < s.parts.size(); ++p) out.put(" " + std::to_string(n + 2 + r++));
    out.put(" 0\n");
  }
  out.put("END\n");
  for (const auto& e : entries) out.surface(e.surface, *e.soup);
  out.flush();
  f.commit();
}

}  // namespace hulk
