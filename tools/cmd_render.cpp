// hulk-robust render: a cross-section of a mesh file as a PNG or SVG picture.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "hulk/io/read_mesh.hpp"
#include "hulk/render/slice.hpp"
#include "render_options.hpp"

namespace {

nlohmann::json drawing_json(const hulk::render::SliceDrawing& d, const std::string& mesh, const std::string& out) {
  const char axes[] = "xyz";
  nlohmann::json j = {{"mesh", mesh},
                      {"output", out},
                      {"axis", std::string(1, axes[d.slice.axis])},
                      {"value", d.slice.value},
                      {"u_axis", std::string(1, axes[d.u_axis])},
                      {"v_axis", std::string(1, axes[d.v_axis])},
                      {"u_range", d.u_range},
                      {"v_range", d.v_range},
                      {"plot_pixels", d.plot},
                      {"pixels_per_unit", d.pixels_per_unit},
                      {"cells_cut", d.cells_cut},
                      {"cells_outlined", d.cells_outlined},
                      {"not_boxes", d.not_boxes},
                      {"scale_bar", d.scale_bar}};
  j["legend"] = nlohmann::json::array();
  for (const auto& e : d.legend)
    j["legend"].push_back({{"material", e.material}, {"name", e.name}, {"colour", e.colour.hex()},
                           {"cells_cut", e.cells}, {"swatch_pixels", e.swatch}});
  return j;
}

hulk::cli::Registrar reg("render", 60, [](CLI::App& app) {
  app.description("Draw a cross-section of a mesh (.vtu/.vtk) coloured by material, as PNG or SVG");
  struct Args {
    std::string mesh, output, material_array;
    hulk::cli::RenderArgs render;
    bool json = false, quiet = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("mesh", a->mesh, "mesh file (.vtu or .vtk, as written by mesh)")->required();
  app.add_option("-o,--output", a->output, "picture to write (.png or .svg)")->required();
  a->render.add_slice_options(app);
  a->render.add_image_options(app);
  app.add_option("--material-array", a->material_array, "cell array holding the material (default MaterialIDs)");
  app.add_flag("--json", a->json, "print what was drawn as JSON (plot area in pixels and model units, legend)");
  app.add_flag("-q,--quiet", a->quiet, "print nothing");
  return [a]() {
    hulk::io::ReadMeshOptions ro;
    ro.material_array = a->material_array;
    const hulk::io::ReadMesh mesh = hulk::io::read_mesh(a->mesh, ro);
    const auto d = a->render.render(mesh, a->output);
    if (a->json) {
      std::cout << drawing_json(d, a->mesh, a->output).dump(2) << "\n";
    } else if (!a->quiet) {
      std::cout << a->render.summary(d, mesh, a->output);
    }
    return 0;
  };
});

}  // namespace
