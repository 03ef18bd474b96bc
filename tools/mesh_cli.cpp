// The mesh command's options and the work around the cycles, shared by both mesh CLIs.
#include "mesh_cli.hpp"
#include "hulk/common/malloc_huge_pages.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <iostream>
#include <optional>
#include <sstream>

#include "hulk/bsp/bsp.hpp"
#include "hulk/common/atomic_file.hpp"
#include "hulk/common/error.hpp"
#include "hulk/common/format.hpp"
#include "hulk/common/json_number.hpp"
#include "hulk/common/parallel.hpp"
#include "hulk/compare/digest.hpp"
#include "hulk/hexmesh/conforming.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/output_check.hpp"
#include "hulk/io/read_mesh.hpp"
#include "hulk/mesh/report.hpp"

namespace hulk::cli {
namespace {

// A default as the user would type it (0.005, 1, 10).
std::string shortest(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

std::string threads_default(unsigned threads) { return threads ? std::to_string(threads) : "all cores"; }

// The BSP figures of a solid's trees, summed over its parts: size, cuts, depth, and per
// build-time predicate its calls and the exact fallbacks the floating-point filter left.
nlohmann::json bsp_json(const hulk::Solid& s) {
  std::size_t nodes = 0, free_splits = 0, cuts = 0, split_vertices = 0, max_depth = 0, leaves = 0, tasks = 0;
  double depth_sum = 0;
  hulk::PredicateCount point, edge, three;
  for (const auto& p : s.parts) {
    const hulk::BspStats& st = p.bsp().stats();
    nodes += st.nodes;
    free_splits += st.free_splits;
    cuts += st.split_fragments;
    split_vertices += st.split_vertices;
    max_depth = std::max(max_depth, st.max_depth);
    leaves += st.leaves;
    depth_sum += st.mean_leaf_depth * static_cast<double>(st.leaves);
    tasks += st.subtree_tasks;
    point += st.point_predicates;
    edge += st.edge_predicates;
    three += st.three_plane_predicates;
  }
  auto pred = [](const hulk::PredicateCount& c) {
    return nlohmann::json{{"calls", c.calls}, {"exact_fallbacks", c.fallbacks}};
  };
  return {{"nodes", nodes}, {"free_splits", free_splits}, {"cut_fragments", cuts}, {"split_vertices", split_vertices},
          {"max_depth", max_depth}, {"mean_leaf_depth", leaves ? depth_sum / static_cast<double>(leaves) : 0.0},
          {"subtree_tasks", tasks}, {"point_predicates", pred(point)}, {"edge_point_predicates", pred(edge)},
          {"three_plane_predicates", pred(three)}};
}

// Command-line settings kept as text (grid, enums) into the options, then the manifest's
// "options" for whatever the command line did not set.
void resolve_mesh_options(const hulk::ModelSpec& spec, CLI::App& app, MeshArgs& a) {
  if (!a.grid.empty()) a.mesh.grid = hulk::parse_grid(a.grid);
  a.mesh.balance = hulk::balance_from_name(a.balance);
  a.mesh.strategy = hulk::strategy_from_name(a.strategy);
  hulk::apply_mesh_options(spec.options, a.mesh, a.manifest,
                           [&](std::string_view key) { return app.count(hulk::option_flag(key)) > 0; });
  a.mesh.threads = hulk::resolve_threads(a.mesh.threads);
}

// "8G", "512M", "1.5T" (binary units) or plain bytes.
std::size_t parse_memory(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  std::string unit = end ? std::string(end) : "";
  double scale = 1;
  if (unit == "K" || unit == "KB" || unit == "KiB") scale = 1024.0;
  else if (unit == "M" || unit == "MB" || unit == "MiB") scale = 1024.0 * 1024;
  else if (unit == "G" || unit == "GB" || unit == "GiB") scale = 1024.0 * 1024 * 1024;
  else if (unit == "T" || unit == "TB" || unit == "TiB") scale = 1024.0 * 1024 * 1024 * 1024;
  else if (!unit.empty()) scale = -1;
  if (end == text.c_str() || scale < 0 || !(v > 0) || !(v * scale < 1.8e19))
    throw hulk::InputError("--max-memory '" + text + "': expected a size such as 8G, 512M or a byte count");
  return static_cast<std::size_t>(v * scale);
}

// What the options make, for the output checks: structured when no cycle adapts the grid (the
// uniform strategy never coarsens, so a finest level at the initial refinement keeps it so).
hulk::io::MeshKind mesh_kind(const MeshArgs& a) {
  hulk::io::MeshKind k;
  const int r = a.mesh.initial_refinement;
  k.structured = a.mesh.cycles == 0 ||
                 (a.mesh.strategy == hulk::Strategy::Uniform && a.mesh.max_level >= 0 && a.mesh.max_level <= r);
  k.all_leaves = !a.mesh.drop_background;
  k.balance = a.mesh.balance;
  return k;
}

// Writes every output even when one fails. Returns null, or one error (of the first failure's
// kind) naming each failed output and the ones written, for the caller to throw at the end.
template <class Mesh>
std::exception_ptr write_outputs(const std::vector<std::string>& outputs, const Mesh& mesh,
                                 const hulk::io::WriteOptions& wo, std::vector<std::string>& written,
                                 hulk::Progress& progress) {
  std::vector<std::string> failed;
  std::exception_ptr first;
  for (const auto& o : outputs) {
    try {
      progress.begin("writing " + o, 0);
      hulk::io::write_mesh(o, mesh, wo);
      progress.end(hulk::grouped(mesh.num_cells()) + " cells");
      written.push_back(o);
    } catch (const std::exception& e) {
      progress.end("FAILED");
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
  } catch (const hulk::OutputError&) {
    return std::make_exception_ptr(hulk::OutputError(msg));
  } catch (...) {
    return std::make_exception_ptr(std::runtime_error(msg));
  }
}

void write_json(const std::string& path, const nlohmann::json& j) {
  hulk::write_file_atomically(path, j.dump(2) + "\n");
}

}  // namespace

void add_mesh_options(CLI::App& app, MeshArgs* a) {
  const hulk::MeshOptions defaults;  // the help texts quote the library's defaults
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
  app.add_option("--grdecl-keyword", a->grdecl_keyword, "GRDECL keyword holding the material id")
      ->capture_default_str();
  app.add_flag("--no-material-sidesets", a->no_material_sidesets, "Exodus: no side sets between touching materials");
  app.add_option("--vtk-legacy", a->vtk_legacy,
                 "legacy VTK variant: 4.2 (binary, default) or 3.0 (ASCII, read by deal.II's GridIn::read_vtk)")
      ->check(CLI::IsMember({"4.2", "3.0"}));
  app.add_option("--report", a->report_path, "write the per-cycle quality figures as JSON");
  app.add_option("--digest", a->digest_path,
                 "write the mesh digest (JSON, as `hulk-robust digest` gives for the written mesh)");
  app.add_option("--box", a->box, "domain box xmin,ymin,zmin,xmax,ymax,zmax (default: the solids' bounding box)");
  app.add_option("--grid", a->grid, "background grid NXxNYxNZ");
  app.add_option("--cells", a->mesh.cells,
                 "background cell count, near-cubic cells (default " + std::to_string(hulk::kDefaultBackgroundCells) +
                     "; adaptive: chosen from the formations' thickness, flat cells in layered models)");
  app.add_option("--initial-refinement", a->mesh.initial_refinement,
                 "roots = background grid coarsened R times, refined back before cycle 0 (default " +
                     std::to_string(defaults.initial_refinement) + ")");
  app.add_option("--cycles", a->mesh.cycles, "refinement cycles at most (default " + std::to_string(hulk::kAdaptiveDefaultCycles) + " adaptive, " +
                     std::to_string(hulk::kPaperDefaultCycles) + " paper/uniform)");
  app.add_option("--max-cells", a->mesh.max_cells,
                 "cell budget: adaptive refines the largest errors first within it (default " +
                     std::to_string(hulk::kAdaptiveDefaultMaxCells) +
                     "); paper/uniform stop before a cycle would exceed it (default none)");
  app.add_option("--tolerance", a->mesh.targets.tolerance_percent,
                 "adaptive target: every formation's |volume deviation| in % (default " +
                     shortest(defaults.targets.tolerance_percent) + ")");
  app.add_option("--misassigned", a->mesh.targets.misassigned_percent,
                 "adaptive target: every formation's estimated misassigned volume in % of it (default " +
                     shortest(defaults.targets.misassigned_percent) + ")");
  app.add_option("--misassigned-mean", a->mesh.targets.mean_misassigned_percent,
                 "adaptive target: also the mean of that figure over the formations (default none)");
  app.add_option("--samples", a->mesh.samples_per_axis,
                 "misassigned-volume estimate: N^3 exact samples per cell a surface meets (default " +
                     std::to_string(defaults.samples_per_axis) + ")")
      ->check(CLI::Range(1, 16));
  auto* sample = app.add_option("--distance-sample", a->mesh.distance_sample,
                                 "report distances: with more interface cells to search in a cycle (beyond the unchanged "
                                 "ones), search a deterministic sample of N or 1/64 of them, whichever is more, and "
                                 "estimate the mean (default " +
                                     std::to_string(defaults.distance_sample) + ", 0: all)");
  app.add_flag_callback("--exact-distances", [a] { a->mesh.distance_sample = 0; },
                        "report distances: search every interface cell (exact mean and max every cycle)")
      ->excludes(sample);
  app.add_flag("--strict", a->strict, "exit 1 when a formation is out of target or has no cells");
  app.add_option("--eps-factor", a->mesh.eps_factor, "eps = factor x max box extent (default " + shortest(defaults.eps_factor) + ")");
  app.add_option("--max-level", a->mesh.max_level, "finest refinement level (default R + cycles)");
  app.add_option("--balance", a->balance, "2:1 balance across vertices (default) or faces only")
      ->check(CLI::IsMember({"vertex", "face"}));
  app.add_option("--strategy", a->strategy,
                 "adaptive (default: error-driven, to --tolerance/--misassigned), paper (Algorithm 1) or "
                 "uniform (refine all interface cells)")
      ->check(CLI::IsMember({"adaptive", "paper", "uniform"}));
  app.add_option("--threads", a->mesh.threads, "worker threads (default: " + threads_default(a->mesh.threads) + ")");
  app.add_option("--max-memory", a->max_memory,
                 "refuse a run whose predicted peak memory exceeds this (8G, 512M; default 80% of physical memory)");
  app.add_flag("--drop-background", a->mesh.drop_background, "leave cells of the background material out");
  app.add_flag("--allow-overlap", a->allow_overlap,
               "mesh solids whose interiors overlap (the first listed takes the common volume; the report says "
               "how much each lost) instead of refusing");
  app.add_flag("--conforming", a->mesh.conforming,
               "conforming hex-dominant output: cells with hanging nodes split into pyramids and "
               "tetrahedra (vtu, vtk, exodus, gmsh only)");
  app.add_flag("--zlib", a->zlib, "zlib-compress VTU data arrays");
  app.add_option("--render", a->render_path, "also draw a cross-section of the mesh (.png or .svg, as `render`)");
  a->render.add_slice_options(app);
  a->render.add_image_options(app, "render-");
  app.add_option("--plot", a->plot_path, "also plot the run's quality figures (.png or .svg, as `plot`)");
  a->plot.add_to(app, "plot-");
  app.add_flag("-q,--quiet", a->quiet, "no progress lines and no final table");
}

hulk::io::WriteOptions prepare_mesh_run(CLI::App& app, MeshArgs& a, hulk::ModelSpec& spec, bool need_output,
                                        bool check_files) {
  resolve_mesh_options(spec, app, a);
  if (need_output && a.outputs.empty()) throw hulk::InputError("no output: give -o OUT.vtu (or another format)");
  hulk::io::WriteOptions wo;
  wo.compress = a.zlib;
  wo.command_line = a.command_line;
  wo.material_sidesets = !a.no_material_sidesets;
  wo.grdecl_keyword = a.grdecl_keyword;
  wo.vtk_ascii_3 = a.vtk_legacy == "3.0";
  if (!a.format.empty()) wo.format = hulk::io::format_from_name(a.format);
  for (const auto& o : a.outputs) {  // reject unknown formats and refused combinations before meshing
    const hulk::io::Format f = hulk::io::resolve_format(o, wo);
    if (a.mesh.conforming && !hulk::io::accepts_conforming(f))
      throw hulk::InputError("--conforming: output '" + o + "' is " + hulk::io::format_name(f) +
                             ", which takes the hex mesh with its level jumps as they are (its readers "
                             "handle them); --conforming writes vtu, vtk, exodus, gmsh");
  }
  if (a.mesh.conforming && !a.digest_path.empty())
    throw hulk::InputError("--digest describes the hex mesh; it cannot be combined with --conforming");
  if (!a.box.empty()) spec.box = hulk::parse_box(a.box);
  // Every output is checked before the solids are read, so a bad -o costs no meshing time.
  if (check_files) {
    hulk::io::check_outputs(a.outputs, wo, mesh_kind(a));
    for (const std::string* p : {&a.report_path, &a.digest_path, &a.render_path, &a.plot_path})
      if (!p->empty()) hulk::io::check_output_file(*p);
  }
  a.mesh.max_memory = a.max_memory.empty() ? hulk::default_max_memory() : parse_memory(a.max_memory);
  if (spec.box) a.mesh.box = *spec.box;
  hulk::check_mesh_options(a.mesh);  // size bombs are refused before the model is read
  if (!a.render_path.empty()) a.render.image(a.render_path);  // reject a bad size or format before meshing
  if (!a.render_path.empty() && !a.render.slice.empty()) hulk::render::parse_slice(a.render.slice);
  if (!a.plot_path.empty()) hulk::render::resolve_format(a.plot_path, a.plot.format);
  return wo;
}

LoadedModel load_model(const MeshArgs& a, const hulk::ModelSpec& spec, hulk::Progress& progress) {
  const auto t_load = std::chrono::steady_clock::now();
  hulk::ModelOptions model_options = a.model.model_options(a.mesh.threads, true);
  model_options.progress = progress.hook();
  progress.begin("read+repair+build", spec.solids.size());
  LoadedModel m{hulk::Model::load(spec, model_options), {}, 0, 0, 0};
  m.load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_load).count();
  std::size_t parts = 0;
  for (const auto& s : m.model.solids())
    for (const auto& p : s.parts) {
      m.triangles += p.soup().size();
      m.bsp_nodes += p.bsp().stats().nodes;
      ++parts;
    }
  progress.end(std::to_string(m.model.solids().size()) + " solid(s), " + std::to_string(parts) + " part(s), " +
               hulk::grouped(m.triangles) + " triangles, " + hulk::grouped(m.bsp_nodes) + " BSP nodes");
  if (!a.quiet) a.model.print_repairs(m.model);
  // Timed on its own: on layered models every shared interface is tested exactly, which costs
  // as much as a third of the run.
  progress.begin("overlap check between solids");
  const auto t_overlap = std::chrono::steady_clock::now();
  m.overlaps = hulk::find_overlaps(m.model, a.mesh.threads);
  m.overlap_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_overlap).count();
  progress.end(m.overlaps.empty() ? "none" : std::to_string(m.overlaps.size()) + " overlapping pair(s)");
  for (const auto& o : m.overlaps) {
    const auto& s = m.model.solids();
    char at[96];
    std::snprintf(at, sizeof at, "(%.9g, %.9g, %.9g)", o.where.x, o.where.y, o.where.z);
    const std::string msg = "solids '" + s[o.a].name + "' and '" + s[o.b].name + "' overlap (" + o.evidence +
                            ", near " + at + ")";
    if (!a.allow_overlap)
      throw hulk::ModelError(msg + "; fix the model, or give --allow-overlap to let '" + s[o.a].name +
                             "' (listed first) take the common volume");
    if (!a.quiet) std::cerr << "warning: " << msg << ": '" << s[o.a].name << "' takes the common volume\n";
  }
  return m;
}

CycleProgress::CycleProgress(hulk::Progress& progress, const MeshArgs& a)
    : progress_(progress),
      planned_(static_cast<std::size_t>(a.mesh.cycles) + 1),
      start_(std::chrono::steady_clock::now()),
      cpu_start_(std::clock()) {
  progress_.begin("cycles", planned_);
}

hulk::ProgressFn CycleProgress::fn() {
  return [this](const hulk::CycleReport& r) {
    progress_.line(hulk::progress_line(r));
    progress_.hook()("cycle " + std::to_string(r.cycle) + " done", static_cast<std::size_t>(r.cycle) + 1, planned_);
  };
}

CycleTimes CycleProgress::end(const hulk::MeshResult& result) {
  progress_.end(std::to_string(result.cycles.size()) + " cycle(s), stopped by " + result.stop_reason);
  return {std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(),
          double(std::clock() - cpu_start_) / CLOCKS_PER_SEC};
}

int finish_mesh_run(const MeshArgs& a, const LoadedModel& m, hulk::MeshResult& result, hulk::io::WriteOptions wo,
                    hulk::Progress& progress, CycleTimes mesh_time, const RunExtras& extras, bool have_forest) {
  using Clock = std::chrono::steady_clock;
  const hulk::Model& model = m.model;
  const double mesh_s = mesh_time.wall;
  for (const auto& w : result.warnings) std::cerr << "warning: " << w << std::endl;
  auto t_write = Clock::now();

  const std::vector<double> lost = have_forest ? hulk::overlap_losses(model, m.overlaps, result.forest,
                                                                      result.material, a.mesh.threads)
                                               : std::vector<double>(model.solids().size(), 0.0);
  std::optional<hulk::HexMesh> mesh;
  if (have_forest) mesh.emplace(hulk::make_hexmesh(std::move(result.forest), result.material, model, a.mesh));
  wo.threads = static_cast<int>(a.mesh.threads);
  std::optional<hulk::ConformingMesh> conforming;
  if (mesh && a.mesh.conforming) conforming = hulk::make_conforming(*mesh, a.mesh.threads);
  std::vector<std::string> written;
  std::exception_ptr write_error;
  if (conforming) write_error = write_outputs(a.outputs, *conforming, wo, written, progress);
  else if (mesh) write_error = write_outputs(a.outputs, *mesh, wo, written, progress);
  const double write_s = std::chrono::duration<double>(Clock::now() - t_write).count();
  const std::size_t written_cells = conforming ? conforming->num_cells() : mesh ? mesh->num_cells() : 0;
  const std::size_t written_nodes = conforming ? conforming->num_nodes() : mesh ? mesh->num_nodes() : 0;
  if (mesh && !a.digest_path.empty()) write_json(a.digest_path, hulk::mesh_digest(*mesh));
  if (mesh && !a.render_path.empty()) {
    progress.begin("rendering " + a.render_path, 0);
    const auto d = a.render.render(hulk::io::read_mesh_view(*mesh, a.outputs.front()), a.render_path);
    progress.end(hulk::grouped(d.cells_cut) + " cells cut");
  }
  if (!a.report_path.empty() || !a.plot_path.empty()) {
    nlohmann::json j = hulk::report_json(result);
    j["outputs"] = a.outputs;
    j["written_cells"] = written_cells;
    j["written_nodes"] = written_nodes;
    if (conforming) j["conforming"] = hulk::conforming_json(conforming->stats());
    j["input_triangles"] = m.triangles;
    j["bsp_nodes"] = m.bsp_nodes;
    j["threads"] = a.mesh.threads;
    j["kernel"] = hulk::kernel_name();
    j["malloc_huge_pages"] = hulk::to_string(hulk::malloc_huge_pages());
    j["timing"] = {{"load_repair_build", m.load_seconds}, {"overlap_check", m.overlap_seconds}, {"mesh", mesh_s}, {"mesh_cpu", mesh_time.cpu},
                   {"write", write_s}};
    j["overlaps"] = nlohmann::json::array();
    for (const auto& o : m.overlaps)
      j["overlaps"].push_back({{"first", model.solids()[o.a].name}, {"second", model.solids()[o.b].name},
                               {"evidence", o.evidence}, {"near", {o.where.x, o.where.y, o.where.z}}});
    j["solids"] = nlohmann::json::array();
    for (const auto& s : model.solids()) {
      double bsp_s = 0;
      for (const auto& p : s.parts) bsp_s += p.bsp().stats().build_seconds;
      nlohmann::json js = {{"name", s.name}, {"material", s.material}, {"parts", s.parts.size()},
                           {"triangles", s.triangles()}, {"bsp_build_seconds", bsp_s}, {"bsp", bsp_json(s)}};
      const std::size_t si = static_cast<std::size_t>(&s - model.solids().data());
      if (!m.overlaps.empty()) js["volume_lost_to_overlap"] = lost[si];
      if (s.repair) {
        js["repair_seconds"] = s.repair->seconds_repair;
        js["check_seconds"] = s.repair->seconds_check;
        js["repair_changed"] = s.repair->changed();
      }
      j["solids"].push_back(js);
    }
    j.update(extras.report);
    if (!a.report_path.empty()) write_json(a.report_path, j);
    if (!a.plot_path.empty()) {
      progress.begin("plotting " + a.plot_path, 0);
      const auto set = a.plot.render(j, a.plot_path);
      progress.end(std::to_string(set.panels.size()) + " plot(s) in " + std::to_string(set.files.size()) + " file(s)");
    }
  }
  if (!a.quiet) {
    std::cout << hulk::format_report(result);
    for (std::size_t si = 0; si < lost.size(); ++si)
      if (lost[si] > 0)
        std::cout << "\nsolid '" << model.solids()[si].name << "' lost volume " << lost[si]
                  << " to earlier overlapping solids (--allow-overlap)";
    if (conforming) std::cout << "\n" << hulk::format_conforming(conforming->stats());
    std::cout << "\nwrote " << written_cells << (conforming ? " elements, " : " cells, ") << written_nodes << " nodes:";
    for (const auto& o : written) std::cout << " " << o;
    std::printf("\n%zu input triangles, %zu BSP nodes; time: read+repair+build %.2f s, overlap check %.2f s, cycles "
                "%.2f s, write %.2f s\n",
                m.triangles, m.bsp_nodes, m.load_seconds, m.overlap_seconds, mesh_s, write_s);
    std::cout << extras.summary << std::flush;
  }
  if (write_error) std::rethrow_exception(write_error);
  if (a.strict && !result.warnings.empty()) {
    std::cerr << "--strict: " << result.warnings.size() << " formation(s) out of target, exit 1" << std::endl;
    return 1;
  }
  return 0;
}

}  // namespace hulk::cli
