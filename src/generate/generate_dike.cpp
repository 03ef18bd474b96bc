// The dike: a lens-shaped intrusion whose roof rises into a narrow, steep spike, inside a box of
// host rock (background). Roof and floor are height fields over one plan grid: a square grid
// mapped radially onto an ellipse (square rings -> elliptic rings, angles kept), split in a
// union-jack pattern so no triangle straddles the map's kinks along the square's diagonals.
// The rim is a vertical wall of positive height, so roof and floor never touch.
#include <cmath>

#include "generate_detail.hpp"

namespace hulk {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSide = 4000, kZmin = -4000, kZmax = 0;
constexpr double kCx = 2000, kCy = 2000, kRx = 1400, kRy = 900, kAngle = kPi / 6;
constexpr double kZmid = -2800, kRim = 40, kRoof = 300, kFloor = 350;
// The spike: Gaussian, sigma 90 m, 1800 m high, centred 350 m / 150 m off the lens centre.
constexpr double kSpikeU = 350, kSpikeV = 150, kSpikeSigma = 90, kSpikeHeight = 1800;

int even(int r) { return r + (r & 1); }

}  // namespace

namespace gen {
std::size_t dike_triangles(int resolution) {
  int n = even(resolution);
  return shell_triangles(n + 1, n + 1);
}
}  // namespace gen

GeneratedModel make_dike(int resolution) {
  gen::check_arguments(1, resolution);
  const int n = even(resolution);
  const double ca = std::cos(kAngle), sa = std::sin(kAngle);
  const double sx = kCx + kSpikeU * ca - kSpikeV * sa, sy = kCy + kSpikeU * sa + kSpikeV * ca;
  // The grids live only until the shell has copied them (memory at 12M triangles).
  auto shell = [&] {
    gen::Grid floor, roof;
    floor.nc = roof.nc = floor.nr = roof.nr = n + 1;
    floor.pts.resize(std::size_t(n + 1) * (n + 1));
    roof.pts.resize(floor.pts.size());
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        double u = -1 + 2.0 * i / n, v = -1 + 2.0 * j / n;
        double t = std::max(std::abs(u), std::abs(v));  // square ring index, 0 centre .. 1 rim
        double r = std::hypot(u, v);
        double qu = r > 0 ? u * t / r : 0, qv = r > 0 ? v * t / r : 0;
        double lx = kRx * qu, ly = kRy * qv;
        double x = gen::snap_xy(kCx + lx * ca - ly * sa), y = gen::snap_xy(kCy + lx * sa + ly * ca);
        double lens = 1 - t * t;
        double d2 = ((x - sx) * (x - sx) + (y - sy) * (y - sy)) / (kSpikeSigma * kSpikeSigma);
        double spike = kSpikeHeight * std::exp(-0.5 * d2);
        floor.at(i, j) = {x, y, gen::snap_z(kZmid - 0.5 * kRim - kFloor * lens)};
        roof.at(i, j) = {x, y, gen::snap_z(kZmid + 0.5 * kRim + kRoof * lens + spike)};
      }
    gen::check_plan_grid(roof, gen::Diagonal::UnionJack, "dike");
    gen::check_stacked(floor, roof, "dike");
    return gen::make_shell("dike", floor, roof, gen::Diagonal::UnionJack);
  }();
  GeneratedModel m;
  m.kind = "dike";
  m.box.lo = {0, 0, kZmin};
  m.box.hi = {kSide, kSide, kZmax};
  GeneratedSolid s;
  s.name = "dike";
  s.material = 1;
  s.parts.push_back({"dike.stl", std::move(shell)});
  gen::finish_solid(s);
  m.solids.push_back(std::move(s));
  return m;
}

}  // namespace hulk
