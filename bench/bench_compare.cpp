// Compare and digest timings on big generated forests (no mesher): two ~N-cell adaptive meshes
// differing in a few places, in forest order and shuffled, plus the VTU read path.
//   bench_compare [--cells 10000000] [--files] [--dir /tmp]
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <random>

#include "hulk/compare/compare.hpp"
#include "hulk/compare/digest.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/vtu.hpp"

using namespace hulk;

namespace {

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"compare/digest benchmark"};
  std::size_t cells = 10000000;
  bool files = false;
  std::string dir = "/tmp";
  app.add_option("--cells", cells, "approximate cells per mesh");
  app.add_flag("--files", files, "also write both as VTU and time read + compare");
  app.add_option("--dir", dir, "where --files writes");
  CLI11_PARSE(app, argc, argv);

  // Uniform grid of roots refined where a sphere shell passes: about `cells` leaves.
  auto t = std::chrono::steady_clock::now();
  const int n = std::max(2, int(std::cbrt(double(cells) / 8)));
  Forest f = Forest(Box3{{0, 0, 0}, {1000, 1000, 1000}}, n, n, n, 10).refined_all(1);
  std::vector<std::int8_t> flags(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec3 p = f.centre(i);
    flags[i] = std::abs(std::hypot(p.x - 500, p.y - 500, p.z - 500) - 300) < 20 ? kRefine : kKeep;
  }
  Forest g = f.adapt(flags);
  std::vector<std::int32_t> mf(f.size()), mg(g.size());
  for (std::size_t i = 0; i < f.size(); ++i) mf[i] = f.centre(i).z < 400 ? 1 : 2;
  for (std::size_t i = 0; i < g.size(); ++i) mg[i] = g.centre(i).z < 400 ? 1 : 2;
  for (std::size_t i = 0; i < g.size(); i += 100003) mg[i] = 3;
  HexMesh a(f, mf), b(g, mg);
  std::printf("meshes: %zu and %zu cells (built in %.1f s)\n", a.num_cells(), b.num_cells(), since(t));

  t = std::chrono::steady_clock::now();
  CellBoxes ca = cell_boxes(a, "a"), cb = cell_boxes(b, "b");
  std::printf("cell boxes from HexMesh: %.2f s\n", since(t));
  CompareResult r = compare_cells(ca, cb);
  std::printf("compare (forest order): %.2f s, %s, matched %zu, level diff %d, material cells %zu\n",
              r.seconds, r.identical ? "identical" : "different", r.matched, r.max_level_difference,
              r.material_changed.cells);
  CompareResult s = compare_cells(ca, ca);
  std::printf("compare A with itself: %.2f s, %s\n", s.seconds, s.identical ? "identical" : "different");

  std::mt19937 rng(1);
  std::vector<std::size_t> perm(cb.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  CellBoxes sb = cb;
  for (std::size_t i = 0; i < perm.size(); ++i) sb.box[i] = cb.box[perm[i]], sb.material[i] = cb.material[perm[i]];
  CompareResult q = compare_cells(ca, sb);
  std::printf("compare (B shuffled): %.2f s, matched %zu\n", q.seconds, q.matched);

  t = std::chrono::steady_clock::now();
  nlohmann::json d = cells_digest(cb);
  std::printf("digest: %.2f s (%s)\n", since(t), d["hash"].get<std::string>().c_str());
  t = std::chrono::steady_clock::now();
  nlohmann::json e = cells_digest(sb);
  std::printf("digest shuffled: %.2f s (%s)\n", since(t), e["hash"].get<std::string>().c_str());

  if (files) {
    const std::string pa = dir + "/bench_compare_a.vtu", pb = dir + "/bench_compare_b.vtu";
    io::WriteOptions zo;
    zo.compress = true;
    zo.threads = 2;
    t = std::chrono::steady_clock::now();
    io::write_vtu(pa, a);
    io::write_vtu(pb, b, zo);
    std::printf("wrote %s (raw) and %s (zlib): %.1f s\n", pa.c_str(), pb.c_str(), since(t));
    t = std::chrono::steady_clock::now();
    CellBoxes fa = read_cell_boxes(pa);
    const double ta = since(t);
    t = std::chrono::steady_clock::now();
    CellBoxes fb = read_cell_boxes(pb);
    const double tb = since(t);
    CompareResult w = compare_cells(fa, fb);
    std::printf("read raw %.2f s, read zlib %.2f s, compare %.2f s, total %.2f s\n", ta, tb, w.seconds, ta + tb + w.seconds);
    std::remove(pa.c_str());
    std::remove(pb.c_str());
  }
  return 0;
}
