// Cross-section of a hexahedral mesh by an axis-aligned plane, drawn as an image: cells
// coloured by material, a legend with the material names, axes in model units, a scale bar,
// and cell edges where cells are large enough to see. Reads a mesh file's contents only.
#pragma once
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "hulk/io/read_mesh.hpp"
#include "hulk/render/image.hpp"

namespace hulk::render {

struct Slice {
  int axis = 1;  // 0 x, 1 y, 2 z: the plane is {axis = value}
  double value = 0;
};
// "x=VALUE", "y=VALUE" or "z=VALUE"; throws InputError otherwise.
Slice parse_slice(const std::string& text);
// Mid-plane of the mesh's bounding box across `axis`.
Slice middle_slice(const io::ReadMesh& mesh, int axis);

struct SliceOptions {
  ImageOptions image;
  double min_edge_pixels = 6;  // outline a cell when both its sides are at least this long
  std::string title;           // default: "MESH: slice y = VALUE"
};

struct LegendEntry {
  int material = 0;
  std::string name;
  Rgb colour;
  std::size_t cells = 0;               // cells of this material the plane cuts
  std::array<double, 4> swatch{};      // x, y, width, height in pixels
};

// What was drawn, for the command's summary and for tests to find model points in the image.
struct SliceDrawing {
  Slice slice;
  int u_axis = 0, v_axis = 2;          // model axes drawn horizontally (right) and vertically (up)
  std::array<double, 2> u_range{}, v_range{};  // model extent of the drawn area
  std::array<double, 4> plot{};        // its pixel rectangle: x, y, width, height
  double pixels_per_unit = 0;
  std::size_t cells_cut = 0, cells_outlined = 0;
  std::size_t not_boxes = 0;           // hexahedra that are not axis-aligned boxes (drawn as their boxes)
  double scale_bar = 0;                // model length of the scale bar
  std::vector<LegendEntry> legend;     // by material id
  // Pixel position of a model point of the plane (u, v along u_axis, v_axis).
  std::array<double, 2> pixel(double u, double v) const;
};

// Draws and writes the image; throws InputError when the plane misses the mesh.
SliceDrawing render_slice(const io::ReadMesh& mesh, const Slice& slice, const SliceOptions& opts,
                          const std::string& path);

}  // namespace hulk::render
