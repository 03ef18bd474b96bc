#include "hulk/mesh/auto_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace hulk {

std::map<int, double> formation_thickness(const Model& model) {
  std::map<int, double> volume, area;
  for (const Solid& s : model.solids()) {
    volume[s.material] += s.volume;
    for (const SolidPart& p : s.parts) area[s.material] += soup_area(p.soup());
  }
  std::map<int, double> t;
  for (const auto& [m, a] : area)
    if (a > 0 && volume[m] > 0) t[m] = 2 * volume[m] / a;
  return t;
}

GridChoice automatic_roots(const Box3& box, const Model& model, const std::map<int, double>& thickness,
                           std::size_t cells, int R, int levels, std::size_t max_cells) {
  const Vec3 e = box.extent();
  int thin = 0;
  for (int i = 1; i < 3; ++i)
    if (e[i] < e[thin]) thin = i;
  const int a = (thin + 1) % 3, b = (thin + 2) % 3;

  int thinnest = -1;
  std::vector<double> ts;
  for (const auto& [m, t] : thickness) {
    ts.push_back(t);
    if (thinnest < 0 || t < thickness.at(thinnest)) thinnest = m;
  }
  std::sort(ts.begin(), ts.end());
  const double median = ts.empty() ? 0 : ts[ts.size() / 2];
  // Layered: several formations, typically thinner than half the box's thin extent.
  const bool layered = ts.size() >= 2 && median < 0.5 * e[thin];
  const double aspect = layered ? std::clamp(std::sqrt(e[a] * e[b]) / e[thin], 1.0, 8.0) : 1.0;

  // Background cell: horizontal edge aspect x dz, vertical dz, about `cells` of them.
  const double box_volume = e.x * e.y * e.z;
  auto dz_for = [&](double n) { return std::cbrt(box_volume / (aspect * aspect * n)); };
  double n = static_cast<double>(cells);
  double dz = dz_for(n);
  const double scale = std::ldexp(1.0, levels);  // background edge / finest edge
  constexpr double kCellsAcross = 4;
  std::string why;
  if (thinnest >= 0) {
    const double want = thickness.at(thinnest) * scale / kCellsAcross;
    if (dz > want) {
      const double need = box_volume / (aspect * aspect * want * want * want);
      const double cap = max_cells ? static_cast<double>(max_cells) / 8 : need;
      n = std::min(need, std::max(n, cap));
      dz = dz_for(n);
      why = n < need ? " (capped at max-cells / 8)" : " (more background cells for the thinnest formation)";
    }
  }
  GridChoice g;
  Vec3 size{};
  size[thin] = dz * std::ldexp(1.0, R);
  size[a] = size[b] = aspect * size[thin];
  for (int i = 0; i < 3; ++i) g.roots[i] = std::max(1, static_cast<int>(std::lround(e[i] / size[i])));

  char buf[512];
  const char axis[] = {'x', 'y', 'z'};
  const double bg_dz = e[thin] / (g.roots[thin] << R);
  const double fine_dz = bg_dz / scale;
  if (thinnest >= 0) {
    auto nm = model.material_names().find(thinnest);
    std::snprintf(buf, sizeof buf,
                  "auto grid: %s, thinnest formation '%s' %.4g thick (2 x volume / area); cells %.2g:1 "
                  "flat along %c%s; background d%c %.4g, finest possible %.4g (level %d) = %.1f cells across it",
                  layered ? "layered model" : "not layered", nm == model.material_names().end() ? "?" : nm->second.c_str(),
                  thickness.at(thinnest), aspect, axis[thin], why.c_str(), axis[thin], bg_dz, fine_dz, R + levels,
                  thickness.at(thinnest) / fine_dz);
  } else {
    std::snprintf(buf, sizeof buf, "auto grid: no formation volumes; near-cubic cells");
  }
  g.reason = buf;
  return g;
}

}  // namespace hulk
