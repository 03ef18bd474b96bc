// Reading a model: each solid's files, the repair pre-pass (or validation), and the split into
// parts when every file is a closed surface by itself.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>

#include "hulk/common/error.hpp"
#include "hulk/surface_io/surface_io.hpp"
#include "hulk/common/parallel.hpp"
#include "hulk/soup/volume.hpp"
#include "hulk/model/model.hpp"

namespace hulk {
namespace {

std::string files_of(const TriangleSoup& s) {
  std::string out;
  for (std::size_t i = 0; i < s.files.size(); ++i) out += (i ? ", " : "") + s.files[i];
  return out;
}

// Without repair, refuse what the BSP cannot take; the check decides part by part for solids
// whose files are each closed, exactly as it does for `hulk-robust check`.
std::size_t validate(const TriangleSoup& soup, unsigned threads, std::vector<std::vector<soup::EdgeUse>>& edge_uses) {
  CheckOptions opt;
  opt.self_intersections = false;
  opt.part_overlaps = false;
  opt.threads = threads;
  opt.edge_uses = &edge_uses;
  SolidCheck c = check_solid(soup, opt);
  std::vector<std::string> bad;
  if (c.boundary_edges.any()) bad.push_back(std::to_string(c.boundary_edges.count) + " boundary edges (not closed)");
  if (c.non_manifold_edges.any()) bad.push_back(std::to_string(c.non_manifold_edges.count) + " non-manifold edges");
  if (c.non_manifold_vertices.any())
    bad.push_back(std::to_string(c.non_manifold_vertices.count) + " non-manifold vertices");
  if (c.inconsistent_edges.any())
    bad.push_back(std::to_string(c.inconsistent_edges.count) + " edges with inconsistent orientation");
  if (c.misoriented_shells.any()) bad.push_back(std::to_string(c.misoriented_shells.count) + " misoriented shells");
  if (c.volume_sign <= 0) bad.push_back("enclosed volume is not positive (inward normals?)");
  if (!bad.empty()) {
    std::string msg = "solid '" + soup.name + "' (" + files_of(soup) + "): ";
    for (std::size_t i = 0; i < bad.size(); ++i) msg += (i ? "; " : "") + bad[i];
    throw ModelError(msg + " (run without --no-repair, or fix it with 'hulk-robust repair')");
  }
  return c.parts;
}

Solid load_solid(const SolidSpec& spec, const ModelOptions& options, unsigned threads) {
  using Clock = std::chrono::steady_clock;
  auto t = Clock::now();
  TriangleSoup soup = read_solid(spec);
  Solid solid;
  solid.times.read = std::chrono::duration<double>(Clock::now() - t).count();
  solid.name = spec.name;
  solid.material = spec.material;
  std::size_t parts = 1;
  // The last check's edge uses, per part: the BSP builds take them over when they are the
  // parts' (each build verifies), instead of sorting every edge again.
  std::vector<std::vector<soup::EdgeUse>> edge_uses;
  if (options.repair) {
    RepairOptions ro = options.repair_options;
    ro.check.threads = threads;
    ro.check.part_overlaps = false;
    ro.check.edge_uses = &edge_uses;
    try {
      solid.repair = repair_solid(soup, ro);
    } catch (const RepairError& e) {
      throw ModelError(std::string(e.what()) + " [" + files_of(soup) + "]; not meshed");
    }
    parts = solid.repair->parts;
    solid.validated = solid.repair->checked && solid.repair->ok;
    solid.times.repair = solid.repair->seconds_repair;
    solid.times.check = solid.repair->seconds_check;
  } else {
    t = Clock::now();
    parts = validate(soup, threads, edge_uses);
    solid.validated = true;
    solid.times.check = std::chrono::duration<double>(Clock::now() - t).count();
  }
  std::vector<TriangleSoup> pieces;
  if (parts > 1) {
    pieces = split_by_file(soup);
  } else {
    pieces.push_back(std::move(soup));
  }
  if (edge_uses.size() != pieces.size()) edge_uses.clear();
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    TriangleSoup& piece = pieces[i];
    solid.volume += soup::rounded_volume(piece.points, piece.triangles);
    solid.parts.emplace_back(std::move(piece), edge_uses.empty() ? std::vector<soup::EdgeUse>{} : std::move(edge_uses[i]));
  }
  if (spec.volume) solid.volume = *spec.volume;
  return solid;
}

}  // namespace

Model Model::load(const ModelSpec& spec_in, const ModelOptions& options) {
  ModelSpec spec = spec_in;
  assign_materials(spec);
  Model m;
  m.background_ = spec.background_material;
  // Solids load (and repair) independently: spread them over the workers, keep their order.
  // The first failing solid in user order reports.
  std::vector<Solid> solids(spec.solids.size());
  unsigned workers = std::max(1u, std::min<unsigned>(options.threads, spec.solids.size()));
  unsigned inner = std::max(1u, options.threads / workers);
  // Biggest first (by file size), so the longest solid does not start last.
  std::vector<std::uintmax_t> bytes(spec.solids.size(), 0);
  for (std::size_t i = 0; i < bytes.size(); ++i)
    for (const auto& f : spec.solids[i].files) {
      std::error_code ec;
      auto b = std::filesystem::file_size(f, ec);
      if (!ec) bytes[i] += b;
    }
  std::vector<std::size_t> order(spec.solids.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return bytes[a] > bytes[b]; });
  // One queue for the whole pre-pass: loading a solid (read, repair, check) releases the tree
  // builds of its parts, which the workers take once no load is left to start, so no core waits
  // for the last load while trees are still to build (faulted-12M: 5 solids on 2 cores). A solid
  // with at least 1/threads of the bytes is left to finish(), which builds such a part alone
  // with every thread on its subtrees. Where each tree is built does not change it.
  std::uintmax_t total_bytes = 0;
  for (auto b : bytes) total_bytes += b;
  const unsigned threads = std::max(1u, options.threads);
  // Load errors are kept per solid and rethrown in user order, before any build's.
  std::vector<std::exception_ptr> errors(solids.size());
  std::exception_ptr build_error;
  std::atomic<bool> failed{false};
  std::atomic<std::size_t> loaded{0};
  if (options.progress) options.progress("reading and repairing solids", 0, solids.size());
  try {
    parallel_pipeline(order.size(), workers, [&](std::size_t k, const auto& release) {
      const std::size_t i = order[k];
      try {
        solids[i] = load_solid(spec.solids[i], options, inner);
      } catch (...) {
        errors[i] = std::current_exception();
        failed = true;
      }
      if (options.progress) options.progress("reading and repairing solids", ++loaded, solids.size());
      if (errors[i] || bytes[i] * threads >= total_bytes) return;  // refused, or left to finish()
      std::vector<SolidPart*> parts;
      for (SolidPart& p : solids[i].parts) parts.push_back(&p);
      std::stable_sort(parts.begin(), parts.end(),
                       [](const SolidPart* a, const SolidPart* b) { return a->soup().size() > b->soup().size(); });
      for (SolidPart* p : parts)
        release([&options, &failed, p, threads](bool last) {
          if (failed) return;  // the model is refused: its trees are not needed
          BspOptions bo = options.bsp;
          // The last build would leave the other cores idle: its subtrees take them as they free.
          bo.threads = last ? threads : 1;
          p->build(bo, false);
        });
      // The AABB trees are short jobs: released late, they fill the cores while the last BSP
      // trees are built.
      if (options.build_surfaces)
        for (SolidPart* p : parts)
          release(
              [&failed, p] {
                if (!failed) p->build_surface();
              },
              true);
    });
  } catch (...) {
    build_error = std::current_exception();
  }
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  if (build_error) std::rethrow_exception(build_error);
  m.solids_ = std::move(solids);
  m.finish(options);
  if (spec.box) m.box_ = *spec.box;
  return m;
}

}  // namespace hulk
