// Shared fixtures for the writer tests: hand-made adaptive forests with materials (no mesher),
// file helpers and a python runner for independent readers.
#pragma once
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "hulk/hexmesh/hexmesh.hpp"

namespace iotest {

namespace fs = std::filesystem;
using namespace hulk;

inline fs::path work_dir(const std::string& name) {
  fs::path d = fs::path(HULK_BINARY_DIR) / name;
  fs::create_directories(d);
  return d;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::size_t temp_files(const fs::path& dir) {
  std::size_t n = 0;
  for (auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++n;
  return n;
}

// Adaptive forest refined around a sphere of radius 6 at (3, 14, 1), with random extra refinement
// and coarsening (deterministic for a seed).
inline Forest sample_forest(int cycles = 3, std::uint32_t seed = 17) {
  std::mt19937 rng(seed);
  Forest f = Forest(Box3{{-10, 5, -3}, {20, 25, 7}}, 3, 2, 1, 8).refined_all(1);
  std::uniform_real_distribution<double> u(0, 1);
  for (int c = 0; c < cycles; ++c) {
    std::vector<std::int8_t> flags(f.size(), kKeep);
    for (std::size_t i = 0; i < f.size(); ++i) {
      Vec3 p = f.centre(i);
      const double r = std::hypot(p.x - 3, p.y - 14, p.z - 1);
      if (std::abs(r - 6) < 3 || u(rng) < 0.05) flags[i] = kRefine;
      else if (u(rng) < 0.5) flags[i] = kCoarsen;
    }
    f = f.adapt(flags);
  }
  return f;
}

// The sample forest in a layered box; materials 1 (lower), 2 (sphere), 3 (upper),
// optionally dropping material 3 (like --drop-background).
inline HexMesh sample_mesh(bool drop, int cycles = 3, std::uint32_t seed = 17) {
  Forest f = sample_forest(cycles, seed);
  std::vector<std::int32_t> mat(f.size());
  std::vector<std::uint8_t> keep(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    Vec3 p = f.centre(i);
    mat[i] = std::hypot(p.x - 3, p.y - 14, p.z - 1) < 6 ? 2 : (p.z < 2 ? 1 : 3);
    keep[i] = mat[i] != 3;
  }
  return HexMesh(f, mat, drop ? std::span<const std::uint8_t>(keep) : std::span<const std::uint8_t>(),
                 {{1, "lower layer"}, {2, "sphere"}, {3, "upper_layer_with_a_name_longer_than_32_chars"}});
}

// A plain structured grid (all cells at level `level`), materials by layer in z.
inline HexMesh structured_mesh(int nx, int ny, int nz, int level, Box3 box = {{0, 0, 0}, {3, 2, 1}}) {
  Forest f = Forest(box, nx, ny, nz, std::max(level, 1)).refined_all(level);
  std::vector<std::int32_t> mat(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    Vec3 p = f.centre(i);
    mat[i] = p.z < box.lo.z + 0.4 * (box.hi.z - box.lo.z) ? 4 : 7;
  }
  return HexMesh(f, mat, {}, {{4, "sand"}, {7, "clay"}});
}

// Runs /usr/bin/python3 on `script` with the given arguments; returns the JSON it writes to the
// last argument. Fails the test with python's stderr on error.
inline nlohmann::json run_python(const fs::path& dir, const std::string& name, const char* script,
                                 const std::string& args, const fs::path& out) {
  fs::path py = dir / name;
  {
    std::ofstream s(py);
    s << script;
  }
  fs::remove(out);
  const std::string err = out.string() + ".err";
  std::string cmd = "/usr/bin/python3 " + py.string() + " " + args + " " + out.string() + " 2>" + err;
  if (std::system(cmd.c_str()) != 0) {
    std::string msg = slurp(err);
    throw std::runtime_error("python reader failed: " + cmd + "\n" + msg);
  }
  std::ifstream in(out);
  return nlohmann::json::parse(in);
}

// Total surface of all cells (each cell's six faces).
inline double total_cell_surface(const HexMesh& m) {
  double s = 0;
  for (std::size_t c = 0; c < m.num_cells(); ++c)
    for (int f = 0; f < 6; ++f) s += m.face_area(c, f);
  return s;
}

}  // namespace iotest
