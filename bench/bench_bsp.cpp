// BSP build cost versus input size (generated dike and faulted basin, every splitter order) and
// query throughput next to CGAL's Side_of_triangle_mesh on the same points, same process.
// Medians of repeated runs; thread CPU seconds, one core.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "hulk/bsp/bsp.hpp"
#include "hulk/common/malloc_huge_pages.hpp"
#include "hulk/generate/generate.hpp"
#include "hulk/soup/soup.hpp"

using namespace hulk;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using Oracle = CGAL::Side_of_triangle_mesh<Mesh, K>;

namespace {

// Thread CPU time: the machine is shared, wall time would measure the neighbours.
double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// One tree per closed part: parts of one material may touch (the faulted blocks share the fault
// face), so their union is not a simple closed surface.
std::vector<TriangleSoup> solids_of(const GeneratedModel& m) {
  std::vector<TriangleSoup> out;
  for (const auto& s : m.solids)
    for (const auto& p : s.parts) out.push_back(p.soup);
  return out;
}

std::vector<Vec3> uniform_points(const Box3& b, std::size_t n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vec3 e = b.extent();
  std::vector<Vec3> p(n);
  for (auto& q : p) q = {b.lo.x + u(g) * e.x, b.lo.y + u(g) * e.y, b.lo.z + u(g) * e.z};
  return p;
}

// Points on random triangles of the solids, moved off by up to `d` in a random direction.
std::vector<Vec3> near_points(const std::vector<TriangleSoup>& solids, std::size_t n, double d, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> p(n);
  for (auto& q : p) {
    const TriangleSoup& s = solids[g() % solids.size()];
    const Tri& t = s.triangles[g() % s.triangles.size()];
    double a = u(g), b = u(g);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    Vec3 x = s.points[t[0]] + a * (s.points[t[1]] - s.points[t[0]]) + b * (s.points[t[2]] - s.points[t[0]]);
    Vec3 r{u(g) - 0.5, u(g) - 0.5, u(g) - 0.5};
    q = x + (2 * d * u(g)) * r;
  }
  return p;
}

struct Built {
  double seconds = 0;
  std::size_t tris = 0, nodes = 0, free_splits = 0, cuts = 0, fallbacks = 0, max_depth = 0;
  double mean_depth = 0, mem_per_tri = 0, peak_per_tri = 0;
};

Built build_all(const std::vector<TriangleSoup>& solids, const BspOptions& opt, std::vector<BspTree>* keep) {
  Built b;
  double depth_w = 0;
  std::size_t leaves = 0, mem = 0, peak = 0;
  for (const auto& s : solids) {
    double c0 = cpu_now();
    BspTree t = BspTree::build(s, opt);
    b.seconds += cpu_now() - c0;
    const BspStats& st = t.stats();
    b.tris += st.triangles;
    b.nodes += st.nodes;
    b.free_splits += st.free_splits;
    b.cuts += st.split_fragments;
    b.fallbacks += st.exact_fallbacks;
    b.max_depth = std::max(b.max_depth, st.max_depth);
    depth_w += st.mean_leaf_depth * st.leaves;
    leaves += st.leaves;
    mem += st.memory_bytes;
    peak = std::max(peak, st.peak_transient_bytes);
    if (keep) keep->push_back(std::move(t));
  }
  b.mean_depth = leaves ? depth_w / leaves : 0;
  b.mem_per_tri = double(mem) / b.tris;
  b.peak_per_tri = double(peak) / double(std::max_element(solids.begin(), solids.end(), [](auto& x, auto& y) {
                                              return x.size() < y.size();
                                            })->size());
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  hulk::enable_malloc_huge_pages(argv);  // as the CLI does
  hulk::keep_freed_memory();
  CLI::App app{"BSP build and query benchmark"};
  std::vector<std::string> kinds{"dike", "faulted"};
  std::vector<double> targets{1e4, 3e4, 1e5, 3e5, 1e6, 2e6};
  std::vector<std::string> orders{"hybrid", "random", "input"};
  double slow_limit = 60;  // stop an order at the next size once a build took longer
  std::size_t nq = 1000000;
  std::vector<double> query_sizes{2e5, 1e6};
  int reps = 3, layers = 5;
  app.add_option("--kinds", kinds);
  app.add_option("--targets", targets, "triangle counts");
  app.add_option("--orders", orders);
  app.add_option("--slow-limit", slow_limit, "seconds; larger sizes skipped for an order after this");
  app.add_option("--queries", nq);
  app.add_option("--query-sizes", query_sizes, "triangle counts at which queries are compared");
  app.add_option("--repeats", reps);
  app.add_option("--layers", layers);
  CLI11_PARSE(app, argc, argv);

  std::printf("## build\n\n| model | triangles | order | build s | s per 1M tri | nodes | free splits | cuts | mean leaf depth | max depth | exact fallbacks | tree B/tri | peak transient B/tri |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::string> query_rows;
  for (const std::string& kind : kinds) {
    std::map<std::string, bool> stopped;
    for (double target : targets) {
      int res = resolution_for_triangles(kind, layers, static_cast<std::size_t>(target));
      GeneratedModel model = make_model(kind, layers, res);
      std::vector<TriangleSoup> solids = solids_of(model);
      bool do_query = std::find_if(query_sizes.begin(), query_sizes.end(), [&](double q) {
                        return std::abs(q - target) < 0.01 * q;
                      }) != query_sizes.end();
      for (const std::string& oname : orders) {
        if (stopped[oname]) continue;
        BspOptions opt;
        opt.order = parse_bsp_order(oname);
        std::vector<double> secs;
        Built b;
        int r_here = oname == "hybrid" ? reps : 1;
        for (int r = 0; r < r_here; ++r) {
          b = build_all(solids, opt, nullptr);
          secs.push_back(b.seconds);
        }
        double s = median(secs);
        std::printf("| %s | %zu | %s | %.3f | %.2f | %zu | %zu | %zu | %.1f | %zu | %zu | %.1f | %.1f |\n", kind.c_str(), b.tris,
                    oname.c_str(), s, s / (b.tris / 1e6), b.nodes, b.free_splits, b.cuts, b.mean_depth, b.max_depth,
                    b.fallbacks, b.mem_per_tri, b.peak_per_tri);
        std::fflush(stdout);
        if (s > slow_limit) stopped[oname] = true;
      }
      if (!do_query) continue;
      // Query throughput: hybrid BSP vs Side_of_triangle_mesh (AABB trees built before timing).
      std::vector<BspTree> trees;
      build_all(solids, BspOptions{}, &trees);
      std::vector<Mesh> meshes(solids.size());
      std::vector<std::unique_ptr<Oracle>> oracles;
      for (std::size_t i = 0; i < solids.size(); ++i) {
        std::vector<Mesh::Vertex_index> v;
        for (const auto& p : solids[i].points) v.push_back(meshes[i].add_vertex(K::Point_3(p.x, p.y, p.z)));
        for (const auto& t : solids[i].triangles) meshes[i].add_face(v[t[0]], v[t[1]], v[t[2]]);
        oracles.push_back(std::make_unique<Oracle>(meshes[i]));
        (*oracles.back())(K::Point_3(0, 0, 0));  // forces the AABB tree build outside the timing
      }
      Box3 box = model.box;
      double d = 0.005 * box.max_extent();
      std::pair<const char*, std::vector<Vec3>> sets[] = {{"uniform", uniform_points(box, nq, 11)},
                                                          {"near surface", near_points(solids, nq, d, 12)}};
      for (auto& [name, pts] : sets) {
        std::vector<double> tb, tc;
        std::size_t mism = 0, visited = 0;
        for (int r = 0; r < reps; ++r) {
          std::vector<Side> a(pts.size()), c(pts.size());
          double t0 = cpu_now();
          for (std::size_t i = 0; i < pts.size(); ++i) {
            Side s = Side::Outside;
            for (const auto& t : trees) {
              s = t.side(pts[i]);
              if (s != Side::Outside) break;
            }
            a[i] = s;
          }
          tb.push_back(cpu_now() - t0);
          t0 = cpu_now();
          for (std::size_t i = 0; i < pts.size(); ++i) {
            Side s = Side::Outside;
            for (const auto& o : oracles) {
              auto x = (*o)(K::Point_3(pts[i].x, pts[i].y, pts[i].z));
              s = x == CGAL::ON_BOUNDED_SIDE ? Side::Inside : (x == CGAL::ON_BOUNDARY ? Side::OnBoundary : Side::Outside);
              if (s != Side::Outside) break;
            }
            c[i] = s;
          }
          tc.push_back(cpu_now() - t0);
          if (r == 0)
            for (std::size_t i = 0; i < pts.size(); ++i) mism += a[i] != c[i];
        }
        for (std::size_t i = 0; i < std::min<std::size_t>(pts.size(), 100000); ++i)
          for (const auto& t : trees) visited += t.query_nodes_visited(pts[i]);
        double mb = median(tb), mc = median(tc);
        char row[512];
        std::snprintf(row, sizeof row, "| %s | %zu | %zu | %s | %.0f | %.0f | %.2fx | %.1f | %zu |", kind.c_str(),
                      solids.size(), trees.empty() ? 0 : static_cast<std::size_t>(model.triangle_count()), name,
                      pts.size() / mb, pts.size() / mc, mc / mb,
                      double(visited) / std::min<std::size_t>(pts.size(), 100000), mism);
        query_rows.push_back(row);
        std::fprintf(stderr, "%s\n", row);
      }
    }
  }
  std::printf("\n## queries (hybrid BSP vs CGAL Side_of_triangle_mesh, one tree per closed part, parts in order, first non-outside answer wins)\n\n");
  std::printf("| model | parts | triangles | points | BSP queries/s | CGAL queries/s | speed-up | BSP nodes/query | mismatches |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& r : query_rows) std::printf("%s\n", r.c_str());
  return 0;
}
