// Internals shared by the generator sources (src/generate*.cpp); not part of the public API.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "hulk/generate/generate.hpp"

namespace hulk::gen {

// Every coordinate lies on a dyadic lattice: x, y on multiples of 2^-10, z on multiples of 2^-9
// (so that z/2 lands on the x lattice: the inclined fault x = xf + (z - z0)/2 stays exact).
// With |x|, |y|, |z| < 4096 every lattice value needs at most 22 significant bits: it is a
// float32, and volumes can be summed exactly in 128-bit integers (units of 2^-10).
constexpr double kUnitsPerMetre = 1024.0;
constexpr double kMaxAbsCoord = 4096.0;
inline double snap_xy(double v) { return std::nearbyint(v * 1024.0) / 1024.0; }
inline double snap_z(double v) { return std::nearbyint(v * 512.0) / 512.0; }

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

// One closed shell: `bot` and `top` grids of equal shape, top strictly above bottom at every
// grid position, closed by four ladders of wall triangles between their boundary rows/columns.
// Outward orientation assumes the (column, row) plan parametrisation is right-handed.
TriangleSoup make_shell(const std::string& name, const Grid& bot, const Grid& top, Diagonal diag);

// Triangles of a shell with nc x nr grids (no degenerate cells).
inline std::size_t shell_triangles(std::size_t nc, std::size_t nr) {
  return 4 * (nc - 1) * (nr - 1) + 4 * (nc - 1) + 4 * (nr - 1);
}

// Exact enclosed volume (divergence theorem) of a lattice soup, as 6 * volume in units of
// 2^-30 m^3 (exact 128-bit integer), and the double nearest to the true volume.
__int128 six_volume_units(const TriangleSoup& soup);
double volume_from_six_units(__int128 six);

// Throws std::logic_error unless every grid cell's two triangles are counter-clockwise in plan
// (the surface is an embedded height field over its plan triangulation).
void check_plan_grid(const Grid& g, Diagonal diag, const char* what);
// Throws std::logic_error unless `upper` is strictly above `lower` at every grid position.
void check_stacked(const Grid& lower, const Grid& upper, const char* what);

// Per-kind triangle counts (exact) and argument validation (InputError).
std::size_t dike_triangles(int resolution);
std::size_t layered_triangles(bool faulted, int layers, int resolution);
void check_arguments(int layers, int resolution);

// Throws std::logic_error unless every point is on the lattice and no triangle is degenerate
// (exact zero cross product); a generator bug, never a user error.
void check_lattice_soup(const TriangleSoup& soup);

// Finishes a solid: exact volume of the parts, lattice check.
void finish_solid(GeneratedSolid& solid);

}  // namespace hulk::gen
