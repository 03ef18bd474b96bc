// Models with what real exports have and the basin lacks: UTM coordinates (float32-exact), a
// wide flat box (10:1), formations thinner than a default cell, a pinch-out and a fault wedge.
//
// Box: x in 500000 + [0, 40000], y in 5000000 + [0, 16000], z in [-4000, 0] (metres). Formations
// bottom to top: a base and a top formation of at least 600 m, and between them interior
// formations whose nominal thicknesses cycle through kPattern (40-500 m), scaled down to fit.
// Every interior interface carries the same gentle fold (amplitude 150 m: parallel folding,
// so thin formations keep their thickness) plus its own +-15% thickness undulation.
// - thin:     the stratigraphy as is (9 formations by default);
// - pinchout: formation 3 thins linearly to zero at x = 0.6 lx (a whole plan column) and is
//             absent beyond it, where the formations above rest on formation 2;
// - wedge:    an inclined normal fault x = 22000 + (z + 2000)/2 (local), the west (hanging-wall)
//             block 200 m down; the middle formation is a growth wedge that exists only in the
//             hanging wall, from zero at x = 0.3 lx to 250 m at the fault. Every other formation
//             has two parts, the wedge one.
#include <algorithm>
#include <cmath>

#include "generate_detail.hpp"
#include "hulk/common/error.hpp"

namespace hulk {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLx = 40000, kLy = 16000, kZmin = -4000, kZmax = 0;
constexpr double kBase = 600, kTopMin = 600, kFoldAmp = 150, kThrow = 200, kWedgeMax = 250;
constexpr double kPattern[] = {350, 60, 220, 40, 150, 90, 500, 45, 120, 300,
                               70, 180, 55, 400, 100, 65, 250, 80, 140, 50};

int default_layers(const std::string& kind) { return kind == "pinchout" ? 7 : 9; }

// A gentle regional fold over the 40 x 16 km plan, |F| <= 1.
double fold(double x, double y) {
  double a = (x - 23000) / 9000, b = (y - 7000) / 5000;
  double dome = 2 * std::exp(-(a * a + b * b)) - 1;
  double waves = std::sin(2 * kPi * x / 17000 + 0.6) * std::cos(2 * kPi * y / 11000 - 0.4);
  return 0.6 * dome + 0.4 * waves;
}

struct Stratigraphy {
  std::vector<double> thickness;  // nominal, per formation (bottom to top)
  std::string kind;
  int special = -1;               // the pinched or wedge formation (0-based), or -1
  double pinch_x = 0, taper_start = 0;
  // Interface k's own undulation: at most 15% of the thinner neighbour.
  double own(int k, double x, double y) const {
    double t = std::min(thickness[k - 1], thickness[k]);
    return 0.15 * t * std::sin(2 * kPi * x / 7300 + 1.7 * k) * std::sin(2 * kPi * y / 4100 + 0.9 * k);
  }
  // Thickness factor of formation f at x (1 for ordinary formations).
  double factor(int block, int f, double x, double y) const {
    if (f != special) return 1;
    if (kind == "pinchout") return std::clamp((pinch_x - x) / (pinch_x - taper_start), 0.0, 1.0);
    if (block != 0) return 0;  // the growth wedge is absent from the footwall
    double rise = std::clamp((x - pinch_x) / (taper_start - pinch_x), 0.0, 1.0);
    return rise * (1 + 0.15 * std::sin(2 * kPi * y / 5000));
  }
  // Interfaces are stacked: z_{k+1} = z_k + thickness, so a formation of thickness 0 leaves the
  // two interfaces bit-identical (a pinch-out the engine sees as coinciding columns).
  double z(int block, int k, double x, double y) const {
    double z = kZmin + thickness[0] + kFoldAmp * fold(x, y) + own(1, x, y);
    for (int f = 1; f < k; ++f) {
      double t = kind == "wedge" && f == special ? kWedgeMax : thickness[f] + own(f + 1, x, y) - own(f, x, y);
      z += t * factor(block, f, x, y);
    }
    return kind == "wedge" && block == 0 ? z - kThrow : z;
  }
};

// `columns`: the x of the vertical plan columns, one of which becomes the pinch line.
Stratigraphy stratigraphy(const std::string& kind, int layers, const std::vector<double>& columns) {
  if (layers < 3) throw InputError(kind + " needs at least 3 layers (base, one interior, top)");
  Stratigraphy s;
  s.kind = kind;
  std::vector<double> interior;
  for (int i = 0; i < layers - 2; ++i) interior.push_back(kPattern[i % std::size(kPattern)]);
  double sum = 0;
  for (double t : interior) sum += t;
  const double room = (kZmax - kZmin) - kBase - kTopMin - (kind == "wedge" ? kWedgeMax : 0);
  double scale = sum > room ? room / sum : 1.0;
  s.thickness.push_back(kBase);
  for (double t : interior) s.thickness.push_back(t * scale);
  s.thickness.push_back((kZmax - kZmin) - kBase - sum * scale);
  // The pinch line is a whole plan column, so that the formation vanishes on all its rows.
  auto column_x = [&](double frac) {
    return *std::min_element(columns.begin(), columns.end(), [&](double a, double b) {
      return std::abs(a - frac * kLx) < std::abs(b - frac * kLx);
    });
  };
  if (kind == "pinchout") {
    s.special = 2;
    s.pinch_x = column_x(0.6);
    s.taper_start = 0.3 * kLx;
  } else if (kind == "wedge") {
    s.special = layers / 2;
    s.pinch_x = column_x(0.3);
    s.taper_start = 0.55 * kLx;  // full thickness reached at the fault's trace
  }
  return s;
}

gen::LayeredSpec geology_spec(const std::string& kind, int layers, int resolution) {
  if (layers == 0) layers = default_layers(kind);
  gen::check_arguments(layers, resolution);
  gen::LayeredSpec spec;
  spec.kind = kind;
  spec.lattice.origin = {500000, 5000000, 0};
  spec.lattice.ux = 16;   // float32 spacing below 2^20
  spec.lattice.uy = 2;    // float32 spacing below 2^23
  spec.lattice.uz = 256;
  spec.lattice.limit = 65536;
  spec.lx = kLx;
  spec.ly = kLy;
  spec.zmin = kZmin;
  spec.zmax = kZmax;
  spec.rows_per_column = 0.16;  // plan cells 2.5 times longer in y than in x
  spec.formations = layers;
  spec.faulted = kind == "wedge";
  spec.fx = 22000;
  spec.fz = -2000;
  spec.dip = 0.5;
  spec.fan_depth = kZmax - kZmin;
  Stratigraphy strat = stratigraphy(kind, layers, gen::vertical_columns(spec, resolution));
  for (int k = 1; k <= layers; ++k) {
    std::string name = "layer" + std::to_string(k);
    if (k - 1 == strat.special) name += kind == "wedge" ? "_wedge" : "_pinch";
    spec.names.push_back(name);
  }
  spec.interface_z = [strat](int block, int k, double x, double y) { return strat.z(block, k, x, y); };
  return spec;
}

}  // namespace

bool is_geology_kind(const std::string& kind) {
  return kind == "thin" || kind == "pinchout" || kind == "wedge" || kind == "utm";
}

GeneratedModel make_geology(const std::string& kind, int layers, int resolution) {
  if (kind == "utm") return gen::make_layered(gen::utm_spec(layers, resolution), resolution);
  return gen::make_layered(geology_spec(kind, layers, resolution), resolution);
}

namespace gen {
std::size_t geology_triangles(const std::string& kind, int layers, int resolution) {
  if (kind == "utm") return layered_spec_triangles(utm_spec(layers, resolution), resolution);
  return layered_spec_triangles(geology_spec(kind, layers, resolution), resolution);
}
}  // namespace gen

}  // namespace hulk
