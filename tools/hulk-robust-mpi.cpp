// hulk-robust-mpi mesh: the mesh command on a distributed p4est forest, run under mpirun. It takes
// every option of `hulk-robust mesh` (mesh_cli) plus --pvtu and --no-gather. Every rank reads the
// model; rank 0 gathers the leaves and runs the serial command's outputs on the rebuilt forest,
// every rank writes its piece of a .pvtu. Errors before meshing (options, input) end every rank
// cleanly with the failing rank's message; errors during meshing abort the whole run
// (MPI_Abort); rank 0's exit code after the outputs (--strict, a failed write) is every rank's.
#include <mpi.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "hulk/common/error.hpp"
#include "hulk/common/malloc_huge_pages.hpp"
#include "hulk/io/output_check.hpp"
#include "hulk/p4est/p4est_mesher.hpp"
#include "mesh_cli.hpp"

namespace {

struct MpiArgs {
  std::string pvtu;
  bool no_gather = false;
};

void add_options(CLI::App& app, hulk::cli::MeshArgs& a, MpiArgs& m) {
  a.mesh.threads = 1;  // ranks share the cores
  hulk::cli::add_mesh_options(app, &a);
  auto amend = [&](const char* name, const std::string& text) {
    CLI::Option* o = app.get_option(name);
    o->description(o->get_description() + text);
  };
  amend("--strategy", "; adaptive gathers each cycle's refine candidates to every rank for its selection by need "
                      "and the --max-cells budget (the serial greedy passes, the serial mesh)");
  amend("--output", "; written by rank 0 from the gathered leaves");
  amend("--threads", ", per rank: reading the model, and rank 0's outputs");
  amend("--max-memory", "; under MPI each rank's own prediction: its leaves after each cycle's partition (rank 0, "
                        "when it gathers, all leaves), the start grid whole on every rank");
  app.add_option("--pvtu", m.pvtu, "distributed output: OUT.pvtu index plus OUT_<rank>.vtu pieces (hex cells)");
  app.add_flag("--no-gather", m.no_gather, "do not gather the leaves to rank 0 (no -o, --digest or --render)");
}

int exit_code(const std::exception& e) {
  if (dynamic_cast<const hulk::InputError*>(&e)) return 2;
  if (dynamic_cast<const hulk::ModelError*>(&e)) return 1;
  if (dynamic_cast<const hulk::OutputError*>(&e)) return 3;
  return 1;
}

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// What the options need that the serial command always has: the gathered mesh, an -o.
void check_mpi_options(const hulk::cli::MeshArgs& a, const MpiArgs& m) {
  if (m.no_gather && (!a.outputs.empty() || !a.digest_path.empty() || !a.render_path.empty()))
    throw hulk::InputError("--no-gather: -o, --digest and --render need the gathered mesh");
  if (a.outputs.empty() && m.pvtu.empty() && a.digest_path.empty() && a.report_path.empty() && a.plot_path.empty())
    throw hulk::InputError("no output: give -o OUT.vtu, --pvtu OUT.pvtu, --digest FILE, --report FILE or --plot FILE");
  if (a.outputs.empty() && a.mesh.conforming)
    throw hulk::InputError("--conforming converts the -o outputs (not the --pvtu pieces): give -o");
  if (a.outputs.empty() && !a.render_path.empty()) throw hulk::InputError("--render draws the -o mesh: give -o");
}

// The per-rank figures and the traffic, for the report.
nlohmann::json mpi_report(MPI_Comm comm, const hulk::p4est::DistributedResult& d, int size, double pvtu_s) {
  std::uint64_t peak = d.peak_local_cells;
  // Peak resident memory of each rank so far: on rank 0 with the gathered serial forest
  // (unless --no-gather), not yet its hex mesh and outputs.
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::uint64_t rss = static_cast<std::uint64_t>(ru.ru_maxrss) * 1024;
  std::vector<std::uint64_t> rss_all(static_cast<std::size_t>(size)), peak_all(static_cast<std::size_t>(size));
  MPI_Gather(&rss, 1, MPI_UINT64_T, rss_all.data(), 1, MPI_UINT64_T, 0, comm);
  MPI_Gather(&peak, 1, MPI_UINT64_T, peak_all.data(), 1, MPI_UINT64_T, 0, comm);
  nlohmann::json j = {{"ranks", size}, {"global_cells", d.global_cells}, {"peak_cells_per_rank", peak_all},
                      {"peak_rss_bytes_per_rank", rss_all}, {"pvtu_write_seconds", pvtu_s}};
  j["traffic"] = nlohmann::json::array();
  for (const auto& c : d.traffic)
    j["traffic"].push_back({{"ghost_quadrants", c.ghost_quadrants}, {"ghost_bytes", c.ghost_bytes},
                            {"shipped_quadrants", c.shipped_quadrants}, {"shipped_bytes", c.shipped_bytes},
                            {"gather_bytes", c.gather_bytes}, {"candidates", c.candidates},
                            {"selected", c.selected}, {"candidate_bytes", c.candidate_bytes}});
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  hulk::enable_malloc_huge_pages(argv);  // before MPI_Init: it may re-execute
  hulk::keep_freed_memory();
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int code = 0;
  {
    hulk::p4est::Session session(MPI_COMM_WORLD);
    CLI::App app{"hulk-robust under MPI: the mesher on a distributed p4est forest"};
    app.require_subcommand(1);
    CLI::App* mesh = app.add_subcommand("mesh", "mesh the solids (as `hulk-robust mesh`)");
    hulk::cli::MeshArgs a;
    MpiArgs m;
    add_options(*mesh, a, m);
    for (int i = 0; i < argc; ++i) a.command_line += (i ? " " : "") + std::string(argv[i]);

    // Phase 1, no communication: options, model, overlaps. Every rank decides alone, then all
    // agree on the worst exit code, so a rank that fails here cannot leave the others waiting.
    std::optional<hulk::Progress> progress;
    std::unique_ptr<hulk::cli::LoadedModel> model;
    hulk::io::WriteOptions wo;
    std::string error;
    bool done = false;
    try {
      app.parse(argc, argv);
      if (rank != 0) a.quiet = true;  // one report, from rank 0
      hulk::ModelSpec spec = a.model.spec(a.manifest);
      if (!a.quiet) a.model.print_notes(spec);
      wo = hulk::cli::prepare_mesh_run(*mesh, a, spec, false, rank == 0);
      check_mpi_options(a, m);
      if (rank == 0 && !m.pvtu.empty()) hulk::io::check_output_file(m.pvtu);
      progress.emplace(hulk::progress_mode(a.quiet), std::cerr);
      model = std::make_unique<hulk::cli::LoadedModel>(hulk::cli::load_model(a, spec, *progress));
    } catch (const CLI::ParseError& e) {
      if (rank == 0) code = app.exit(e);
      else code = e.get_exit_code();
      done = true;
    } catch (const std::exception& e) {
      error = e.what();
      code = exit_code(e);
    }
    int worst = 0;
    MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    if (!error.empty()) std::cerr << "hulk-robust-mpi: rank " << rank << " of " << size << ": error: " << error << std::endl;
    if (worst != 0 || done) {
      code = worst;
    } else {
      // Phase 2, collective: any failure now aborts every rank.
      hulk::p4est::DistributedResult d;
      nlohmann::json extra;
      hulk::cli::CycleTimes mesh_time;
      try {
        hulk::cli::CycleProgress cycles(*progress, a);
        d = hulk::p4est::run_mesher_p4est(MPI_COMM_WORLD, model->model, a.mesh, !m.no_gather, cycles.fn());
        mesh_time = cycles.end(d.result);
        const double tw = now();
        if (!m.pvtu.empty()) {
          const hulk::MeshResult& r = d.result;
          const hulk::Box3 box = a.mesh.box ? *a.mesh.box : model->model.box();
          hulk::Forest geometry(box, r.roots[0], r.roots[1], r.roots[2], r.max_level);
          const auto drop = a.mesh.drop_background ? std::optional<std::int32_t>(model->model.background()) : std::nullopt;
          hulk::p4est::write_pvtu(MPI_COMM_WORLD, m.pvtu, geometry, d.local, drop);
        }
        extra = mpi_report(MPI_COMM_WORLD, d, size, now() - tw);
      } catch (const std::exception& e) {
        std::cerr << "hulk-robust-mpi: rank " << rank << " of " << size << ": error: " << e.what() << std::endl;
        MPI_Abort(MPI_COMM_WORLD, exit_code(e));
      }
      // Phase 3, rank 0 alone: the serial command's outputs, then its exit code for every rank.
      if (rank == 0) {
        try {
          std::uint64_t peak_max = 0;
          for (const auto& p : extra["peak_cells_per_rank"]) peak_max = std::max(peak_max, p.get<std::uint64_t>());
          char summary[160];
          std::snprintf(summary, sizeof summary, "%d ranks, %llu cells (at most %llu on one rank at any cycle)\n", size,
                        static_cast<unsigned long long>(d.global_cells), static_cast<unsigned long long>(peak_max));
          code = hulk::cli::finish_mesh_run(a, *model, d.result, wo, *progress, mesh_time, {extra, summary}, !m.no_gather);
        } catch (const std::exception& e) {
          std::cerr << "hulk-robust-mpi: error: " << e.what() << std::endl;
          code = exit_code(e);
        }
      }
      MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
    }
  }
  MPI_Finalize();
  return code;
}
