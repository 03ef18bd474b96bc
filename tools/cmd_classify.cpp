// hulk-robust classify: the exact point-in-model reference. Writes x,y,z,material,where only.
#include <charconv>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "hulk/common/error.hpp"
#include "hulk/common/read_file.hpp"
#include "hulk/io/read_points.hpp"
#include "hulk/model/model.hpp"
#include "hulk/common/parallel.hpp"
#include "model_options.hpp"

namespace {

void append_number(std::string& out, double v) {
  char buf[32];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  out.append(buf, p);
}

hulk::cli::Registrar reg("classify", 20, [](CLI::App& app) {
  app.description("Classify points exactly: writes x,y,z,material,where (inside|boundary|outside) per point");
  auto args = std::make_shared<hulk::cli::ModelArgs>();
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto threads = std::make_shared<unsigned>(0);
  args->add_to(app);
  app.add_option("inputs", *inputs, "[MODEL] POINTS (MODEL: .json, .ml or a directory of surfaces; (CSV x,y,z or whitespace separated; - for stdin)")
      ->required()->expected(1, 2);
  app.add_option("--threads", *threads, "worker threads (default: all cores)");
  return [=]() {
    std::string manifest = inputs->size() == 2 ? (*inputs)[0] : "";
    std::string points_path = inputs->back();
    hulk::ModelOptions mo = args->model_options(hulk::resolve_threads(*threads), false);
    hulk::ModelSpec spec = args->spec(manifest);
    args->print_notes(spec);
    hulk::Model model = hulk::Model::load(spec, mo);
    args->print_repairs(model);
    std::vector<hulk::Vec3> pts;
    if (points_path == "-") {
      std::ostringstream all;
      all << std::cin.rdbuf();
      pts = hulk::io::parse_points(all.str(), "<stdin>");
    } else {
      pts = hulk::io::parse_points(hulk::read_regular_file(points_path, "points file"), points_path);
    }
    std::vector<hulk::Classification> cls(pts.size());
    hulk::parallel_for(pts.size(), mo.threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) cls[i] = model.classify(pts[i]);
    });
    std::string out;
    out.reserve(1 << 20);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        append_number(out, pts[i][k]);
        out += ',';
      }
      out += std::to_string(cls[i].material);
      out += cls[i].where == hulk::Side::Inside ? ",inside\n"
             : cls[i].where == hulk::Side::OnBoundary ? ",boundary\n" : ",outside\n";
      if (out.size() > (1 << 20)) {
        std::fwrite(out.data(), 1, out.size(), stdout);
        out.clear();
      }
    }
    std::fwrite(out.data(), 1, out.size(), stdout);
    return std::fflush(stdout) == 0 ? 0 : 1;
  };
});

}  // namespace
