// hulk-gen: writes the synthetic example models (dike, basin, faulted) as STL + model.json.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

#include "hulk/common/error.hpp"
#include "hulk/generate/generate.hpp"

namespace {

const char* kDescription =
    "Writes a synthetic geological model: watertight, outward-oriented STL solids whose\n"
    "coordinates are all exact float32 values, plus DIR/model.json (solids in priority order,\n"
    "materials, files, exact volumes, box).\n"
    "  dike     one intrusion (lens with a narrow steep spike) in a box of host rock\n"
    "  basin    LAYERS folded formations tiling the box, shared interface vertices\n"
    "  faulted  the basin cut by an inclined normal fault; every formation has two parts\n"
    "  thin     UTM coordinates, 40 x 16 x 4 km, formations 40-500 m thick (default 9)\n"
    "  pinchout like thin, one formation thinning to zero mid-model (default 7)\n"
    "  wedge    like thin, faulted, a growth wedge only in the hanging wall (default 9)\n"
    "  utm      real-export stand-in: 20 formations (slivers of 2.5-8 m, pinch-outs, growth\n"
    "           wedges), a fault, nearly flat upper interfaces, uneven long-thin plan cells;\n"
    "           vertices at the box's coarsest float32 spacing (use -t 1e5, 1e6, 1.2e7)\n"
    "Triangles vs resolution r (L layers, ny = round(3r/4)):\n"
    "  dike     4r^2 + 8r (r rounded up to even)   r=64: 16,896       r=1732: 12,013,152\n"
    "  basin    L(4 r ny + 4r + 4ny)               L=5 r=32: 16,480   r=893: 11,997,460\n"
    "  faulted  about 1.25 x basin                 L=5 r=40: 32,200   r=800: 12,044,000\n"
    "Use --target-triangles T to pick the resolution nearest to T triangles.";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{kDescription, "hulk-gen"};
  std::string kind, dir;
  int resolution = 0, layers = 0;
  std::size_t target = 0;
  bool ascii = false, count_only = false, gocad = false;
  app.add_option("kind", kind, "dike | basin | faulted | thin | pinchout | wedge | utm")
      ->required()
      ->check(CLI::IsMember({"dike", "basin", "faulted", "thin", "pinchout", "wedge", "utm"}));
  app.add_option("-r,--resolution", resolution, "grid intervals along x (default: dike 64, basin 40, faulted 40)");
  auto* layers_opt =
      app.add_option("-l,--layers", layers, "formations (default: basin/faulted 5, thin/wedge 9, pinchout 7, utm 20)");
  app.add_option("-t,--target-triangles", target, "choose the resolution nearest to this many triangles");
  app.add_flag("--ascii", ascii, "write ASCII STL (default binary)");
  app.add_flag("--gocad", gocad,
               "also write DIR/model.ml (GOCAD Model3d: one REGION per part, one LAYER per solid) and one "
               "GOCAD TSurf (.ts) per part with DIR/model_ts.json");
  app.add_flag("--count", count_only, "only print the resolution and its triangle count, write nothing");
  app.add_option("-o,--output", dir, "output directory (created)");
  CLI11_PARSE(app, argc, argv);
  try {
    // 0 means "the kind's default" inside the library; a user who writes it gets the range.
    if (layers_opt->count() > 0 && layers < 1)
      throw hulk::InputError("layers " + std::to_string(layers) + " out of range 1..40");
    if (target > 0) {
      if (resolution > 0) throw hulk::InputError("give --resolution or --target-triangles, not both");
      resolution = hulk::resolution_for_triangles(kind, layers, target);
    }
    if (resolution == 0) resolution = kind == "dike" ? 64 : hulk::is_geology_kind(kind) ? 48 : 40;
    std::size_t expected = hulk::generated_triangle_count(kind, layers, resolution);
    if (count_only) {
      std::printf("%s layers=%d resolution=%d triangles=%zu\n", kind.c_str(), layers, resolution, expected);
      return 0;
    }
    if (dir.empty()) throw hulk::InputError("missing -o DIR");
    auto t0 = std::chrono::steady_clock::now();
    hulk::GeneratedModel model = hulk::make_model(kind, layers, resolution);
    auto t1 = std::chrono::steady_clock::now();
    std::string manifest =
        hulk::write_model(model, dir, ascii ? hulk::StlFormat::Ascii : hulk::StlFormat::Binary);
    if (gocad) manifest += ", " + hulk::write_model_gocad(model, dir);
    auto t2 = std::chrono::steady_clock::now();
    for (const auto& s : model.solids) {
      std::size_t tris = 0;
      for (const auto& p : s.parts) tris += p.soup.size();
      std::printf("%-12s material %2d  parts %zu  triangles %10zu  volume %.17g\n", s.name.c_str(),
                  s.material, s.parts.size(), tris, s.volume);
    }
    using sec = std::chrono::duration<double>;
    std::printf("%s resolution %d: %zu triangles total; generated in %.2f s, written in %.2f s -> %s\n",
                kind.c_str(), resolution, model.triangle_count(), sec(t1 - t0).count(),
                sec(t2 - t1).count(), manifest.c_str());
    if (model.triangle_count() != expected) {
      std::fprintf(stderr, "hulk-gen: internal error: expected %zu triangles\n", expected);
      return 1;
    }
    return 0;
  } catch (const hulk::InputError& e) {
    std::fprintf(stderr, "hulk-gen: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hulk-gen: %s\n", e.what());
    return 1;
  }
}
