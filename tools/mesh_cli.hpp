// The mesh command's options and everything around the refinement cycles (checks before them,
// reading the model, the outputs after them), shared by `hulk-robust mesh` and `hulk-robust-mpi
// mesh`: both register the same options and, with the same forest, write the same files.
#pragma once
#include <CLI/CLI.hpp>
#include <chrono>
#include <ctime>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hulk/common/progress.hpp"
#include "hulk/io/writer.hpp"
#include "hulk/mesh/mesh_options.hpp"
#include "hulk/mesh/mesher.hpp"
#include "hulk/model/model.hpp"
#include "hulk/model/overlap.hpp"
#include "model_options.hpp"
#include "plot_options.hpp"
#include "render_options.hpp"

namespace hulk::cli {

struct MeshArgs {
  hulk::cli::ModelArgs model;
  std::string manifest;
  std::vector<std::string> outputs;
  std::string report_path, digest_path;
  std::string box, grid;
  std::string balance = hulk::balance_name(hulk::MeshOptions{}.balance);
  std::string strategy = hulk::strategy_name(hulk::MeshOptions{}.strategy);
  hulk::MeshOptions mesh;
  bool quiet = false, zlib = false, no_material_sidesets = false, allow_overlap = false, strict = false;
  std::string format, grdecl_keyword = hulk::io::WriteOptions{}.grdecl_keyword, command_line, vtk_legacy = "4.2",
      max_memory;
  std::string render_path, plot_path;  // pictures of the result (render, plot)
  hulk::cli::RenderArgs render;
  hulk::cli::PlotArgs plot;
};

// Every option of `mesh` on `app`. The help quotes a->mesh.threads as set before the call (0:
// all cores) and the library's defaults.
void add_mesh_options(CLI::App& app, MeshArgs* a);

// After parsing: the mesh options (command line, then the manifest's "options"), the write
// options, and every refusal that needs no model (formats, combinations, sizes, picture
// options). `need_output`: refuse a run without -o. `check_files`: also check that every output path can be written.
hulk::io::WriteOptions prepare_mesh_run(CLI::App& app, MeshArgs& a, hulk::ModelSpec& spec, bool need_output,
                                        bool check_files);

struct LoadedModel {
  hulk::Model model;
  std::vector<hulk::SolidOverlap> overlaps;
  double load_seconds = 0;
  double overlap_seconds = 0;  // the exact test for overlapping solids, after the pre-pass
  std::size_t triangles = 0, bsp_nodes = 0;
};

// Reads, repairs and indexes the solids, then finds overlaps (refused unless --allow-overlap).
LoadedModel load_model(const MeshArgs& a, const hulk::ModelSpec& spec, hulk::Progress& progress);

struct CycleTimes {
  double wall = 0, cpu = 0;  // cpu: this process's CPU time, all threads
};

// Progress of the cycles, from construction: a line per cycle; end() gives the stop reason and
// returns the time they took.
class CycleProgress {
 public:
  CycleProgress(hulk::Progress& progress, const MeshArgs& a);
  hulk::ProgressFn fn();
  CycleTimes end(const hulk::MeshResult& result);

 private:
  hulk::Progress& progress_;
  std::size_t planned_;
  std::chrono::steady_clock::time_point start_;
  std::clock_t cpu_start_;
};

// What the caller adds to the report JSON and to the final table.
struct RunExtras {
  nlohmann::json report = nlohmann::json::object();
  std::string summary;  // printed after the table (unless --quiet)
};

// After the cycles: the warnings, every -o (conforming if asked), digest, render, report, plot,
// the final table. `result.forest` empty when `have_forest` is false (then no -o, --digest or
// --render may be asked). Returns the exit code (--strict: 1 with a formation out of target);
// throws the write error after writing what it could.
int finish_mesh_run(const MeshArgs& a, const LoadedModel& m, hulk::MeshResult& result, hulk::io::WriteOptions wo,
                    hulk::Progress& progress, CycleTimes mesh_time, const RunExtras& extras, bool have_forest = true);

}  // namespace hulk::cli
