// Synthetic geological models for examples, tests and benchmarks: watertight, outward-oriented,
// float32-exact (every coordinate is exactly representable as float), with exact volumes.
//
// Geometry (metres; all coordinates on a dyadic lattice, x/y multiples of 2^-10, z of 2^-9):
// - dike: box [0,4000]^2 x [-4000,0]; one lens-shaped intrusion (elliptic plan 2800 x 1800 m,
//   rotated 30 degrees) whose top carries a narrow Gaussian spike (sigma 90 m, 1800 m high,
//   flanks up to ~85 degrees). The plan grid is a square grid mapped radially onto the ellipse.
// - basin: box [0,4000] x [0,3000] x [-2000,0]; `layers` formations between folded interfaces
//   (dome + sines), bottom z=-2000 and top z=0 planes, side walls on the box faces. Neighbouring
//   formations share the interface's vertices exactly; the formations tile the box.
// - faulted: the basin cut by an inclined normal fault x = 2000 + (z + 1000)/2 (dip 63.4 deg,
//   exact on the lattice); the west (hanging-wall) block is slipped down-dip by half a layer
//   thickness. Each formation is two closed parts ("_west", "_east") sharing one material.
//
// Triangles vs resolution r (exact formulas, see generated_triangle_count):
// - dike (r rounded up to even): 4 r^2 + 8 r                 r=64: 16,896    r=1732: 12,013,152
// - basin, L layers, ny = round(3r/4): L (4 r ny + 4 r + 4 ny) L=5: r=32: 16,480  r=40: 25,400
//                                                            r=893: 11,997,460
// - faulted, L layers: 2 L (4 c ny + 4 c + 4 ny) with c = round(500/h) + round(2000/h) columns
//   per block, h = 4000/r: about 1.25 x the basin.          L=5: r=40: 32,200  r=800: 12,044,000
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "hulk/common/geometry.hpp"
#include "hulk/surface_io/stl.hpp"

namespace hulk {

struct GeneratedPart {
  std::string file;     // file name (no directory) the part is written to
  TriangleSoup soup;    // one closed shell, outward oriented
};

struct GeneratedSolid {
  std::string name;
  int material = 0;
  std::vector<GeneratedPart> parts;  // several closed parts may share one material
  double volume = 0;                 // exact enclosed volume (sum over parts), nearest double
  std::vector<double> part_volumes;  // exact volume of each part, nearest double
};

struct GeneratedModel {
  std::string kind;  // one of kModelKinds
  Box3 box;          // the model box; solids tile it (basin) or sit inside it (dike)
  int background_material = 0;
  std::vector<GeneratedSolid> solids;  // in priority order, materials 1..n
  std::size_t triangle_count() const;
};

// `resolution` is the number of grid intervals along x of the surfaces (see the table above).
// Throws InputError on out-of-range arguments (resolution 4..20000, layers 1..40).
GeneratedModel make_dike(int resolution);
GeneratedModel make_basin(int layers, int resolution);
GeneratedModel make_faulted(int layers, int resolution);
// UTM-coordinate models with thin formations (see generate_geology.cpp): "thin" (wide flat,
// 9 formations 40-500 m thick by default), "pinchout" (7, one thinning to zero), "wedge" (9,
// faulted, a growth wedge in the hanging wall), "utm" (the real-export stand-in of issue 14, see
// generate_utm.cpp: 20 formations with slivers, pinch-outs, wedges, a fault, nearly flat
// interfaces and an uneven plan grid). `layers` 0 = the kind's default.
bool is_geology_kind(const std::string& kind);
GeneratedModel make_geology(const std::string& kind, int layers, int resolution);

inline constexpr const char* kModelKinds = "dike, basin, faulted, thin, pinchout, wedge, utm";
// Dispatch by kind name ("dike" ignores `layers`; 0 layers = the kind's default).
GeneratedModel make_model(const std::string& kind, int layers, int resolution);

// Exact triangle count of make_model(kind, layers, resolution), without building it.
std::size_t generated_triangle_count(const std::string& kind, int layers, int resolution);
// The resolution whose triangle count is nearest to `target` (clamped to the valid range).
int resolution_for_triangles(const std::string& kind, int layers, std::size_t target);

// Writes one STL per part into `dir` (created if missing) and `dir/model.json`:
//   {"hulk_model": 1, "kind": "basin", "box": [xmin,ymin,zmin,xmax,ymax,zmax],
//    "background_material": 0,
//    "solids": [{"name": "layer1", "material": 1, "files": ["layer1.stl"], "volume": V}, ...]}
// files relative to the manifest's directory, solids in priority order, doubles round-trip.
// Returns the manifest path.
std::string write_model(const GeneratedModel& model, const std::string& dir, StlFormat format);

// The same model as GOCAD files in `dir`: one TSurf per part (the STL name with .ts) with
// `dir/model_ts.json` (model.json pointing at them), and `dir/model.ml`, a Model3d with one
// REGION per part (NAME, or NAME_1, NAME_2, ... for several parts) and one LAYER per solid.
// Returns the .ml path.
std::string write_model_gocad(const GeneratedModel& model, const std::string& dir);

}  // namespace hulk
