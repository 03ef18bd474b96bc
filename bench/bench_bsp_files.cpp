// BSP build cost on given STL files (real exports, bench/realdata_models.py upsamplings): per file
// the build time (median of repeats; wall, and CPU of the whole process), seconds per million
// triangles, nodes, free splits, cuts, depth, and the exact-fallback rate of every predicate.
//
//   bench_bsp_files FILE.stl... [--threads N] [--repeats R] [--markdown]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include "hulk/bsp/bsp.hpp"
#include "hulk/common/malloc_huge_pages.hpp"
#include "hulk/surface_io/stl.hpp"

using namespace hulk;

namespace {

double process_cpu() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}
std::string rate(const PredicateCount& c) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%zu / %zu (%.3f%%)", c.fallbacks, c.calls,
                c.calls ? 100.0 * double(c.fallbacks) / double(c.calls) : 0.0);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  hulk::enable_malloc_huge_pages(argv);  // as the CLI does
  hulk::keep_freed_memory();
  CLI::App app{"BSP build on STL files"};
  std::vector<std::string> files;
  unsigned threads = 1;
  int reps = 3;
  app.add_option("files", files, "binary or ASCII STL files, each one closed solid")->required();
  app.add_option("--threads", threads, "build threads per tree");
  app.add_option("--repeats", reps);
  BspOptions opt;
  app.add_option("--candidates", opt.candidates, "splitter candidates scored per node (heuristic experiments)");
  app.add_option("--free-split-threshold", opt.free_split_threshold, "free splits above this many fragments");
  CLI11_PARSE(app, argc, argv);

  std::printf("| file | triangles | threads | build s (wall) | CPU s | s per 1M tri (wall) | nodes | free splits | cuts | "
              "split vertices | mean leaf depth | max depth | orient3d fallbacks | edge-point fallbacks | three-plane fallbacks |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& f : files) {
    TriangleSoup soup = read_stl(f);
    opt.threads = threads;
    std::vector<double> wall, cpu;
    BspStats st;
    for (int r = 0; r < reps; ++r) {
      double c0 = process_cpu();
      auto t0 = std::chrono::steady_clock::now();
      BspTree t = BspTree::build(soup, opt);
      wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      cpu.push_back(process_cpu() - c0);
      st = t.stats();
    }
    double w = median(wall);
    std::string name = f.substr(f.find_last_of('/') + 1);
    std::printf("| %s | %zu | %u | %.3f | %.3f | %.2f | %zu | %zu | %zu | %zu | %.1f | %zu | %s | %s | %s |\n", name.c_str(),
                st.triangles, threads, w, median(cpu), w / (double(st.triangles) / 1e6), st.nodes, st.free_splits,
                st.split_fragments, st.split_vertices, st.mean_leaf_depth, st.max_depth, rate(st.point_predicates).c_str(),
                rate(st.edge_predicates).c_str(), rate(st.three_plane_predicates).c_str());
    std::fflush(stdout);
  }
  return 0;
}
