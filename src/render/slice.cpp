#include "hulk/render/slice.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>

#include "canvas.hpp"
#include "hulk/common/error.hpp"
#include "hulk/common/format.hpp"

namespace hulk::render {

using namespace detail;

namespace {

const char kAxisName[] = {'x', 'y', 'z'};

struct CellBox {
  Box3 box;
  bool is_box = true;  // its 8 corners are the corners of `box`
};

CellBox cell_box(const io::ReadMesh& m, std::size_t c) {
  CellBox b;
  for (int k = 0; k < 8; ++k) b.box.add(m.points[m.hex[8 * c + k]]);
  for (int k = 0; k < 8 && b.is_box; ++k) {
    const Vec3 p = m.points[m.hex[8 * c + k]];
    for (int a = 0; a < 3; ++a)
      if (p[a] != b.box.lo[a] && p[a] != b.box.hi[a]) b.is_box = false;
  }
  return b;
}

Box3 mesh_box(const io::ReadMesh& m) {
  Box3 box;
  for (std::uint64_t i : m.hex) box.add(m.points[i]);
  return box;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

Slice parse_slice(const std::string& text) {
  Slice s;
  const std::string bad = "--slice '" + text + "': expected x=VALUE, y=VALUE or z=VALUE";
  if (text.size() < 3 || text[1] != '=') throw InputError(bad);
  const char a = static_cast<char>(std::tolower(static_cast<unsigned char>(text[0])));
  if (a < 'x' || a > 'z') throw InputError(bad);
  s.axis = a - 'x';
  std::size_t used = 0;
  try {
    s.value = std::stod(text.substr(2), &used);
  } catch (...) {
    throw InputError(bad);
  }
  if (used != text.size() - 2 || !std::isfinite(s.value)) throw InputError(bad);
  return s;
}

Slice middle_slice(const io::ReadMesh& mesh, int axis) {
  const Box3 box = mesh_box(mesh);
  if (box.empty()) throw InputError(mesh.path + ": no hexahedra to slice");
  return {axis, 0.5 * (box.lo[axis] + box.hi[axis])};
}

std::array<double, 2> SliceDrawing::pixel(double u, double v) const {
  return {plot[0] + (u - u_range[0]) * pixels_per_unit, plot[1] + plot[3] - (v - v_range[0]) * pixels_per_unit};
}

SliceDrawing render_slice(const io::ReadMesh& mesh, const Slice& slice, const SliceOptions& opts,
                          const std::string& path) {
  SliceDrawing d;
  d.slice = slice;
  const int a = slice.axis;
  // Map view for z; otherwise the other horizontal axis across and z up.
  d.u_axis = a == 0 ? 1 : 0;
  d.v_axis = a == 2 ? 1 : 2;
  const Box3 box = mesh_box(mesh);
  const std::string plane = std::string(1, kAxisName[a]) + " = " + number(slice.value);
  if (box.empty()) throw InputError(mesh.path + ": no hexahedra to slice");
  if (slice.value < box.lo[a] || slice.value > box.hi[a])
    throw InputError(mesh.path + ": slice " + plane + " misses the mesh (" + kAxisName[a] + " from " +
                     number(box.lo[a]) + " to " + number(box.hi[a]) + ")");

  // Cells the plane cuts: half-open [lo, hi) so a plane on a face shows the cells above it once;
  // closed at the top of the mesh.
  std::vector<std::pair<Box3, std::int32_t>> cut;
  for (std::size_t c = 0; c < mesh.num_cells(); ++c) {
    const CellBox cb = cell_box(mesh, c);
    const bool top = cb.box.hi[a] == box.hi[a];
    if (cb.box.lo[a] <= slice.value && (slice.value < cb.box.hi[a] || (top && slice.value == cb.box.hi[a]))) {
      cut.push_back({cb.box, mesh.material[c]});
      if (!cb.is_box) ++d.not_boxes;
    }
  }
  d.cells_cut = cut.size();

  std::map<int, std::string> names;
  for (std::int32_t m : mesh.material) names.emplace(m, "");
  for (const auto& [id, name] : mesh.material_names)
    if (names.count(id)) names[id] = name;
  const std::map<int, Rgb> colour = material_colours(names);
  std::map<int, std::size_t> cut_count;
  for (const auto& [b, m] : cut) ++cut_count[m];

  Canvas cv(opts.image);
  const double W = cv.width(), H = cv.height();
  const double font = std::clamp(H / 55.0, 9.0, 16.0);
  double legend_w = 0;
  for (const auto& [id, name] : names)
    legend_w = std::max(legend_w, cv.text_width(std::to_string(id) + "  " + name, font));
  legend_w += 2.5 * font + 20;
  const double left = 5.5 * font, right = legend_w + 20, top = 3 * font, bottom = 6.5 * font;
  const double avail_w = W - left - right, avail_h = H - top - bottom;
  if (avail_w < 20 || avail_h < 20) throw InputError("image too small for the slice, its axes and legend");
  d.u_range = {box.lo[d.u_axis], box.hi[d.u_axis]};
  d.v_range = {box.lo[d.v_axis], box.hi[d.v_axis]};
  const double du = d.u_range[1] - d.u_range[0], dv = d.v_range[1] - d.v_range[0];
  d.pixels_per_unit = std::min(avail_w / du, avail_h / dv);  // equal scale on both axes
  d.plot = {left + (avail_w - du * d.pixels_per_unit) / 2, top + (avail_h - dv * d.pixels_per_unit) / 2,
            du * d.pixels_per_unit, dv * d.pixels_per_unit};

  cv.clip(d.plot[0], d.plot[1], d.plot[2], d.plot[3]);
  for (const auto& [b, m] : cut) {
    auto p0 = d.pixel(b.lo[d.u_axis], b.hi[d.v_axis]);
    auto p1 = d.pixel(b.hi[d.u_axis], b.lo[d.v_axis]);
    cv.fill_rect(p0[0], p0[1], p1[0] - p0[0], p1[1] - p0[1], colour.at(m));
  }
  const Rgb edge{60, 60, 60};
  for (const auto& [b, m] : cut) {
    auto p0 = d.pixel(b.lo[d.u_axis], b.hi[d.v_axis]);
    auto p1 = d.pixel(b.hi[d.u_axis], b.lo[d.v_axis]);
    if (std::min(p1[0] - p0[0], p1[1] - p0[1]) < opts.min_edge_pixels) continue;
    cv.stroke_rect(p0[0], p0[1], p1[0] - p0[0], p1[1] - p0[1], edge, 0.6);
    ++d.cells_outlined;
  }
  cv.unclip();
  cv.stroke_rect(d.plot[0], d.plot[1], d.plot[2], d.plot[3], {0, 0, 0}, 1);

  // Axes in model units.
  const Rgb black{0, 0, 0};
  const auto uticks = nice_ticks(d.u_range[0], d.u_range[1], std::max(2, static_cast<int>(d.plot[2] / (8 * font))));
  const double ustep = uticks.size() > 1 ? uticks[1] - uticks[0] : du;
  for (double t : uticks) {
    const double x = d.pixel(t, d.v_range[0])[0], y = d.plot[1] + d.plot[3];
    cv.line(x, y, x, y + 5, black, 1);
    cv.text(x, y + 7, tick_label(t, ustep), font, Align::Centre, VAlign::Top);
  }
  const auto vticks = nice_ticks(d.v_range[0], d.v_range[1], std::max(2, static_cast<int>(d.plot[3] / (4 * font))));
  const double vstep = vticks.size() > 1 ? vticks[1] - vticks[0] : dv;
  for (double t : vticks) {
    const double y = d.pixel(d.u_range[0], t)[1], x = d.plot[0];
    cv.line(x - 5, y, x, y, black, 1);
    cv.text(x - 7, y, tick_label(t, vstep), font, Align::Right, VAlign::Middle);
  }
  cv.text(d.plot[0] + d.plot[2] / 2, d.plot[1] + d.plot[3] + 2.4 * font, std::string(1, kAxisName[d.u_axis]), font,
          Align::Centre, VAlign::Top);
  cv.text(d.plot[0] - 4.6 * font, d.plot[1] + d.plot[3] / 2, std::string(1, kAxisName[d.v_axis]), font,
          Align::Centre, VAlign::Middle);
  const std::string title = opts.title.empty() ? mesh.path + ": slice " + plane : opts.title;
  cv.text(left, 1.8 * font, title + " (" + grouped(d.cells_cut) + " cells cut)", font * 1.1);

  // Scale bar under the x axis, at most a third of the plot width.
  d.scale_bar = nice_length(du / 3);
  const double bar_px = d.scale_bar * d.pixels_per_unit;
  const double by = d.plot[1] + d.plot[3] + 5 * font, bx = d.plot[0];
  cv.fill_rect(bx, by - 3, bar_px, 6, black);
  cv.line(bx, by - 7, bx, by + 7, black, 1);
  cv.line(bx + bar_px, by - 7, bx + bar_px, by + 7, black, 1);
  cv.text(bx + bar_px + 8, by, number(d.scale_bar) + " model units", font, Align::Left, VAlign::Middle);

  // Legend: one swatch per material of the mesh, cells cut in brackets.
  double ly = d.plot[1];
  const double lx = W - legend_w;
  cv.text(lx, ly + font, "material", font);
  ly += 1.8 * font;
  for (const auto& [id, name] : names) {
    LegendEntry e{id, name, colour.at(id), cut_count[id], {lx, ly, 2 * font, 1.3 * font}};
    cv.fill_rect(e.swatch[0], e.swatch[1], e.swatch[2], e.swatch[3], e.colour);
    cv.stroke_rect(e.swatch[0], e.swatch[1], e.swatch[2], e.swatch[3], black, 0.5);
    cv.text(lx + 2.5 * font, ly + 0.65 * font, std::to_string(id) + "  " + name, font, Align::Left, VAlign::Middle);
    d.legend.push_back(std::move(e));
    ly += 1.8 * font;
  }
  cv.save(path);
  return d;
}

}  // namespace hulk::render
