// hulk-robust-mpi mesh: the mesh command on a distributed p4est forest, run under mpirun. Every
// rank reads the model; rank 0 prints the report and writes the gathered serial outputs, every
// rank its piece of a .pvtu. Errors before meshing (options, input) end every rank cleanly with
// the failing rank's message; errors during meshing abort the whole run (MPI_Abort).
#include <mpi.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "hulk/common/atomic_file.hpp"
#include "hulk/common/error.hpp"
#include "hulk/compare/digest.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/output_check.hpp"
#include "hulk/io/writer.hpp"
#include "hulk/mesh/mesh_options.hpp"
#include "hulk/mesh/report.hpp"
#include "hulk/model/overlap.hpp"
#include "hulk/p4est/p4est_mesher.hpp"
#include "model_options.hpp"

namespace {

struct Args {
  hulk::cli::ModelArgs model;
  std::string manifest, pvtu, digest_path, report_path, box, grid;
  std::vector<std::string> outputs;
  std::string balance = hulk::balance_name(hulk::MeshOptions{}.balance);
  // The serial default (adaptive) selects refinement by a greedy pass over every candidate leaf
  // in order, which has no distributed version yet: paper is this binary's default.
  std::string strategy = hulk::strategy_name(hulk::Strategy::Paper);
  hulk::MeshOptions mesh;
  bool quiet = false, allow_overlap = false, no_gather = false;
};

void add_options(CLI::App& app, Args& a) {
  a.model.add_to(app);
  app.add_option("model", a.manifest, "the model: manifest (JSON), GOCAD Model3d (.ml) or a directory of surfaces");
  app.add_option("-o,--output", a.outputs, "gathered output mesh on rank 0 (any format of `mesh -o`), may repeat")
      ->allow_extra_args(false);
  app.add_option("--pvtu", a.pvtu, "distributed output: OUT.pvtu index plus OUT_<rank>.vtu pieces");
  app.add_option("--digest", a.digest_path, "write the gathered mesh's digest (JSON)");
  app.add_option("--report", a.report_path, "write the per-cycle figures as JSON (with the MPI traffic)");
  app.add_flag("--no-gather", a.no_gather, "do not gather the leaves to rank 0 (no -o, no --digest)");
  app.add_option("--box", a.box, "domain box xmin,ymin,zmin,xmax,ymax,zmax");
  app.add_option("--grid", a.grid, "background grid NXxNYxNZ");
  app.add_option("--cells", a.mesh.cells,
                 "background cell count, near-cubic cells (default " + std::to_string(hulk::kDefaultBackgroundCells) +
                     "; adaptive: chosen from the formations' thickness)");
  app.add_option("--initial-refinement", a.mesh.initial_refinement, "roots = grid coarsened R times (default 2)");
  app.add_option("--cycles", a.mesh.cycles,
                 "refinement cycles at most (default " + std::to_string(hulk::kAdaptiveDefaultCycles) + " adaptive, " +
                     std::to_string(hulk::kPaperDefaultCycles) + " paper/uniform)");
  app.add_option("--max-cells", a.mesh.max_cells,
                 "global cell budget: adaptive refines the largest errors first within it (default " +
                     std::to_string(hulk::kAdaptiveDefaultMaxCells) + "); "
                 "paper/uniform stop before a cycle would exceed it");
  app.add_option("--eps-factor", a.mesh.eps_factor, "eps = factor x max box extent (default 0.005)");
  app.add_option("--max-level", a.mesh.max_level, "finest refinement level (default R + cycles, at most 18)");
  app.add_option("--balance", a.balance, "2:1 balance across vertices (default) or faces only")
      ->check(CLI::IsMember({"vertex", "face"}));
  app.add_option("--strategy", a.strategy, "paper (Algorithm 1, default here) or uniform; adaptive is refused under MPI")
      ->check(CLI::IsMember({"adaptive", "paper", "uniform"}));
  app.add_option("--tolerance", a.mesh.targets.tolerance_percent, "adaptive target: |volume deviation| in % (default 1)");
  app.add_option("--misassigned", a.mesh.targets.misassigned_percent,
                 "adaptive target: estimated misassigned volume in % (default 10)");
  app.add_option("--samples", a.mesh.samples_per_axis, "misassigned-volume estimate: N^3 samples per cut cell (default 4)")
      ->check(CLI::Range(1, 16));
  app.add_option("--threads", a.mesh.threads, "threads per rank for reading the model (default 1)");
  app.add_flag("--drop-background", a.mesh.drop_background, "gathered outputs: leave background cells out");
  app.add_flag("--allow-overlap", a.allow_overlap, "mesh overlapping solids (the first listed takes the common volume)");
  app.add_flag("-q,--quiet", a.quiet, "no report table");
}

int exit_code(const std::exception& e) {
  if (dynamic_cast<const hulk::InputError*>(&e)) return 2;
  if (dynamic_cast<const hulk::ModelError*>(&e)) return 1;
  if (dynamic_cast<const hulk::OutputError*>(&e)) return 3;
  return 1;
}

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

}  // namespace

int main(int argc, char** argv) {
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
    Args a;
    a.mesh.threads = 1;
    add_options(*mesh, a);

    // Phase 1, no communication: options, model, overlaps. Every rank decides alone, then all
    // agree on the worst exit code, so a rank that fails here cannot leave the others waiting.
    std::unique_ptr<hulk::Model> model;
    std::vector<hulk::SolidOverlap> overlaps;
    double load_s = 0;
    std::string error;
    bool done = false;
    try {
      app.parse(argc, argv);
      hulk::ModelSpec spec = a.model.spec(a.manifest);
      if (!a.grid.empty()) a.mesh.grid = hulk::parse_grid(a.grid);
      a.mesh.balance = hulk::balance_from_name(a.balance);
      a.mesh.strategy = hulk::strategy_from_name(a.strategy);
      hulk::apply_mesh_options(spec.options, a.mesh, a.manifest,
                               [&](std::string_view key) { return mesh->count(hulk::option_flag(key)) > 0; });
      if (a.mesh.strategy == hulk::Strategy::Adaptive)
        throw hulk::InputError("--strategy adaptive is not available under MPI: its selection of the leaves to "
                               "refine (by need, over all candidates in order) has no distributed version yet; use "
                               "--strategy paper or uniform, or the serial `hulk-robust mesh`");
      if (a.no_gather && (!a.outputs.empty() || !a.digest_path.empty()))
        throw hulk::InputError("--no-gather: -o and --digest need the gathered mesh");
      if (a.outputs.empty() && a.pvtu.empty() && a.digest_path.empty() && a.report_path.empty())
        throw hulk::InputError("no output: give -o OUT.vtu, --pvtu OUT.pvtu, --digest FILE or --report FILE");
      if (!a.box.empty()) spec.box = hulk::parse_box(a.box);
      if (spec.box) a.mesh.box = *spec.box;
      hulk::io::WriteOptions wo;
      hulk::io::MeshKind kind;
      kind.all_leaves = !a.mesh.drop_background;
      kind.balance = a.mesh.balance;
      if (rank == 0) {
        hulk::io::check_outputs(a.outputs, wo, kind);
        for (const std::string* p : {&a.report_path, &a.digest_path, &a.pvtu})
          if (!p->empty()) hulk::io::check_output_file(*p);
      }
      hulk::check_mesh_options(a.mesh);
      const double t = now();
      model = std::make_unique<hulk::Model>(hulk::Model::load(spec, a.model.model_options(a.mesh.threads, true)));
      load_s = now() - t;
      overlaps = hulk::find_overlaps(*model, a.mesh.threads);
      if (!overlaps.empty() && !a.allow_overlap) {
        const auto& s = model->solids();
        throw hulk::ModelError("solids '" + s[overlaps[0].a].name + "' and '" + s[overlaps[0].b].name +
                               "' overlap (" + overlaps[0].evidence + "); give --allow-overlap to let the first take it");
      }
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
      try {
        const double t = now();
        hulk::p4est::DistributedResult d = hulk::p4est::run_mesher_p4est(
            MPI_COMM_WORLD, *model, a.mesh, !a.no_gather, [&](const hulk::CycleReport& r) {
              if (rank == 0 && !a.quiet) std::cerr << hulk::progress_line(r) << std::endl;
            });
        const double mesh_s = now() - t;
        const double tw = now();
        if (!a.pvtu.empty()) {
          const hulk::MeshResult& r = d.result;
          const hulk::Box3 box = a.mesh.box ? *a.mesh.box : model->box();
          hulk::Forest geometry(box, r.roots[0], r.roots[1], r.roots[2], r.max_level);
          hulk::p4est::write_pvtu(MPI_COMM_WORLD, a.pvtu, geometry, d.local,
                                  a.mesh.drop_background ? std::optional<std::int32_t>(model->background()) : std::nullopt);
        }
        std::uint64_t peak = d.peak_local_cells, peak_max = 0;
        MPI_Reduce(&peak, &peak_max, 1, MPI_UINT64_T, MPI_MAX, 0, MPI_COMM_WORLD);
        // Peak resident memory of each rank so far: on rank 0 with the gathered serial forest
        // (unless --no-gather), not yet its hex mesh and outputs.
        rusage ru{};
        getrusage(RUSAGE_SELF, &ru);
        std::uint64_t rss = static_cast<std::uint64_t>(ru.ru_maxrss) * 1024;
        std::vector<std::uint64_t> rss_all(static_cast<std::size_t>(size));
        MPI_Gather(&rss, 1, MPI_UINT64_T, rss_all.data(), 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
        std::vector<std::uint64_t> peak_all(static_cast<std::size_t>(size));
        MPI_Gather(&peak, 1, MPI_UINT64_T, peak_all.data(), 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
        if (rank == 0) {
          hulk::MeshResult& r = d.result;
          std::size_t written = 0;
          if (!a.no_gather) {
            hulk::HexMesh hm = hulk::make_hexmesh(std::move(r.forest), r.material, *model, a.mesh);
            written = hm.num_cells();
            for (const auto& o : a.outputs) hulk::io::write_mesh(o, hm, hulk::io::WriteOptions{});
            if (!a.digest_path.empty()) hulk::write_file_atomically(a.digest_path, hulk::mesh_digest(hm).dump(2) + "\n");
          }
          const double write_s = now() - tw;
          if (!a.report_path.empty()) {
            nlohmann::json j = hulk::report_json(r);
            j["ranks"] = size;
            j["global_cells"] = d.global_cells;
            j["peak_cells_per_rank"] = peak_all;
            j["peak_rss_bytes_per_rank"] = rss_all;
            j["written_cells"] = written;
            j["traffic"] = nlohmann::json::array();
            for (const auto& c : d.traffic)
              j["traffic"].push_back({{"ghost_quadrants", c.ghost_quadrants}, {"ghost_bytes", c.ghost_bytes},
                                      {"shipped_quadrants", c.shipped_quadrants}, {"shipped_bytes", c.shipped_bytes},
                                      {"gather_bytes", c.gather_bytes}});
            j["timing"] = {{"load_repair_build", load_s}, {"mesh", mesh_s}, {"write", write_s}};
            hulk::write_file_atomically(a.report_path, j.dump(2) + "\n");
          }
          for (const auto& w : r.warnings) std::cerr << "warning: " << w << std::endl;
          if (!a.quiet) {
            std::cout << hulk::format_report(r);
            std::printf("\n%d ranks, %llu cells (at most %llu on one rank at any cycle)\n"
                        "time: read+repair+build %.2f s, cycles %.2f s, write %.2f s\n",
                        size, static_cast<unsigned long long>(d.global_cells), static_cast<unsigned long long>(peak_max),
                        load_s, mesh_s, write_s);
          }
        }
      } catch (const std::exception& e) {
        std::cerr << "hulk-robust-mpi: rank " << rank << " of " << size << ": error: " << e.what() << std::endl;
        MPI_Abort(MPI_COMM_WORLD, exit_code(e));
      }
    }
  }
  MPI_Finalize();
  return code;
}
