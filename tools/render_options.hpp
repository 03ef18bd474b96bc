// Picture options shared by `render` and `mesh --render`: slice plane, size, format, edges.
#pragma once
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "hulk/render/slice.hpp"

namespace hulk::cli {

struct RenderArgs {
  std::string slice, size, format;
  double min_edge_pixels = 6;

  void add_slice_options(CLI::App& app, const std::string& prefix = "") {
    app.add_option("--" + prefix + "slice", slice, "plane x=VALUE, y=VALUE or z=VALUE (default: y through the middle)");
    app.add_option("--" + prefix + "min-edge-px", min_edge_pixels,
                   "draw the edges of cells at least this many pixels wide")
        ->capture_default_str();
  }
  void add_image_options(CLI::App& app, const std::string& prefix = "") {
    app.add_option("--" + prefix + "size", size, "image size WxH in pixels (default " + render::size_text(render::ImageOptions{}) + ")");
    app.add_option("--" + prefix + "format", format, "png or svg (default: from the extension)")
        ->check(CLI::IsMember({"png", "svg"}));
  }
  render::ImageOptions image(const std::string& path) const {
    render::ImageOptions o;
    if (!size.empty()) render::parse_size(size, o);
    o.format = render::resolve_format(path, format);
    return o;
  }
  render::SliceDrawing render(const io::ReadMesh& mesh, const std::string& path) const {
    render::SliceOptions so;
    so.image = image(path);
    so.min_edge_pixels = min_edge_pixels;
    const render::Slice s = slice.empty() ? render::middle_slice(mesh, 1) : render::parse_slice(slice);
    return render::render_slice(mesh, s, so, path);
  }
  // What was drawn, for a person: plane, cell counts, plot area, legend.
  std::string summary(const render::SliceDrawing& d, const io::ReadMesh& mesh, const std::string& path) const {
    const char axes[] = "xyz";
    char buf[512];
    std::string out;
    std::snprintf(buf, sizeof buf, "slice %c = %g of %s: %zu of %zu cells cut, %zu outlined (those at least %g pixels wide)\n",
                  axes[d.slice.axis], d.slice.value, mesh.path.c_str(), d.cells_cut, mesh.num_cells(),
                  d.cells_outlined, min_edge_pixels);
    out += buf;
    std::snprintf(buf, sizeof buf,
                  "plot area: pixels x %.0f..%.0f, y %.0f..%.0f = %c %g..%g, %c %g..%g (%.4g pixels per model unit); "
                  "scale bar %g\n",
                  d.plot[0], d.plot[0] + d.plot[2], d.plot[1], d.plot[1] + d.plot[3], axes[d.u_axis], d.u_range[0],
                  d.u_range[1], axes[d.v_axis], d.v_range[0], d.v_range[1], d.pixels_per_unit, d.scale_bar);
    out += buf;
    if (d.not_boxes)
      out += "warning: " + std::to_string(d.not_boxes) +
             " cut cells are not axis-aligned boxes; each is drawn as its bounding box\n";
    out += "material  colour   cells cut  name\n";
    for (const auto& e : d.legend) {
      std::snprintf(buf, sizeof buf, "%8d  %s %10zu  %s\n", e.material, e.colour.hex().c_str(), e.cells, e.name.c_str());
      out += buf;
    }
    out += "wrote " + path + "\n";
    return out;
  }
};

}  // namespace hulk::cli
