// Internals shared by the generator sources (src/generate*.cpp); not part of the public API.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hulk/generate/generate.hpp"

namespace hulk::gen {

// Every coordinate lies on a dyadic lattice: origin + n / unit per axis, units powers of two.
// The local lattice (dike, basin, faulted): x, y on multiples of 2^-10, z of 2^-9 (so that z/2
// lands on the x lattice: the inclined fault x = xf + (z - z0)/2 stays exact); |x|,|y|,|z| <
// 4096, so every value needs at most 22 significant bits. UTM lattices (the geology kinds) are
// coarser where float32 is: x ~ 5e5 on 2^-4, y ~ 5e6 on 2^-1, z on 2^-8. Either way every
// coordinate is a float32 and volumes are summed exactly in 128-bit integers.
struct Lattice {
  Vec3 origin{0, 0, 0};                 // a lattice point; box corners are lattice points
  double ux = 1024, uy = 1024, uz = 512;  // points per metre along x, y, z (powers of two)
  double limit = 4096;                  // |coordinate - origin| bound (keeps products exact)
  double snap(double v, double unit) const { return std::nearbyint(v * unit) / unit; }
  double snap_x(double local) const { return snap(local, ux); }
  double snap_y(double local) const { return snap(local, uy); }
  double snap_z(double local) const { return snap(local, uz); }
  // z on fault-parallel (fan) columns: coarse enough that z/2 lands on the x lattice.
  double snap_fan_z(double local) const { return snap(local, std::min(uz, ux / 2)); }
};
inline const Lattice kLocalLattice{};
inline double snap_xy(double v) { return kLocalLattice.snap_x(v); }
inline double snap_z(double v) { return kLocalLattice.snap_z(v); }

// A surface sampled on a structured grid: nc columns by nr rows of points, row-major
// (index j * nc + i). Columns run along the first plan direction, rows along the second, so that
// (column, row) is a right-handed plan parametrisation.
struct Grid {
  int nc = 0, nr = 0;
  std::vector<Vec3> pts;
  const Vec3& at(int i, int j) const { return pts[std::size_t(j) * nc + i]; }
  Vec3& at(int i, int j) { return pts[std::size_t(j) * nc + i]; }
};

// How the quad (i, j)-(i+1, j+1) is split: true = along (i, j)-(i+1, j+1).
enum class Diagonal { Main, UnionJack };

// A shell whose top meets its bottom along its first or last column (a pinch-out): those
// columns share vertices, the wall there vanishes and the two wall quads next to it are triangles.
enum class Pinch { None, First, Last };

// One closed shell: `bot` and `top` grids of equal shape, top strictly above bottom at every
// grid position, closed by four ladders of wall triangles between their boundary rows/columns.
// Outward orientation assumes the (column, row) plan parametrisation is right-handed.
// With a pinch, bot and top coincide on that column (the points of `bot` are used there).
TriangleSoup make_shell(const std::string& name, const Grid& bot, const Grid& top, Diagonal diag,
                        Pinch pinch = Pinch::None);

// Triangles of a shell with nc x nr grids (no degenerate cells).
inline std::size_t shell_triangles(std::size_t nc, std::size_t nr, Pinch pinch = Pinch::None) {
  std::size_t n = 4 * (nc - 1) * (nr - 1) + 4 * (nc - 1) + 4 * (nr - 1);
  return pinch == Pinch::None ? n : n - 2 - 2 * (nr - 1);
}

// Exact enclosed volume (divergence theorem) of a lattice soup, as 6 * volume in lattice units
// (1 / (ux uy uz) m^3; exact 128-bit integer), and the double nearest to the true volume.
__int128 six_volume_units(const TriangleSoup& soup, const Lattice& lattice = kLocalLattice);
double volume_from_six_units(__int128 six, const Lattice& lattice = kLocalLattice);

// Throws std::logic_error unless every grid cell's two triangles are counter-clockwise in plan
// (the surface is an embedded height field over its plan triangulation).
void check_plan_grid(const Grid& g, Diagonal diag, const char* what);
// Throws std::logic_error unless `upper` is strictly above `lower` at every grid position.
void check_stacked(const Grid& lower, const Grid& upper, const char* what);

// A layered model: `formations` solids between interfaces 0 (z = zmin) .. formations (z = zmax)
// over the local plan [0, lx] x [0, ly], optionally cut by an inclined fault
// x = fx + dip (z - fz) into a west (block 0) and an east (block 1) part per formation. Interface
// k of a block at local (x, y) is interface_z(block, k, x, y), for 0 < k < formations; interfaces
// may coincide on whole columns at one end of a block (a pinch-out) or everywhere (a formation
// absent from that block). Local coordinates; points are lattice.origin + local.
struct LayeredSpec {
  std::string kind;
  Lattice lattice;
  double lx = 0, ly = 0, zmin = 0, zmax = 0;
  double rows_per_column = 0.75;  // plan rows = round(rows_per_column * resolution)
  int formations = 0;
  std::vector<std::string> names;  // one per formation, bottom to top (materials 1..n)
  std::function<double(int block, int k, double x, double y)> interface_z;
  // Optional spacing of the plan grid: monotone maps of [0, 1] onto itself applied to the
  // regular (non-fan) columns and to the rows; empty = uniform spacing.
  std::function<double(double)> column_warp, row_warp;
  bool faulted = false;
  double fx = 0, fz = 0, dip = 0.5, fan_depth = 0;  // the fans pivot fan_depth below / above the box
  double west_pivot_z() const;
  double west_pivot_x() const;
  double east_pivot_z() const;
  double east_pivot_x() const;
};
GeneratedModel make_layered(const LayeredSpec& spec, int resolution);
// The local x of the vertical (non-fan) plan columns of block 0 (the west or only block).
std::vector<double> vertical_columns(const LayeredSpec& spec, int resolution);
// Exact triangle count of make_layered(spec, resolution), from one sampled row.
std::size_t layered_spec_triangles(const LayeredSpec& spec, int resolution);

// The "utm" kind (generate_utm.cpp): its layered spec for `layers` formations (0 = default).
LayeredSpec utm_spec(int layers, int resolution);

// Per-kind triangle counts (exact) and argument validation (InputError).
std::size_t dike_triangles(int resolution);
std::size_t layered_triangles(bool faulted, int layers, int resolution);
std::size_t geology_triangles(const std::string& kind, int layers, int resolution);
void check_arguments(int layers, int resolution);

// Throws std::logic_error unless every point is on the lattice and no triangle is degenerate
// (exact zero cross product); a generator bug, never a user error.
void check_lattice_soup(const TriangleSoup& soup, const Lattice& lattice = kLocalLattice);

// Writes every part with `write_part` (which returns its file name relative to `dir`) and the
// manifest `dir/manifest_name` listing them (see write_model); returns the manifest's path.
std::string write_manifest(const GeneratedModel& model, const std::string& dir, const std::string& manifest_name,
                           const std::function<std::string(const GeneratedPart&)>& write_part);

// Finishes a solid: exact volume of the parts, lattice check.
void finish_solid(GeneratedSolid& solid, const Lattice& lattice = kLocalLattice);

}  // namespace hulk::gen
