// The folded basin and the basin cut by an inclined normal fault (local lattice, 4 x 3 x 2 km).
#include <cmath>
#include <stdexcept>

#include "generate_detail.hpp"

namespace hulk {
namespace {

constexpr double kLx = 4000, kLy = 3000, kZmin = -2000, kZmax = 0, kH = kZmax - kZmin;
constexpr double kPi = 3.14159265358979323846;

// The shared fold: a rotated dome (anticline) plus two wave trains, |F| <= 1.
double fold(double x, double y) {
  const double c = std::cos(0.44), s = std::sin(0.44);
  double a = (x - 2300) * c + (y - 1400) * s, b = -(x - 2300) * s + (y - 1400) * c;
  double dome = 2 * std::exp(-(a * a / (1400.0 * 1400.0) + b * b / (800.0 * 800.0))) - 1;
  double waves = std::sin(2 * kPi * x / 1700 + 0.6) * std::cos(2 * kPi * y / 2300 - 0.4);
  double third = std::sin(2 * kPi * (x + 1.6 * y) / 2900 + 1.1);
  return 0.55 * dome + 0.30 * waves + 0.15 * third;
}

// Interface k (0 < k < layers). The reference stratigraphy has interface k at depth k * dz plus
// a fold whose amplitude 0.15 H sin^2(pi k dz / H) vanishes at both box planes; between
// neighbours it changes by at most 0.15 pi dz, the individual term by 0.08 dz, so every
// reference formation keeps >= 0.45 of its nominal thickness. A block slipped `throw_` down-dip
// is the reference translated by (-dip * throw_, 0, -throw_) (a rigid slip along the fault);
// with throw_ = dz / 2 its thinned bottom formation keeps >= 0.1 dz (checked by the engine).
double reference(int layers, int k, double x, double y) {
  const double dz = kH / layers, amp = 0.15 * kH;
  double s = std::sin(kPi * k / layers);
  double own = 0.04 * dz * std::sin(2 * kPi * x / 1300 + 1.7 * k) * std::sin(2 * kPi * y / 900 + 0.9 * k);
  return kZmin + k * dz + amp * s * s * fold(x, y) + own;
}

gen::LayeredSpec basin_spec(bool faulted, int layers) {
  gen::LayeredSpec spec;
  spec.kind = faulted ? "faulted" : "basin";
  spec.lx = kLx;
  spec.ly = kLy;
  spec.zmin = kZmin;
  spec.zmax = kZmax;
  spec.formations = layers;
  for (int k = 1; k <= layers; ++k) spec.names.push_back("layer" + std::to_string(k));
  spec.faulted = faulted;
  spec.fx = 2000;
  spec.fz = -1000;
  spec.dip = 0.5;
  spec.fan_depth = kH;
  // The west (hanging-wall) block of the faulted basin is slipped down-dip by half a layer.
  const double throw_ = faulted ? 0.5 * kH / layers : 0.0, dip = spec.dip;
  spec.interface_z = [layers, throw_, dip](int block, int k, double x, double y) {
    double t = block == 0 ? throw_ : 0.0;
    return reference(layers, k, x + dip * t, y) - t;
  };
  return spec;
}

}  // namespace

namespace gen {
std::size_t layered_triangles(bool faulted, int layers, int resolution) {
  return layered_spec_triangles(basin_spec(faulted, layers), resolution);
}
}  // namespace gen

GeneratedModel make_basin(int layers, int resolution) {
  gen::check_arguments(layers, resolution);
  return gen::make_layered(basin_spec(false, layers), resolution);
}
GeneratedModel make_faulted(int layers, int resolution) {
  gen::check_arguments(layers, resolution);
  return gen::make_layered(basin_spec(true, layers), resolution);
}

}  // namespace hulk
