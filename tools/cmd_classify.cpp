// hulk-robust classify: the exact point-in-model reference. Writes x,y,z,material,where only.
#include <charconv>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "hulk/common/error.hpp"
#include "hulk/model/model.hpp"
#include "hulk/common/parallel.hpp"
#include "model_options.hpp"

namespace {

std::vector<hulk::Vec3> read_points(std::istream& in, const std::string& name) {
  std::vector<hulk::Vec3> pts;
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    std::size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] == '#') continue;
    double v[3];
    const char* p = line.data();
    const char* end = line.data() + line.size();
    for (int k = 0; k < 3; ++k) {
      while (p < end && *p == ' ') ++p;
      auto [q, ec] = std::from_chars(p, end, v[k]);
      if (ec != std::errc() || (q < end && *q != ' ') || !std::isfinite(v[k])) {
        if (pts.empty() && lineno == 1) goto next_line;  // a header line such as "x,y,z"
        throw hulk::InputError(name + ":" + std::to_string(lineno) + ": expected three finite numbers x,y,z");
      }
      p = q;
    }
    while (p < end && *p == ' ') ++p;
    if (p != end) throw hulk::InputError(name + ":" + std::to_string(lineno) + ": more than three values");
    pts.push_back({v[0], v[1], v[2]});
  next_line:;
  }
  return pts;
}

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
      pts = read_points(std::cin, "<stdin>");
    } else {
      std::ifstream in(points_path);
      if (!in) throw hulk::InputError(points_path + ": cannot open points file");
      pts = read_points(in, points_path);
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
