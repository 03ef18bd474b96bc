// Synthetic geological models for examples, tests and benchmarks: watertight, outward-oriented,
// float32-exact (every coordinate is exactly representable as float), with exact volumes.
#pragma once
#include <string>
#include <vector>

#include "hulk/geometry.hpp"
#include "hulk/stl.hpp"

namespace hulk {

struct GeneratedPart {
  std::string file;     // file name (no directory) the part is written to
  TriangleSoup soup;    // one closed shell, outward oriented
};

struct GeneratedSolid {
  std::string name;
  int material = 0;
  std::vector<GeneratedPart> parts;  // several closed parts may share one material
  double volume = 0;                 // exact enclosed volume (sum over parts)
};

struct GeneratedModel {
  std::string kind;  // "dike", "basin", "faulted"
  Box3 box;          // the model box; solids tile it (basin) or sit inside it (dike)
  int background_material = 0;
  std::vector<GeneratedSolid> solids;  // in priority order, materials 1..n
  std::size_t triangle_count() const;
};

// `resolution` is the number of grid intervals along x of the surfaces; triangle counts grow as
// resolution^2 (about 12 million at resolution ~1000 for the faulted basin).
GeneratedModel make_dike(int resolution);
GeneratedModel make_basin(int layers, int resolution);
GeneratedModel make_faulted(int layers, int resolution);

// Writes one STL per part into `dir` and `dir/model.json` (solids in order, material ids, names,
// files, exact volumes, box). Returns the manifest path.
std::string write_model(const GeneratedModel& model, const std::string& dir, StlFormat format);

}  // namespace hulk
