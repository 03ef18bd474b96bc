// Binary STL read speed on a 1-million-triangle surface: median MB/s over repeated reads,
// next to a plain fread of the same file as the same-process baseline.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "hulk/surface_io/stl.hpp"

using namespace hulk;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  int n = argc > 1 ? std::stoi(argv[1]) : 707;  // 2*n*n triangles: 707 -> ~1.0M
  int reps = argc > 2 ? std::stoi(argv[2]) : 7;
  std::string path = (std::filesystem::temp_directory_path() / "hulk_bench_stl.stl").string();
  {
    TriangleSoup soup;
    soup.name = "bench";
    std::vector<Vec3> corners;
    corners.reserve(6ull * n * n);
    auto z = [&](int i, int j) { return static_cast<double>(static_cast<float>(std::sin(i * 0.05) * std::cos(j * 0.07))); };
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        Vec3 a{double(i), double(j), z(i, j)}, b{double(i + 1), double(j), z(i + 1, j)};
        Vec3 c{double(i + 1), double(j + 1), z(i + 1, j + 1)}, d{double(i), double(j + 1), z(i, j + 1)};
        corners.insert(corners.end(), {a, b, c, a, c, d});
      }
    weld_into(soup, corners);
    write_stl(path, soup, StlFormat::Binary);
  }
  double mb = std::filesystem::file_size(path) / 1e6;
  std::vector<double> read_s, raw_s;
  std::size_t tris = 0, verts = 0;
  for (int r = 0; r < reps; ++r) {
    auto t0 = Clock::now();
    std::FILE* f = std::fopen(path.c_str(), "rb");
    std::string buf(std::filesystem::file_size(path), '\0');
    if (std::fread(buf.data(), 1, buf.size(), f) != buf.size()) return 1;
    std::fclose(f);
    auto t1 = Clock::now();
    TriangleSoup soup = read_stl(path);
    auto t2 = Clock::now();
    tris = soup.triangles.size();
    verts = soup.points.size();
    raw_s.push_back(std::chrono::duration<double>(t1 - t0).count());
    read_s.push_back(std::chrono::duration<double>(t2 - t1).count());
  }
  auto median = [](std::vector<double> v) { std::sort(v.begin(), v.end()); return v[v.size() / 2]; };
  double m = median(read_s), raw = median(raw_s);
  std::printf("file: %.1f MB, %zu triangles, %zu welded vertices, %d runs\n", mb, tris, verts, reps);
  std::printf("read_stl (parse + weld): median %.3f s = %.0f MB/s (%.1f M triangles/s)\n", m, mb / m, tris / m / 1e6);
  std::printf("plain fread baseline:    median %.3f s = %.0f MB/s; read_stl/fread time ratio %.1f\n", raw, mb / raw, m / raw);
  std::filesystem::remove(path);
  return 0;
}
