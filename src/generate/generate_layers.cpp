// Layered models from a LayeredSpec: the sampling engine behind basin, faulted and the geology kinds.
//
// A block is a set of plan columns; every interface of the block is sampled at the same columns
// and rows, so the formation between interfaces k and k+1 is one shell made by make_shell.
// A column is a straight line in the (x, z) section, x(z) = px + slope * (z - pz), constant
// along y: vertical for the regular part, and near the fault a fan of lines through a pivot
// outside the box whose last member is the fault plane itself. Fan columns never meet inside
// the box, so each row stays strictly monotone in x for every interface (plan grids never fold),
// and the fault column's points are exact on the lattice: x = px + (z - pz)/2 with z on the fan lattice.
#include <cmath>
#include <stdexcept>

#include "generate_detail.hpp"

namespace hulk {
namespace gen {

double LayeredSpec::west_pivot_z() const { return zmin - fan_depth; }
double LayeredSpec::west_pivot_x() const { return fx + dip * (west_pivot_z() - fz); }
double LayeredSpec::east_pivot_z() const { return zmax + fan_depth; }
double LayeredSpec::east_pivot_x() const { return fx + dip * (east_pivot_z() - fz); }

namespace {

struct Column {
  double px, pz, slope;  // x(z) = px + slope * (z - pz), local coordinates
  double x(double z) const { return px + slope * (z - pz); }
};

struct Block {
  int index;           // 0 = unfaulted or west (hanging wall), 1 = east
  std::string suffix;  // "" for an unfaulted model, "_west" / "_east"
  std::vector<Column> cols;
};

int rows_for(const LayeredSpec& spec, int resolution) {
  return std::max(2, static_cast<int>(std::lround(spec.rows_per_column * resolution)));
}

// Intervals of the regular and fan parts of the faulted blocks for a given resolution.
struct FaultSplit {
  int regular, fan;
};
FaultSplit fault_split(const LayeredSpec& spec, int resolution) {
  double h = spec.lx / resolution;
  // The west fan spans west_pivot_x..fault, at most dip * (zmax - west_pivot_z) wide (at zmax).
  int fan = std::max(2, static_cast<int>(std::lround(spec.dip * (spec.zmax - spec.west_pivot_z()) / h)));
  int regular = std::max(1, static_cast<int>(std::lround(spec.west_pivot_x() / h)));
  return {regular, fan};
}

double warp(const std::function<double(double)>& w, double t) { return w ? w(t) : t; }

std::vector<Block> make_blocks(const LayeredSpec& spec, int resolution) {
  const Lattice& lat = spec.lattice;
  auto cw = [&](int i, int n) { return warp(spec.column_warp, double(i) / n); };
  std::vector<Block> blocks;
  if (!spec.faulted) {
    Block b{0, "", {}};
    for (int i = 0; i <= resolution; ++i) b.cols.push_back({lat.snap_x(spec.lx * cw(i, resolution)), 0, 0});
    blocks.push_back(std::move(b));
    return blocks;
  }
  auto [nreg, nfan] = fault_split(spec, resolution);
  const double wx = spec.west_pivot_x(), wz = spec.west_pivot_z();
  const double ex = spec.east_pivot_x(), ez = spec.east_pivot_z();
  Block w{0, "_west", {}};
  for (int i = 0; i < nreg; ++i) w.cols.push_back({lat.snap_x(wx * cw(i, nreg)), 0, 0});
  for (int m = 0; m <= nfan; ++m) w.cols.push_back({wx, wz, spec.dip * m / nfan});
  Block e{1, "_east", {}};
  for (int m = nfan; m >= 0; --m) e.cols.push_back({ex, ez, spec.dip * m / nfan});
  for (int i = 1; i <= nreg; ++i) e.cols.push_back({lat.snap_x(ex + (spec.lx - ex) * cw(i, nreg)), 0, 0});
  blocks.push_back(std::move(w));
  blocks.push_back(std::move(e));
  return blocks;
}

// Samples interface k of a block at the rows `ys` (local): on a fan column the point solves
// z = z_k(x(z), y) (a contraction: |slope * dz/dx| <= 0.5 * ~1 < 1), then z is snapped and x
// recomputed from it, so the fault column's points lie exactly on the fault plane.
Grid sample(const LayeredSpec& spec, const Block& b, int k, const std::vector<double>& ys) {
  const Lattice& lat = spec.lattice;
  Grid g;
  g.nc = static_cast<int>(b.cols.size());
  g.nr = static_cast<int>(ys.size());
  g.pts.resize(std::size_t(g.nc) * g.nr);
  for (int j = 0; j < g.nr; ++j) {
    double y = ys[j];
    for (int i = 0; i < g.nc; ++i) {
      const Column& c = b.cols[i];
      double z;
      if (k == 0 || k == spec.formations) {
        z = k == 0 ? spec.zmin : spec.zmax;
      } else if (c.slope == 0) {
        z = lat.snap_z(spec.interface_z(b.index, k, c.px, y));
      } else {
        z = spec.interface_z(b.index, k, c.x(0.5 * (spec.zmin + spec.zmax)), y);
        for (int it = 0; it < 100; ++it) {
          double next = spec.interface_z(b.index, k, c.x(z), y);
          bool done = std::abs(next - z) < 1e-9;
          z = next;
          if (done) break;
        }
        z = lat.snap_fan_z(z);
      }
      g.at(i, j) = {lat.origin.x + lat.snap_x(c.x(z)), lat.origin.y + y, lat.origin.z + z};
    }
  }
  return g;
}

// Where formation k of a block exists: the columns [first, last] of its shell and its pinch.
// Interfaces may coincide only on whole columns at one end (a pinch-out), or everywhere (the
// formation is absent from the block).
struct Extent {
  bool present = false;
  int first = 0, last = 0;
  Pinch pinch = Pinch::None;
};
Extent extent_of(const Grid& lower, const Grid& upper, const std::string& what) {
  std::vector<int> state(lower.nc);  // 0 touching, 1 above, -1 mixed or below
  for (int i = 0; i < lower.nc; ++i) {
    int above = 0, equal = 0;
    for (int j = 0; j < lower.nr; ++j) {
      double d = upper.at(i, j).z - lower.at(i, j).z;
      above += d > 0;
      equal += d == 0;
    }
    state[i] = above == lower.nr ? 1 : equal == lower.nr ? 0 : -1;
    if (state[i] < 0) throw std::logic_error("generator: surfaces cross in " + what);
  }
  int a = 0, b = lower.nc - 1;
  while (a < lower.nc && state[a] == 0) ++a;
  if (a == lower.nc) return {};
  while (state[b] == 0) --b;
  for (int i = a; i <= b; ++i)
    if (state[i] != 1) throw std::logic_error("generator: formation pinches inside in " + what);
  if (a > 0 && b < lower.nc - 1) throw std::logic_error("generator: formation pinched at both ends in " + what);
  Extent e{true, a, b, Pinch::None};
  if (a > 0) e = {true, a - 1, b, Pinch::First};
  if (b < lower.nc - 1) e = {true, a, b + 1, Pinch::Last};
  return e;
}

Grid columns(const Grid& g, int first, int last) {
  Grid s;
  s.nc = last - first + 1;
  s.nr = g.nr;
  s.pts.reserve(std::size_t(s.nc) * s.nr);
  for (int j = 0; j < g.nr; ++j)
    for (int i = first; i <= last; ++i) s.pts.push_back(g.at(i, j));
  return s;
}

std::vector<double> rows(const LayeredSpec& spec, int resolution) {
  int ny = rows_for(spec, resolution);
  std::vector<double> ys(ny + 1);
  for (int j = 0; j <= ny; ++j) ys[j] = spec.lattice.snap_y(spec.ly * warp(spec.row_warp, double(j) / ny));
  return ys;
}

}  // namespace

std::vector<double> vertical_columns(const LayeredSpec& spec, int resolution) {
  std::vector<double> xs;
  const std::vector<Block> blocks = make_blocks(spec, resolution);
  for (const Column& c : blocks.front().cols)
    if (c.slope == 0) xs.push_back(c.px);
  return xs;
}

GeneratedModel make_layered(const LayeredSpec& spec, int resolution) {
  GeneratedModel m;
  m.kind = spec.kind;
  const Vec3& o = spec.lattice.origin;
  m.box.lo = {o.x, o.y, o.z + spec.zmin};
  m.box.hi = {o.x + spec.lx, o.y + spec.ly, o.z + spec.zmax};
  std::vector<double> ys = rows(spec, resolution);
  for (int k = 1; k <= spec.formations; ++k) {
    GeneratedSolid s;
    s.name = spec.names.at(k - 1);
    s.material = k;
    m.solids.push_back(std::move(s));
  }
  for (const Block& b : make_blocks(spec, resolution)) {
    Grid lower = sample(spec, b, 0, ys);
    check_plan_grid(lower, Diagonal::Main, "bottom plane");
    for (int k = 1; k <= spec.formations; ++k) {
      Grid upper = sample(spec, b, k, ys);
      GeneratedSolid& s = m.solids[k - 1];
      std::string name = s.name + b.suffix;
      check_plan_grid(upper, Diagonal::Main, name.c_str());
      Extent e = extent_of(lower, upper, name);
      if (e.present) {
        Grid bot = columns(lower, e.first, e.last), top = columns(upper, e.first, e.last);
        s.parts.push_back({name + ".stl", make_shell(name, bot, top, Diagonal::Main, e.pinch)});
      }
      lower = std::move(upper);
    }
  }
  for (auto& s : m.solids) {
    if (s.parts.empty()) throw std::logic_error("generator: formation " + s.name + " has no part");
    finish_solid(s, spec.lattice);
  }
  return m;
}

std::size_t layered_spec_triangles(const LayeredSpec& spec, int resolution) {
  // The extents depend on the columns only: sampling one row finds them.
  std::vector<double> ys = rows(spec, resolution);
  const std::size_t nr = ys.size();
  std::size_t n = 0;
  for (const Block& b : make_blocks(spec, resolution)) {
    Grid lower = sample(spec, b, 0, {ys[0]});
    for (int k = 1; k <= spec.formations; ++k) {
      Grid upper = sample(spec, b, k, {ys[0]});
      Extent e = extent_of(lower, upper, spec.names.at(k - 1) + b.suffix);
      if (e.present) n += shell_triangles(e.last - e.first + 1, nr, e.pinch);
      lower = std::move(upper);
    }
  }
  return n;
}

}  // namespace gen

}  // namespace hulk
