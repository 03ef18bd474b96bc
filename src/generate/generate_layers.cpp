// Layered models: the folded basin and the basin cut by an inclined normal fault.
//
// A block is a set of plan columns; every interface of the block is sampled at the same columns
// and rows, so the formation between interfaces k and k+1 is one shell made by make_shell.
// A column is a straight line in the (x, z) section, x(z) = px + slope * (z - pz), constant
// along y: vertical for the regular part, and near the fault a fan of lines through a pivot
// outside the box whose last member is the fault plane itself. Fan columns never meet inside
// the box, so each row stays strictly monotone in x for every interface (plan grids never fold),
// and the fault column's points are exact on the lattice: z on 2^-9, x = px + (z - pz)/2.
#include <cmath>
#include <stdexcept>

#include "generate_detail.hpp"

namespace hulk {
namespace {

using gen::Grid;

constexpr double kLx = 4000, kLy = 3000, kZmin = -2000, kZmax = 0, kH = kZmax - kZmin;
constexpr double kPi = 3.14159265358979323846;
// Fault: x = kFx + kDip * (z - kFz); the fans pivot kFanDepth below / above the box.
constexpr double kFx = 2000, kFz = -1000, kDip = 0.5, kFanDepth = kH;
constexpr double kWestPivotZ = kZmin - kFanDepth;                      // -4000
constexpr double kWestPivotX = kFx + kDip * (kWestPivotZ - kFz);       // 500
constexpr double kEastPivotZ = kZmax + kFanDepth;                      // 2000
constexpr double kEastPivotX = kFx + kDip * (kEastPivotZ - kFz);       // 3500

struct Column {
  double px, pz, slope;  // x(z) = px + slope * (z - pz)
  double x(double z) const { return px + slope * (z - pz); }
};

// The shared fold: a rotated dome (anticline) plus two wave trains, |F| <= 1.
double fold(double x, double y) {
  const double c = std::cos(0.44), s = std::sin(0.44);
  double a = (x - 2300) * c + (y - 1400) * s, b = -(x - 2300) * s + (y - 1400) * c;
  double dome = 2 * std::exp(-(a * a / (1400.0 * 1400.0) + b * b / (800.0 * 800.0))) - 1;
  double waves = std::sin(2 * kPi * x / 1700 + 0.6) * std::cos(2 * kPi * y / 2300 - 0.4);
  double third = std::sin(2 * kPi * (x + 1.6 * y) / 2900 + 1.1);
  return 0.55 * dome + 0.30 * waves + 0.15 * third;
}

// Interface k (0 = bottom plane, layers = top plane). The reference stratigraphy has interface
// k at depth k * dz plus a fold whose amplitude 0.15 H sin^2(pi k dz / H) vanishes at both box
// planes; between neighbours it changes by at most 0.15 pi dz, the individual term by 0.08 dz, so
// every reference formation keeps >= 0.45 of its nominal thickness. A block slipped `throw_`
// down-dip is the reference translated by (-dip * throw_, 0, -throw_) (a rigid slip along the
// fault); with throw_ = dz / 2 its thinned bottom formation keeps >= 0.1 dz (checked below).
struct Stratigraphy {
  int layers;
  double throw_;
  double reference(int k, double x, double y) const {
    const double dz = kH / layers, amp = 0.15 * kH;
    double s = std::sin(kPi * k / layers);
    double own = 0.04 * dz * std::sin(2 * kPi * x / 1300 + 1.7 * k) * std::sin(2 * kPi * y / 900 + 0.9 * k);
    return kZmin + k * dz + amp * s * s * fold(x, y) + own;
  }
  double z(int k, double x, double y) const {
    if (k == 0) return kZmin;
    if (k == layers) return kZmax;
    return reference(k, x + kDip * throw_, y) - throw_;
  }
};

struct Block {
  std::string suffix;  // "" for the basin, "_west" / "_east"
  std::vector<Column> cols;
  Stratigraphy strat;
};

int rows_for(int resolution) { return std::max(2, static_cast<int>(std::lround(0.75 * resolution))); }

// Intervals of the regular and fan parts of the faulted blocks for a given resolution.
struct FaultSplit {
  int regular, fan;
};
FaultSplit fault_split(int resolution) {
  double h = kLx / resolution;
  // The west fan spans kWestPivotX..fault, at most kDip * (kZmax - kWestPivotZ) wide (at z=0).
  int fan = std::max(2, static_cast<int>(std::lround(kDip * (kZmax - kWestPivotZ) / h)));
  int regular = std::max(1, static_cast<int>(std::lround(kWestPivotX / h)));
  return {regular, fan};
}

std::vector<Block> make_blocks(bool faulted, int layers, int resolution) {
  std::vector<Block> blocks;
  if (!faulted) {
    Block b{"", {}, {layers, 0.0}};
    for (int i = 0; i <= resolution; ++i) b.cols.push_back({gen::snap_xy(kLx * i / resolution), 0, 0});
    blocks.push_back(std::move(b));
    return blocks;
  }
  auto [nreg, nfan] = fault_split(resolution);
  const double throw_ = 0.5 * kH / layers;
  Block w{"_west", {}, {layers, throw_}};
  for (int i = 0; i < nreg; ++i) w.cols.push_back({gen::snap_xy(kWestPivotX * i / nreg), 0, 0});
  for (int m = 0; m <= nfan; ++m) w.cols.push_back({kWestPivotX, kWestPivotZ, kDip * m / nfan});
  Block e{"_east", {}, {layers, 0.0}};
  for (int m = nfan; m >= 0; --m) e.cols.push_back({kEastPivotX, kEastPivotZ, kDip * m / nfan});
  for (int i = 1; i <= nreg; ++i)
    e.cols.push_back({gen::snap_xy(kEastPivotX + (kLx - kEastPivotX) * i / nreg), 0, 0});
  blocks.push_back(std::move(w));
  blocks.push_back(std::move(e));
  return blocks;
}

// Samples interface k of a block: on a fan column the point solves z = z_k(x(z), y) (a
// contraction: |slope * dz/dx| <= 0.5 * ~1 < 1), then z is snapped and x recomputed from it.
Grid sample(const Block& b, int k, const std::vector<double>& ys) {
  Grid g;
  g.nc = static_cast<int>(b.cols.size());
  g.nr = static_cast<int>(ys.size());
  g.pts.resize(std::size_t(g.nc) * g.nr);
  for (int j = 0; j < g.nr; ++j) {
    double y = ys[j];
    for (int i = 0; i < g.nc; ++i) {
      const Column& c = b.cols[i];
      double z;
      if (c.slope == 0) {
        z = b.strat.z(k, c.px, y);
      } else {
        z = b.strat.z(k, c.x(0.5 * (kZmin + kZmax)), y);
        for (int it = 0; it < 100; ++it) {
          double next = b.strat.z(k, c.x(z), y);
          bool done = std::abs(next - z) < 1e-9;
          z = next;
          if (done) break;
        }
      }
      z = gen::snap_z(z);
      g.at(i, j) = {gen::snap_xy(c.x(z)), y, z};
    }
  }
  return g;
}

GeneratedModel make_layered(bool faulted, int layers, int resolution) {
  gen::check_arguments(layers, resolution);
  GeneratedModel m;
  m.kind = faulted ? "faulted" : "basin";
  m.box.lo = {0, 0, kZmin};
  m.box.hi = {kLx, kLy, kZmax};
  int ny = rows_for(resolution);
  std::vector<double> ys(ny + 1);
  for (int j = 0; j <= ny; ++j) ys[j] = gen::snap_xy(kLy * j / ny);
  for (int k = 1; k <= layers; ++k) {
    GeneratedSolid s;
    s.name = "layer" + std::to_string(k);
    s.material = k;
    m.solids.push_back(std::move(s));
  }
  for (const Block& b : make_blocks(faulted, layers, resolution)) {
    Grid lower = sample(b, 0, ys);
    gen::check_plan_grid(lower, gen::Diagonal::Main, "bottom plane");
    for (int k = 1; k <= layers; ++k) {
      Grid upper = sample(b, k, ys);
      GeneratedSolid& s = m.solids[k - 1];
      std::string name = s.name + b.suffix;
      gen::check_plan_grid(upper, gen::Diagonal::Main, name.c_str());
      gen::check_stacked(lower, upper, name.c_str());
      GeneratedPart part{name + ".stl", gen::make_shell(name, lower, upper, gen::Diagonal::Main)};
      s.parts.push_back(std::move(part));
      lower = std::move(upper);
    }
  }
  for (auto& s : m.solids) gen::finish_solid(s);
  return m;
}

}  // namespace

namespace gen {
std::size_t layered_triangles(bool faulted, int layers, int resolution) {
  std::size_t nr = rows_for(resolution) + 1;
  if (!faulted) return std::size_t(layers) * shell_triangles(resolution + 1, nr);
  auto [nreg, nfan] = fault_split(resolution);
  return 2 * std::size_t(layers) * shell_triangles(nreg + nfan + 1, nr);
}
}  // namespace gen

GeneratedModel make_basin(int layers, int resolution) { return make_layered(false, layers, resolution); }
GeneratedModel make_faulted(int layers, int resolution) { return make_layered(true, layers, resolution); }

}  // namespace hulk
