// The "utm" kind: a benchmark model with what real geological exports have and the other kinds
// lack in combination (issue 14): UTM coordinates whose vertices are float32 values at the box's
// coarsest float32 spacing (x 1/16 m, y 1/2 m, z 1/4096 m), 20 formations by default (15-25
// intended) among which metre-thin slivers, several pinch-outs and growth wedges, an inclined
// normal fault with 200 m throw, an unconformity above which the interfaces are nearly flat (a
// few centimetres of relief over 40 km: neighbouring triangles nearly, not exactly, coplanar
// once rounded), and a plan grid with uneven spacing (measured at 0.1M / 1M triangles: aspect
// ratio p50 5, p95 28 / 24, p99 126 / 35, 19% / 17% of triangles with an angle under 5 degrees;
// the RINGMesh exports: p50 1.9-6, p95 16-280, 6-26%).
//
// Box: x in 500000 + [0, 40000], y in 5000000 + [0, 16000], z in [-4000, 0]. Interfaces are
// stacked (z_{k+1} = z_k + thickness * factor) so a pinched formation leaves its two interfaces
// bit-identical, which the layered engine turns into a pinch-out column or an absent part.
#include <algorithm>
#include <cmath>

#include "generate_detail.hpp"
#include "hulk/common/error.hpp"

namespace hulk::gen {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLx = 40000, kLy = 16000, kZmin = -4000, kZmax = 0;
constexpr double kBase = 600, kTop = 600, kFoldAmp = 150, kFlatAmp = 0.03, kThrow = 200;
constexpr int kDefaultLayers = 20;
// Nominal thickness of interior formations 1, 2, ... (metres): thick units, thin beds, slivers.
constexpr double kPattern[] = {380, 4, 150, 30, 2.5, 240, 55, 6,  120, 25, 3,  420,
                               90,  45, 8,  200, 35, 5,   160, 70, 300, 12, 60};
// Interior formations that thin to zero (ordinary thickness elsewhere): a pinch-out exists west
// of its pinch line only, a growth wedge only between its line and the fault, in the hanging
// wall. Both are absent from the footwall.
enum class Role { Plain, Pinch, Wedge };
struct Special {
  int formation;  // 1-based interior index into kPattern
  Role role;
  double line;    // fraction of lx (snapped to a vertical plan column)
};
constexpr Special kSpecials[] = {{4, Role::Pinch, 0.25}, {7, Role::Wedge, 0.30}, {10, Role::Pinch, 0.40},
                                 {14, Role::Wedge, 0.35}, {17, Role::Pinch, 0.45}};
constexpr int kUnconformity = 12;  // interfaces above this formation are nearly flat
constexpr double kTaper = 6000;    // pinch-outs thin over this distance

double fold(double x, double y) {
  double a = (x - 23000) / 9000, b = (y - 7000) / 5000;
  double dome = 2 * std::exp(-(a * a + b * b)) - 1;
  double waves = std::sin(2 * kPi * x / 17000 + 0.6) * std::cos(2 * kPi * y / 11000 - 0.4);
  return 0.6 * dome + 0.4 * waves;
}

struct Strat {
  std::vector<double> t;      // nominal thickness per formation, bottom to top
  std::vector<Role> role;     // per formation
  std::vector<double> line;   // per formation: pinch / wedge line (local x)
  std::vector<double> amp;    // per interface 0..L: fold amplitude
  std::vector<double> wob;    // per interface: own undulation amplitude
  double fault_x = 22000;     // the fault's trace at mid-depth (wedges reach full thickness there)

  std::vector<int> phase;     // per interface: which undulation it carries
  double own(int k, double x, double y) const {
    const int p = phase[k];
    return wob[k] * std::sin(2 * kPi * x / 7300 + 1.7 * p) * std::sin(2 * kPi * y / 4100 + 0.9 * p);
  }
  double factor(int block, int f, double x) const {
    switch (role[f]) {
      case Role::Plain:
        return 1;
      case Role::Pinch:
        return block != 0 ? 0 : std::clamp((line[f] - x) / kTaper, 0.0, 1.0);
      case Role::Wedge:
        return block != 0 ? 0 : std::clamp((x - line[f]) / (fault_x - line[f]), 0.0, 1.0);
    }
    return 1;
  }
  double z(int block, int k, double x, double y) const {
    double z = kZmin + t[0] + amp[1] * fold(x, y) + own(1, x, y);
    for (int f = 1; f < k; ++f) {
      double d = t[f] + (amp[f + 1] - amp[f]) * fold(x, y) + own(f + 1, x, y) - own(f, x, y);
      z += d * factor(block, f, x);
    }
    return block == 0 ? z - kThrow : z;
  }
};

Strat strat_for(int layers, const std::vector<double>& columns) {
  Strat s;
  const int interior = layers - 2;
  std::vector<double> ti;
  for (int i = 0; i < interior; ++i) ti.push_back(kPattern[i % std::size(kPattern)]);
  double sum = 0;
  for (double v : ti) sum += v;
  const double room = (kZmax - kZmin) - kBase - kTop - kThrow;
  const double scale = sum > room ? room / sum : 1.0;
  s.t.push_back(kBase);
  for (double v : ti) s.t.push_back(v * scale);
  s.t.push_back((kZmax - kZmin) - kBase - sum * scale);
  s.role.assign(layers, Role::Plain);
  s.line.assign(layers, 0);
  auto column_x = [&](double frac) {
    return *std::min_element(columns.begin(), columns.end(),
                             [&](double a, double b) { return std::abs(a - frac * kLx) < std::abs(b - frac * kLx); });
  };
  for (const Special& sp : kSpecials)
    if (sp.formation <= interior) {
      s.role[sp.formation] = sp.role;
      s.line[sp.formation] = column_x(sp.line);
    }
  // Amplitudes: folded up to the unconformity (it sits in a 420 m unit, which absorbs the change),
  // nearly flat above. Undulation: 15% of the thinner neighbour, a few cm above the unconformity.
  s.amp.assign(layers + 1, 0);
  s.wob.assign(layers + 1, 0);
  const int flat_from = interior >= kUnconformity ? kUnconformity + 1 : layers + 1;
  for (int k = 1; k < layers; ++k) {
    s.amp[k] = k < flat_from ? kFoldAmp : 0.0;
    s.wob[k] = k < flat_from ? 0.15 * std::min(s.t[k - 1], s.t[k]) : std::min(kFlatAmp, 0.1 * std::min(s.t[k - 1], s.t[k]));
  }
  // Both interfaces of a pinch-out or wedge carry the same undulation, so that its thickness
  // term is t * factor alone and the interfaces above it do not change shape where it is absent.
  s.phase.resize(layers + 1);
  for (int k = 0; k <= layers; ++k) s.phase[k] = k;
  for (int f = 1; f + 1 < layers; ++f)
    if (s.role[f] != Role::Plain) {
      s.wob[f] = s.wob[f + 1] = std::min(s.wob[f], s.wob[f + 1]);
      s.phase[f + 1] = s.phase[f];
    }
  return s;
}

}  // namespace

LayeredSpec utm_spec(int layers, int resolution) {
  if (layers == 0) layers = kDefaultLayers;
  check_arguments(layers, resolution);
  if (layers < 3) throw InputError("utm needs at least 3 layers (base, one interior, top)");
  LayeredSpec spec;
  spec.kind = "utm";
  spec.lattice.origin = {500000, 5000000, 0};
  spec.lattice.ux = 16;    // float32 spacing at x in [2^19, 2^20)
  spec.lattice.uy = 2;     // float32 spacing at y in [2^22, 2^23)
  spec.lattice.uz = 4096;  // float32 spacing at |z| in [2^11, 2^12)
  spec.lattice.limit = 65536;
  spec.lx = kLx;
  spec.ly = kLy;
  spec.zmin = kZmin;
  spec.zmax = kZmax;
  spec.rows_per_column = 0.1;  // plan cells 4 times longer in y than in x on average
  // Uneven spacing: local spacing between 0.2 and 1.8 times the mean along x, 0.4-1.6 along y.
  spec.column_warp = [](double t) { return t + 0.8 * std::sin(2 * kPi * 3 * t) / (2 * kPi * 3); };
  spec.row_warp = [](double t) { return t - 0.6 * std::sin(2 * kPi * 2 * t) / (2 * kPi * 2); };
  spec.formations = layers;
  spec.faulted = true;
  spec.fx = 22000;
  spec.fz = -2000;
  spec.dip = 0.5;
  spec.fan_depth = kZmax - kZmin;
  Strat strat = strat_for(layers, vertical_columns(spec, resolution));
  for (int k = 1; k <= layers; ++k) {
    std::string name = "layer" + std::to_string(k);
    if (strat.role[k - 1] == Role::Pinch) name += "_pinch";
    if (strat.role[k - 1] == Role::Wedge) name += "_wedge";
    spec.names.push_back(name);
  }
  spec.interface_z = [strat](int block, int k, double x, double y) { return strat.z(block, k, x, y); };
  return spec;
}

}  // namespace hulk::gen
