// hulk-robust mesh: solids in, adaptive hex mesh out (the paper's Algorithm 1), with its report.
#include <chrono>
#include <exception>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "commands.hpp"
#include "hulk/bsp/bsp.hpp"
#include "hulk/compare/digest.hpp"
#include "hulk/common/error.hpp"
#include "hulk/hexmesh/conforming.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/output_check.hpp"
#include "hulk/io/writer.hpp"
#include "hulk/mesh/mesher.hpp"
#include "hulk/model/model.hpp"
#include "hulk/common/parallel.hpp"
#include "hulk/mesh/report.hpp"
#include "model_options.hpp"

namespace {

struct MeshArgs {
  hulk::cli::ModelArgs model;
  std::string manifest;
  std::vector<std::string> outputs;
  std::string report_path, digest_path;
  std::string box, grid, balance = "vertex", strategy = "paper";
  hulk::MeshOptions mesh;
  bool drop_background = false, quiet = false, zlib = false, no_material_sidesets = false;
  bool conforming = false;
  std::string format, grdecl_keyword = "SATNUM", command_line, vtk_legacy = "4.2";
};

std::array<int, 3> parse_grid(const std::string& g) {
  std::array<int, 3> n{};
  if (std::sscanf(g.c_str(), "%dx%dx%d", &n[0], &n[1], &n[2]) != 3 || n[0] < 1 || n[1] < 1 || n[2] < 1)
    throw hulk::InputError("--grid '" + g + "': expected NXxNYxNZ with positive counts");
  return n;
}

// Manifest "options" fill in what the command line did not set.
void apply_manifest_options(const nlohmann::json& o, CLI::App& app, MeshArgs& a) {
  auto unset = [&](const char* opt) { return app.count(opt) == 0; };
  try {
    if (o.contains("cycles") && unset("--cycles")) a.mesh.cycles = o["cycles"].get<int>();
    if (o.contains("cells") && unset("--cells")) a.mesh.cells = o["cells"].get<std::size_t>();
    if (o.contains("grid") && unset("--grid")) a.grid = o["grid"].get<std::string>();
    if (o.contains("initial_refinement") && unset("--initial-refinement"))
      a.mesh.initial_refinement = o["initial_refinement"].get<int>();
    if (o.contains("max_cells") && unset("--max-cells")) a.mesh.max_cells = o["max_cells"].get<std::size_t>();
    if (o.contains("eps_factor") && unset("--eps-factor")) a.mesh.eps_factor = o["eps_factor"].get<double>();
    if (o.contains("max_level") && unset("--max-level")) a.mesh.max_level = o["max_level"].get<int>();
    if (o.contains("balance") && unset("--balance")) a.balance = o["balance"].get<std::string>();
    if (o.contains("strategy") && unset("--strategy")) a.strategy = o["strategy"].get<std::string>();
    if (o.contains("drop_background") && unset("--drop-background"))
      a.drop_background = o["drop_background"].get<bool>();
    if (o.contains("conforming") && unset("--conforming")) a.conforming = o["conforming"].get<bool>();
  } catch (const nlohmann::json::exception& e) {
    throw hulk::InputError(a.manifest + ": bad \"options\": " + e.what());
  }
  if (a.balance != "vertex" && a.balance != "face") throw hulk::InputError("balance must be vertex or face");
  if (a.strategy != "paper" && a.strategy != "uniform") throw hulk::InputError("strategy must be paper or uniform");
}

// What the options make, for the output checks: structured when no cycle adapts the grid (the
// uniform strategy never coarsens, so a finest level at the initial refinement keeps it so).
hulk::io::MeshKind mesh_kind(const MeshArgs& a) {
  hulk::io::MeshKind k;
  const int r = a.mesh.initial_refinement;
  k.structured = a.mesh.cycles == 0 ||
                 (a.mesh.strategy == hulk::Strategy::Uniform && a.mesh.max_level >= 0 && a.mesh.max_level <= r);
  k.all_leaves = !a.drop_background;
  k.balance = a.mesh.balance;
  return k;
}

// Writes every output even when one fails. Returns null, or one error (of the first failure's
// kind) naming each failed output and the ones written, for the caller to throw at the end.
template <class Mesh>
std::exception_ptr write_outputs(const std::vector<std::string>& outputs, const Mesh& mesh,
                                 const hulk::io::WriteOptions& wo, std::vector<std::string>& written) {
  std::vector<std::string> failed;
  std::exception_ptr first;
  for (const auto& o : outputs) {
    try {
      hulk::io::write_mesh(o, mesh, wo);
      written.push_back(o);
    } catch (const std::exception& e) {
      if (!first) first = std::current_exception();
      failed.push_back(o + " (" + hulk::io::format_name(hulk::io::resolve_format(o, wo)) + "): " + e.what());
    }
  }
  if (!first) return nullptr;
  std::string msg = std::to_string(failed.size()) + " of " + std::to_string(outputs.size()) +
                    " outputs not written:";
  for (const auto& f : failed) msg += "\n  " + f;
  msg += "\n  written:";
  for (const auto& w : written) msg += " " + w;
  if (written.empty()) msg += " none";
  try {
    std::rethrow_exception(first);
  } catch (const hulk::InputError&) {
    return std::make_exception_ptr(hulk::InputError(msg));
  } catch (const hulk::ModelError&) {
    return std::make_exception_ptr(hulk::ModelError(msg));
  } catch (...) {
    return std::make_exception_ptr(std::runtime_error(msg));
  }
}

// Temporary file + rename, like the meshes: a failed run leaves no half-written JSON.
void write_json(const std::string& path, const nlohmann::json& j) {
  std::string tmp = path + ".tmp-hulk";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) throw hulk::InputError(path + ": cannot write");
  }
  std::rename(tmp.c_str(), path.c_str());
}

int run_mesh(CLI::App& app, MeshArgs& a) {
  hulk::ModelSpec spec = a.model.spec(a.manifest);
  if (!a.quiet) a.model.print_notes(spec);
  apply_manifest_options(spec.options, app, a);
  if (a.outputs.empty()) throw hulk::InputError("no output: give -o OUT.vtu (or another format)");
  hulk::io::WriteOptions wo;
  wo.compress = a.zlib;
  wo.command_line = a.command_line;
  wo.material_sidesets = !a.no_material_sidesets;
  wo.grdecl_keyword = a.grdecl_keyword;
  wo.vtk_ascii_3 = a.vtk_legacy == "3.0";
  if (!a.format.empty()) wo.format = hulk::io::format_from_name(a.format);
  for (const auto& o : a.outputs) {  // reject unknown formats and refused combinations before meshing
    const hulk::io::Format f = hulk::io::resolve_format(o, wo);
    if (a.conforming && !hulk::io::accepts_conforming(f))
      throw hulk::InputError("--conforming: output '" + o + "' is " + hulk::io::format_name(f) +
                             ", which takes the hex mesh with its level jumps as they are (its readers "
                             "handle them); --conforming writes vtu, vtk, exodus, gmsh");
  }
  if (a.conforming && !a.digest_path.empty())
    throw hulk::InputError("--digest describes the hex mesh; it cannot be combined with --conforming");
  if (!a.box.empty()) spec.box = hulk::parse_box(a.box);
  if (!a.grid.empty()) a.mesh.grid = parse_grid(a.grid);
  a.mesh.balance = a.balance == "face" ? hulk::Balance::Face : hulk::Balance::Vertex;
  a.mesh.strategy = a.strategy == "uniform" ? hulk::Strategy::Uniform : hulk::Strategy::Paper;
  // Every output is checked before the solids are read, so a bad -o costs no meshing time.
  hulk::io::check_outputs(a.outputs, wo, mesh_kind(a));
  for (const std::string* p : {&a.report_path, &a.digest_path})
    if (!p->empty()) hulk::io::check_output_file(*p);
  a.mesh.threads = hulk::resolve_threads(a.mesh.threads);

  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  auto t_load = Clock::now();
  hulk::Model model = hulk::Model::load(spec, a.model.model_options(a.mesh.threads, true));
  double load_s = seconds(t_load);
  if (!a.quiet) a.model.print_repairs(model);
  if (spec.box) a.mesh.box = *spec.box;

  auto progress = [&](const hulk::CycleReport& r) {
    if (!a.quiet) std::cerr << hulk::progress_line(r) << std::endl;
  };
  auto t_mesh = Clock::now();
  hulk::MeshResult result = hulk::run_mesher(model, a.mesh, progress);
  double mesh_s = seconds(t_mesh);
  auto t_write = Clock::now();

  std::vector<std::uint8_t> keep;
  if (a.drop_background) {
    keep.resize(result.material.size());
    for (std::size_t n = 0; n < keep.size(); ++n) keep[n] = result.material[n] != model.background();
  }
  std::vector<hulk::Material> names;
  for (const auto& [id, name] : model.material_names()) names.push_back({id, name});
  hulk::HexMesh mesh(std::move(result.forest), result.material, keep, std::move(names));
  wo.threads = static_cast<int>(a.mesh.threads);
  std::optional<hulk::ConformingMesh> conforming;
  if (a.conforming) conforming = hulk::make_conforming(mesh, a.mesh.threads);
  std::vector<std::string> written;
  const std::exception_ptr write_error = conforming ? write_outputs(a.outputs, *conforming, wo, written)
                                                    : write_outputs(a.outputs, mesh, wo, written);
  double write_s = seconds(t_write);
  const std::size_t written_cells = conforming ? conforming->num_cells() : mesh.num_cells();
  const std::size_t written_nodes = conforming ? conforming->num_nodes() : mesh.num_nodes();
  std::size_t triangles = 0, bsp_nodes = 0;
  for (const auto& s : model.solids())
    for (const auto& p : s.parts) {
      triangles += p.soup.size();
      bsp_nodes += p.bsp->stats().nodes;
    }
  if (!a.digest_path.empty()) write_json(a.digest_path, hulk::mesh_digest(mesh));
  if (!a.report_path.empty()) {
    nlohmann::json j = hulk::report_json(result);
    j["outputs"] = a.outputs;
    j["written_cells"] = written_cells;
    j["written_nodes"] = written_nodes;
    if (conforming) j["conforming"] = hulk::conforming_json(conforming->stats());
    j["input_triangles"] = triangles;
    j["bsp_nodes"] = bsp_nodes;
    j["threads"] = a.mesh.threads;
    j["kernel"] = hulk::kernel_name();
    j["timing"] = {{"load_repair_build", load_s}, {"mesh", mesh_s}, {"write", write_s}};
    j["solids"] = nlohmann::json::array();
    for (const auto& s : model.solids()) {
      double bsp_s = 0;
      for (const auto& p : s.parts) bsp_s += p.bsp->stats().build_seconds;
      nlohmann::json js = {{"name", s.name}, {"material", s.material}, {"parts", s.parts.size()},
                           {"triangles", s.triangles()}, {"bsp_build_seconds", bsp_s}};
      if (s.repair) {
        js["repair_seconds"] = s.repair->seconds_repair;
        js["check_seconds"] = s.repair->seconds_check;
        js["repair_changed"] = s.repair->changed();
      }
      j["solids"].push_back(js);
    }
    write_json(a.report_path, j);
  }
  if (!a.quiet) {
    std::cout << hulk::format_report(result);
    if (conforming) std::cout << "\n" << hulk::format_conforming(conforming->stats());
    std::cout << "\nwrote " << written_cells << (conforming ? " elements, " : " cells, ") << written_nodes << " nodes:";
    for (const auto& o : written) std::cout << " " << o;
    std::printf("\n%zu input triangles, %zu BSP nodes; time: read+repair+build %.2f s, cycles %.2f s, write %.2f s\n",
                triangles, bsp_nodes, load_s, mesh_s, write_s);
  }
  if (write_error) std::rethrow_exception(write_error);
  return 0;
}

hulk::cli::Registrar reg("mesh", 10, [](CLI::App& app) {
  app.description("Mesh the solids into an adaptive hexahedral mesh (HULK refinement cycles)");
  auto a = std::make_shared<MeshArgs>();
  a->mesh.threads = 0;  // all cores unless --threads
  a->model.add_to(app);
  app.add_option("model", a->manifest,
                 "the model instead of --solid options: manifest (JSON), GOCAD Model3d (.ml) or a directory of "
                 "surface files");
  app.add_option("-o,--output", a->outputs,
                 "output mesh, may repeat; format by extension: .vtu .vtk .exo/.e (Exodus II) .uge (PFLOTRAN) "
                 "MESH/.tough (TOUGH) .msh (Gmsh 4.1) .mfem/.mesh (MFEM) .grdecl (Eclipse) .dealii (deal.II hierarchy)")
      ->allow_extra_args(false);
  app.add_option("--format", a->format,
                 "format for every -o, overriding the extension: vtu vtk exodus pflotran tough gmsh gmsh-binary mfem grdecl dealii");
  app.add_option("--grdecl-keyword", a->grdecl_keyword, "GRDECL keyword holding the material id (default SATNUM)");
  app.add_flag("--no-material-sidesets", a->no_material_sidesets, "Exodus: no side sets between touching materials");
  app.add_option("--vtk-legacy", a->vtk_legacy,
                 "legacy VTK variant: 4.2 (binary, default) or 3.0 (ASCII, read by deal.II's GridIn::read_vtk)")
      ->check(CLI::IsMember({"4.2", "3.0"}));
  app.add_option("--report", a->report_path, "write the per-cycle quality figures as JSON");
  app.add_option("--digest", a->digest_path,
                 "write the mesh digest (JSON, as `hulk-robust digest` gives for the written mesh)");
  app.add_option("--box", a->box, "domain box xmin,ymin,zmin,xmax,ymax,zmax (default: the solids' bounding box)");
  app.add_option("--grid", a->grid, "background grid NXxNYxNZ");
  app.add_option("--cells", a->mesh.cells, "background cell count when no --grid (default 32768)");
  app.add_option("--initial-refinement", a->mesh.initial_refinement,
                 "roots = background grid coarsened R times, refined back before cycle 0 (default 2)");
  app.add_option("--cycles", a->mesh.cycles, "refinement cycles (default 4)");
  app.add_option("--max-cells", a->mesh.max_cells, "stop before a cycle would exceed this many cells");
  app.add_option("--eps-factor", a->mesh.eps_factor, "eps = factor x max box extent (default 0.005)");
  app.add_option("--max-level", a->mesh.max_level, "finest refinement level (default R + cycles)");
  app.add_option("--balance", a->balance, "2:1 balance across vertices (default) or faces only")
      ->check(CLI::IsMember({"vertex", "face"}));
  app.add_option("--strategy", a->strategy, "paper (default) or uniform (refine all interface cells)")
      ->check(CLI::IsMember({"paper", "uniform"}));
  app.add_option("--threads", a->mesh.threads, "worker threads (default: all cores)");
  app.add_flag("--drop-background", a->drop_background, "leave cells of the background material out");
  app.add_flag("--conforming", a->conforming,
               "conforming hex-dominant output: cells with hanging nodes split into pyramids and "
               "tetrahedra (vtu, vtk, exodus, gmsh only)");
  app.add_flag("--zlib", a->zlib, "zlib-compress VTU data arrays");
  app.add_flag("-q,--quiet", a->quiet, "no progress lines and no final table");
  return [a, &app]() {
    a->command_line = hulk::cli::command_line();
    return run_mesh(app, *a);
  };
});

}  // namespace
