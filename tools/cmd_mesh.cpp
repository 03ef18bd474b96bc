// hulk-robust mesh: solids in, adaptive hex mesh out (adaptive strategy or the paper's Algorithm 1),
// with its report and end-of-run accuracy warnings. The options and the outputs are mesh_cli's,
// shared with hulk-robust-mpi.
#include <iostream>

#include "commands.hpp"
#include "mesh_cli.hpp"

namespace {

using hulk::cli::MeshArgs;

int run_mesh(CLI::App& app, MeshArgs& a) {
  hulk::ModelSpec spec = a.model.spec(a.manifest);
  if (!a.quiet) a.model.print_notes(spec);
  const hulk::io::WriteOptions wo = hulk::cli::prepare_mesh_run(app, a, spec, true, true);
  hulk::Progress progress(hulk::progress_mode(a.quiet), std::cerr);
  const hulk::cli::LoadedModel m = hulk::cli::load_model(a, spec, progress);
  hulk::cli::CycleProgress cycles(progress, a);
  hulk::MeshResult result = hulk::run_mesher(m.model, a.mesh, cycles.fn());
  const hulk::cli::CycleTimes mesh_time = cycles.end(result);
  return hulk::cli::finish_mesh_run(a, m, result, wo, progress, mesh_time, {});
}

hulk::cli::Registrar reg("mesh", 10, [](CLI::App& app) {
  app.description("Mesh the solids into an adaptive hexahedral mesh (HULK refinement cycles)");
  auto a = std::make_shared<hulk::cli::MeshArgs>();
  a->mesh.threads = 0;  // all cores unless --threads
  hulk::cli::add_mesh_options(app, a.get());
  return [a, &app]() {
    a->command_line = hulk::cli::command_line();
    return run_mesh(app, *a);
  };
});

}  // namespace
