// Generator plumbing shared by all model kinds: shells from grid pairs, exact volumes, lattice
// checks, triangle counts, and writing a model (STL per part + model.json).
#include <gmp.h>
#include <mpfr.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "generate_detail.hpp"
#include "hulk/common/atomic_file.hpp"
#include "hulk/common/error.hpp"

namespace hulk {
namespace gen {

TriangleSoup make_shell(const std::string& name, const Grid& bot, const Grid& top, Diagonal diag,
                        Pinch pinch) {
  if (bot.nc != top.nc || bot.nr != top.nr || bot.nc < 2 || bot.nr < 2)
    throw std::logic_error("make_shell: grids differ in shape");
  const int nc = bot.nc, nr = bot.nr;
  const auto np = static_cast<std::uint32_t>(bot.pts.size());
  TriangleSoup soup;
  soup.name = name;
  soup.points.reserve(2 * std::size_t(np));
  soup.points.insert(soup.points.end(), bot.pts.begin(), bot.pts.end());
  soup.points.insert(soup.points.end(), top.pts.begin(), top.pts.end());
  auto& tris = soup.triangles;
  tris.reserve(shell_triangles(nc, nr));
  auto B = [&](int i, int j) { return std::uint32_t(j) * nc + i; };
  const int pinched = pinch == Pinch::First ? 0 : pinch == Pinch::Last ? nc - 1 : -1;
  auto T = [&](int i, int j) { return i == pinched ? B(i, j) : np + std::uint32_t(j) * nc + i; };
  // Union jack: quads in the (+,+) and (-,-) quadrants split towards those corners, the others
  // along the anti-diagonal, so no triangle straddles the grid's two diagonals.
  auto main_diag = [&](int i, int j) {
    if (diag == Diagonal::Main) return true;
    int ci = 2 * i + 1 - (nc - 1), cj = 2 * j + 1 - (nr - 1);
    return (ci > 0) == (cj > 0);
  };
  auto cap = [&](auto V, bool up) {
    for (int j = 0; j + 1 < nr; ++j)
      for (int i = 0; i + 1 < nc; ++i) {
        std::uint32_t a = V(i, j), b = V(i + 1, j), c = V(i + 1, j + 1), d = V(i, j + 1);
        Tri t1, t2;
        if (main_diag(i, j)) {
          t1 = {a, b, c};
          t2 = {a, c, d};
        } else {
          t1 = {a, b, d};
          t2 = {b, c, d};
        }
        if (!up) {
          std::swap(t1[1], t1[2]);
          std::swap(t2[1], t2[2]);
        }
        tris.push_back(t1);
        tris.push_back(t2);
      }
  };
  cap(B, false);
  cap(T, true);
  // A ladder between the bottom and top chains of one boundary side; counter-clockwise in
  // (along, up) unless flipped.
  // On a pinched column b(k) == t(k): the quad's triangle with that repeated vertex is dropped.
  auto ladder = [&](auto b, auto t, int n, bool flip) {
    for (int k = 0; k + 1 < n; ++k) {
      Tri t1{b(k), b(k + 1), t(k + 1)}, t2{b(k), t(k + 1), t(k)};
      if (flip) {
        std::swap(t1[1], t1[2]);
        std::swap(t2[1], t2[2]);
      }
      if (b(k + 1) != t(k + 1)) tris.push_back(t1);
      if (b(k) != t(k)) tris.push_back(t2);
    }
  };
  ladder([&](int k) { return B(k, 0); }, [&](int k) { return T(k, 0); }, nc, false);
  ladder([&](int k) { return B(k, nr - 1); }, [&](int k) { return T(k, nr - 1); }, nc, true);
  if (pinch != Pinch::First) ladder([&](int k) { return B(0, k); }, [&](int k) { return T(0, k); }, nr, true);
  if (pinch != Pinch::Last)
    ladder([&](int k) { return B(nc - 1, k); }, [&](int k) { return T(nc - 1, k); }, nr, false);
  if (pinched >= 0) {  // drop the top points of the pinched column: no triangle uses them
    std::vector<std::uint32_t> index(soup.points.size(), 0);
    std::vector<Vec3> kept;
    kept.reserve(soup.points.size() - nr);
    for (std::uint32_t v = 0; v < soup.points.size(); ++v) {
      bool unused = v >= np && (v - np) % std::uint32_t(nc) == std::uint32_t(pinched);
      if (!unused) {
        index[v] = static_cast<std::uint32_t>(kept.size());
        kept.push_back(soup.points[v]);
      }
    }
    for (Tri& t : tris)
      for (auto& v : t) v = index[v];
    soup.points = std::move(kept);
  }
  soup.patch_names = {name};
  soup.file_of_patch = {0};
  soup.files = {name + ".stl"};
  soup.patch.assign(tris.size(), 0);
  return soup;
}

void check_plan_grid(const Grid& g, Diagonal diag, const char* what) {
  auto orient = [](const Vec3& a, const Vec3& b, const Vec3& c) {
    // Lattice differences times lattice differences: exact in double (< 2^47 units^2).
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  };
  for (int j = 0; j + 1 < g.nr; ++j)
    for (int i = 0; i + 1 < g.nc; ++i) {
      const Vec3 &a = g.at(i, j), &b = g.at(i + 1, j), &c = g.at(i + 1, j + 1), &d = g.at(i, j + 1);
      int ci = 2 * i + 1 - (g.nc - 1), cj = 2 * j + 1 - (g.nr - 1);
      bool main = diag == Diagonal::Main || (ci > 0) == (cj > 0);
      bool ok = main ? orient(a, b, c) > 0 && orient(a, c, d) > 0
                     : orient(a, b, d) > 0 && orient(b, c, d) > 0;
      if (!ok) throw std::logic_error(std::string("generator: folded plan grid in ") + what);
    }
}

void check_stacked(const Grid& lower, const Grid& upper, const char* what) {
  for (std::size_t k = 0; k < lower.pts.size(); ++k)
    if (!(upper.pts[k].z > lower.pts[k].z))
      throw std::logic_error(std::string("generator: surfaces touch in ") + what);
}

__int128 six_volume_units(const TriangleSoup& soup, const Lattice& lat) {
  // Lattice coordinates relative to the origin (a closed surface's volume does not depend on
  // it): |units| < 2^24, so each 2x2 minor fits in 64 bits and the triple product in 128.
  const double unit[3] = {lat.ux, lat.uy, lat.uz};
  std::vector<std::array<std::int32_t, 3>> p(soup.points.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int c = 0; c < 3; ++c)
      p[i][c] = static_cast<std::int32_t>(std::lround((soup.points[i][c] - lat.origin[c]) * unit[c]));
  __int128 sum = 0;
  for (const Tri& t : soup.triangles) {
    const auto& ai = p[t[0]];
    const auto& bi = p[t[1]];
    const auto& ci = p[t[2]];
    const std::int64_t a[3] = {ai[0], ai[1], ai[2]}, b[3] = {bi[0], bi[1], bi[2]}, c[3] = {ci[0], ci[1], ci[2]};
    // Each 2x2 minor fits in 64 bits, the triple product in 128.
    std::int64_t m0 = b[1] * c[2] - b[2] * c[1];
    std::int64_t m1 = b[2] * c[0] - b[0] * c[2];
    std::int64_t m2 = b[0] * c[1] - b[1] * c[0];
    sum += __int128(a[0]) * m0 + __int128(a[1]) * m1 + __int128(a[2]) * m2;
  }
  return sum;
}

double volume_from_six_units(__int128 six, const Lattice& lat) {
  bool neg = six < 0;
  unsigned __int128 mag = neg ? -static_cast<unsigned __int128>(six) : static_cast<unsigned __int128>(six);
  std::uint64_t words[2] = {std::uint64_t(mag), std::uint64_t(mag >> 64)};
  mpz_t z;
  mpz_init(z);
  mpz_import(z, 2, -1, sizeof(std::uint64_t), 0, 0, words);
  if (neg) mpz_neg(z, z);
  mpfr_t exact, r;
  mpfr_init2(exact, 160);
  mpfr_init2(r, 53);
  mpfr_set_z(exact, z, MPFR_RNDN);      // exact: 128 bits fit in 160
  mpfr_div_ui(r, exact, 6, MPFR_RNDN);  // one correctly rounded operation
  long shift = std::lround(std::log2(lat.ux) + std::log2(lat.uy) + std::log2(lat.uz));
  mpfr_mul_2si(r, r, -shift, MPFR_RNDN);  // exact: lattice units^3 -> m^3
  double v = mpfr_get_d(r, MPFR_RNDN);
  mpfr_clear(exact);
  mpfr_clear(r);
  mpz_clear(z);
  return v;
}

void check_lattice_soup(const TriangleSoup& soup, const Lattice& lat) {
  const double unit[3] = {lat.ux, lat.uy, lat.uz};
  for (const Vec3& p : soup.points)
    for (int c = 0; c < 3; ++c) {
      double v = p[c];
      double scaled = (v - lat.origin[c]) * unit[c];
      if (!(std::abs(v - lat.origin[c]) < lat.limit) || scaled != std::nearbyint(scaled) ||
          static_cast<double>(static_cast<float>(v)) != v)
        throw std::logic_error("generator: point off the float lattice in " + soup.name);
    }
  for (const Tri& t : soup.triangles) {
    Vec3 n = cross(soup.points[t[1]] - soup.points[t[0]], soup.points[t[2]] - soup.points[t[0]]);
    if (n.x == 0 && n.y == 0 && n.z == 0)
      throw std::logic_error("generator: degenerate triangle in " + soup.name);
  }
}

void finish_solid(GeneratedSolid& solid, const Lattice& lattice) {
  __int128 total = 0;
  solid.part_volumes.clear();
  for (const auto& part : solid.parts) {
    check_lattice_soup(part.soup, lattice);
    __int128 six = six_volume_units(part.soup, lattice);
    if (six <= 0) throw std::logic_error("generator: part not outward oriented: " + part.file);
    solid.part_volumes.push_back(volume_from_six_units(six, lattice));
    total += six;
  }
  solid.volume = volume_from_six_units(total, lattice);
}

}  // namespace gen

std::size_t GeneratedModel::triangle_count() const {
  std::size_t n = 0;
  for (const auto& s : solids)
    for (const auto& p : s.parts) n += p.soup.size();
  return n;
}

GeneratedModel make_model(const std::string& kind, int layers, int resolution) {
  if (is_geology_kind(kind)) return make_geology(kind, layers, resolution);
  if (layers == 0) layers = 5;
  if (kind == "dike") return make_dike(resolution);
  if (kind == "basin") return make_basin(layers, resolution);
  if (kind == "faulted") return make_faulted(layers, resolution);
  throw InputError("unknown model kind '" + kind + "' (" + kModelKinds + ")");
}

namespace gen {
void check_arguments(int layers, int resolution) {
  if (resolution < 4 || resolution > 20000)
    throw InputError("resolution " + std::to_string(resolution) + " out of range 4..20000");
  if (layers < 1 || layers > 40)
    throw InputError("layers " + std::to_string(layers) + " out of range 1..40");
}
}  // namespace gen

std::size_t generated_triangle_count(const std::string& kind, int layers, int resolution) {
  if (is_geology_kind(kind)) return gen::geology_triangles(kind, layers, resolution);
  if (layers == 0) layers = 5;
  gen::check_arguments(layers, resolution);
  if (kind == "dike") return gen::dike_triangles(resolution);
  if (kind == "basin") return gen::layered_triangles(false, layers, resolution);
  if (kind == "faulted") return gen::layered_triangles(true, layers, resolution);
  throw InputError("unknown model kind '" + kind + "' (" + kModelKinds + ")");
}

int resolution_for_triangles(const std::string& kind, int layers, std::size_t target) {
  // Counts grow monotonically with the resolution: bisect on the valid range.
  int lo = 4, hi = 20000;
  while (hi - lo > 1) {
    int mid = lo + (hi - lo) / 2;
    (generated_triangle_count(kind, layers, mid) < target ? lo : hi) = mid;
  }
  auto dist = [&](int r) {
    auto n = generated_triangle_count(kind, layers, r);
    return n > target ? n - target : target - n;
  };
  return dist(lo) <= dist(hi) ? lo : hi;
}

namespace gen {
std::string write_manifest(const GeneratedModel& model, const std::string& dir, const std::string& manifest_name,
                           const std::function<std::string(const GeneratedPart&)>& write_part) {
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
  for (const auto& s : model.solids) {
    nlohmann::ordered_json js;
    js["name"] = s.name;
    js["material"] = s.material;
    js["files"] = nlohmann::ordered_json::array();
    for (const auto& p : s.parts) js["files"].push_back(write_part(p));
    js["volume"] = s.volume;
    j["solids"].push_back(std::move(js));
  }
  std::string path = (fs::path(dir) / manifest_name).string();
  write_file_atomically(path, j.dump(2) + "\n");
  return path;
}
}  // namespace gen

std::string write_model(const GeneratedModel& model, const std::string& dir, StlFormat format) {
  return gen::write_manifest(model, dir, "model.json", [&](const GeneratedPart& p) {
    write_stl((std::filesystem::path(dir) / p.file).string(), p.soup, format);
    return p.file;
  });
}

}  // namespace hulk
