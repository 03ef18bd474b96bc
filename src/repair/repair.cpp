// repair_solid: runs the steps of repair_internal.hpp in order, counts every change, re-checks.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>
#include <sstream>

#include "hulk/soup/volume.hpp"
#include "repair_internal.hpp"

namespace hulk {
namespace {

using namespace repair_detail;

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

std::string secs(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::string near(const TriangleSoup& s, std::size_t t) {
  if (t >= s.triangles.size()) return "";
  Vec3 c = (1.0 / 3.0) * (s.corner(t, 0) + s.corner(t, 1) + s.corner(t, 2));
  return " near (" + num(c.x) + ", " + num(c.y) + ", " + num(c.z) + ")";
}

std::string near(const TriangleSoup& s, const Defect& d) {
  return d.triangles.empty() ? std::string() : near(s, d.triangles.front());
}

bool float_exact(const std::vector<Vec3>& pts) {
  for (const Vec3& p : pts)
    for (int k = 0; k < 3; ++k)
      if (static_cast<double>(static_cast<float>(p[k])) != p[k]) return false;
  return true;
}

std::string plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// What the check still finds, one item per defect kind, most telling first.
std::vector<std::string> remaining_defects(const SolidCheck& c, const TriangleSoup& s,
                                           const RepairReport& r, std::size_t max_hole_edges) {
  std::vector<std::string> out;
  std::size_t explained = 0;
  for (std::size_t n : r.holes_too_large) {
    if (out.size() == 3) {
      out.back() += " (and more)";
      break;
    }
    out.push_back("hole with " + std::to_string(n) + " edges exceeds --max-hole-edges " +
                  std::to_string(max_hole_edges));
  }
  for (std::size_t n : r.holes_too_large) explained += n;
  if (!r.holes_failed.empty()) {
    std::string sizes;
    for (std::size_t i = 0; i < r.holes_failed.size(); ++i) {
      explained += r.holes_failed[i];
      if (i < 8) sizes += (i ? ", " : "") + std::to_string(r.holes_failed[i]);
    }
    if (r.holes_failed.size() > 8) sizes += ", ...";
    out.push_back(plural(r.holes_failed.size(), "hole", "holes") + " (edges " + sizes +
                  ") could not be closed without repeating or degenerate triangles" +
                  (r.holes_failed.size() > 100 ? " (unwelded input? try --weld-tol)" : ""));
  }
  if (c.boundary_edges.count > explained)
    out.push_back(plural(c.boundary_edges.count, "boundary edge", "boundary edges") + " left open" +
                  near(s, c.boundary_edges));
  if (c.self_intersections.any()) {
    std::string where;
    if (!c.self_intersection_pairs.empty()) where = near(s, c.self_intersection_pairs.front()[0]);
    out.push_back(plural(c.self_intersections.count, "self-intersecting triangle pair",
                         "self-intersecting triangle pairs") + where);
  }
  if (c.non_manifold_edges.any())
    out.push_back(plural(c.non_manifold_edges.count, "non-manifold edge", "non-manifold edges") +
                  near(s, c.non_manifold_edges));
  if (c.non_manifold_vertices.any())
    out.push_back(plural(c.non_manifold_vertices.count, "non-manifold vertex", "non-manifold vertices") +
                  near(s, c.non_manifold_vertices));
  if (c.inconsistent_edges.any())
    out.push_back(plural(c.inconsistent_edges.count, "inconsistently oriented edge",
                         "inconsistently oriented edges") + " (non-orientable surface)" +
                  near(s, c.inconsistent_edges));
  if (c.degenerate.any())
    out.push_back(plural(c.degenerate.count, "degenerate triangle", "degenerate triangles") +
                  near(s, c.degenerate));
  if (c.duplicate.any())
    out.push_back(plural(c.duplicate.count, "duplicate triangle", "duplicate triangles") +
                  near(s, c.duplicate));
  if (c.overlapping_parts.any())
    out.push_back(plural(c.overlapping_parts.count, "pair of overlapping parts", "pairs of overlapping parts") +
                  near(s, c.overlapping_parts));
  if (c.misoriented_shells.any())
    out.push_back(plural(c.misoriented_shells.count, "misoriented shell", "misoriented shells") +
                  near(s, c.misoriented_shells));
  if (c.triangles == 0) out.push_back("no triangles left");
  else if (c.volume_sign <= 0 && out.empty())
    out.push_back("enclosed volume is not positive (" + num(c.volume) + ")");
  if (out.empty() && !c.self_intersections_checked) out.push_back("self-intersections not checked");
  if (out.empty() && !c.nesting_checked) out.push_back("shell nesting not decided (a shell touches another at every vertex)");
  if (out.empty()) out.push_back("the check still fails (run hulk-robust check for details)");
  return out;
}

}  // namespace


bool RepairReport::changed() const {
  return exact_welded || tol_welded || degenerate_dropped || collinear_dropped || caps_split ||
         duplicates_dropped || needles_collapsed || triangles_flipped || shells_inverted || !holes_closed.empty();
}

std::string RepairReport::summary() const {
  std::vector<std::string> items;
  if (exact_welded + tol_welded)
    items.push_back("welded " + std::to_string(exact_welded + tol_welded) + " vertices" +
                    (tol_welded ? " (largest move " + num(max_weld_move) + ")" : ""));
  if (degenerate_dropped + collinear_dropped)
    items.push_back("dropped " + plural(degenerate_dropped + collinear_dropped, "degenerate triangle",
                                        "degenerate triangles"));
  if (caps_split) items.push_back("split " + plural(caps_split, "triangle", "triangles") + " at caps");
  if (duplicates_dropped)
    items.push_back("dropped " + plural(duplicates_dropped, "duplicate", "duplicates"));
  if (needles_collapsed)
    items.push_back("collapsed " + plural(needles_collapsed, "needle edge", "needle edges") +
                    " (longest " + num(max_needle_move) + ")");
  if (triangles_flipped) items.push_back("flipped " + plural(triangles_flipped, "triangle", "triangles"));
  if (shells_inverted) items.push_back("inverted " + plural(shells_inverted, "shell", "shells"));
  if (!holes_closed.empty()) {
    std::string sizes;
    for (std::size_t i = 0; i < holes_closed.size() && i < 8; ++i)
      sizes += (i ? "," : "") + std::to_string(holes_closed[i]);
    if (holes_closed.size() > 8) sizes += ",...";
    items.push_back("closed " + plural(holes_closed.size(), "hole", "holes") + " (edges " + sizes + ")");
  }
  std::string s = "solid '" + name + "': ";
  if (items.empty()) return s + "no changes";
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
  return s + "; volume " + num(volume_before) + " -> " + num(volume_after);
}

std::string RepairReport::to_text() const {
  std::ostringstream o;
  o << "solid '" << name << "': " << triangles_in << " triangles, " << vertices_in << " vertices in; "
    << triangles_out << " triangles, " << vertices_out << " vertices out\n";
  o << "  weld: " << exact_welded << " exact";
  if (weld_tol)
    o << ", " << tol_welded << " within " << num(*weld_tol) << " (largest move " << num(max_weld_move)
      << ", shortest edge " << num(shortest_edge) << ")";
  o << "\n  dropped: " << degenerate_dropped << " with a repeated vertex, " << collinear_dropped
    << " collinear, " << duplicates_dropped << " duplicate; " << caps_split << " split at caps";
  if (needles_collapsed) o << "; " << needles_collapsed << " needle edges collapsed (longest " << num(max_needle_move) << ")";
  o << "\n";
  o << "  orientation: " << triangles_flipped << " triangles flipped, " << shells_inverted << " of "
    << shells << " shells inverted";
  if (non_orientable) o << ", " << non_orientable << " non-orientable";
  o << "\n  holes: " << holes_closed.size() << " closed";
  if (!holes_closed.empty()) {
    o << " (edges";
    for (auto n : holes_closed) o << " " << n;
    o << "; " << hole_triangles_added << " triangles added)";
  }
  if (!holes_too_large.empty()) o << ", " << holes_too_large.size() << " too large";
  if (!holes_failed.empty()) o << ", " << holes_failed.size() << " failed";
  if (parts > 1) o << "\n  parts: " << parts << " files repaired as separate closed bodies";
  o << "\n  volume: " << num(volume_before) << " -> " << num(volume_after) << "\n";
  if (checked) {
    o << "  check: " << (ok ? "valid" : "FAILED") << " (repair " << secs(seconds_repair) << " s, check "
      << secs(seconds_check) << " s)";
    for (const auto& s : remaining) o << "\n    " << s;
    o << "\n";
  }
  return o.str();
}

nlohmann::json to_json(const RepairReport& r) {
  nlohmann::json j = {{"name", r.name},
                      {"triangles_in", r.triangles_in},
                      {"vertices_in", r.vertices_in},
                      {"triangles_out", r.triangles_out},
                      {"vertices_out", r.vertices_out}};
  j["weld"] = {{"exact", r.exact_welded},
               {"tolerance", r.weld_tol ? nlohmann::json(*r.weld_tol) : nlohmann::json(nullptr)},
               {"within_tolerance", r.tol_welded},
               {"max_move", r.max_weld_move},
               {"shortest_edge", r.shortest_edge}};
  j["dropped"] = {{"repeated_vertex", r.degenerate_dropped},
                  {"collinear", r.collinear_dropped},
                  {"duplicate", r.duplicates_dropped}};
  j["caps_split"] = r.caps_split;
  j["needles"] = {{"collapsed", r.needles_collapsed}, {"max_move", r.max_needle_move}};
  j["orientation"] = {{"shells", r.shells},
                      {"triangles_flipped", r.triangles_flipped},
                      {"shells_inverted", r.shells_inverted},
                      {"non_orientable", r.non_orientable}};
  j["holes"] = {{"closed", r.holes_closed},
                {"triangles_added", r.hole_triangles_added},
                {"too_large", r.holes_too_large},
                {"failed", r.holes_failed}};
  j["parts"] = r.parts;
  j["volume_before"] = r.volume_before;
  j["volume_after"] = r.volume_after;
  j["float_exact"] = r.float_exact;
  j["changed"] = r.changed();
  j["checked"] = r.checked;
  j["ok"] = r.ok;
  j["remaining"] = r.remaining;
  j["summary"] = r.summary();
  j["seconds"] = {{"repair", r.seconds_repair}, {"check", r.seconds_check}};
  return j;
}

namespace {

// Steps 1-4 (and the outward turn) on one surface; counts go into r.
void run_steps(Work& w, const RepairOptions& opt, const std::string& name, RepairReport& r) {
  // 1. weld
  weld_exact(w, r);
  const double shortest = shortest_edge(w);
  r.shortest_edge = r.shortest_edge > 0 ? std::min(r.shortest_edge, shortest) : shortest;
  if (opt.weld_tol) {
    const double tol = *opt.weld_tol;
    r.weld_tol = tol;
    if (!(tol > 0) || !std::isfinite(tol))
      throw ModelError("solid '" + name + "': --weld-tol must be a positive distance, got " + num(tol));
    if (tol >= 0.5 * shortest)
      throw ModelError("solid '" + name + "': --weld-tol " + num(tol) +
                       " is at least half the shortest triangle edge (" + num(shortest) +
                       ") and would collapse real edges; use less than " + num(0.5 * shortest));
    weld_tolerance(w, tol, r);
  }

  // 2. degenerate and duplicate triangles
  drop_degenerate_and_duplicates(w, r);
  if (opt.sliver_ratio > 0) collapse_needles(w, opt.sliver_ratio, r);

  // 3. consistent orientation
  orient_consistently(w, r);

  // 4. holes: zero-area slits first (they come from dropped caps and T-junctions), then the rest.
  std::vector<Loop> loops = boundary_loops(w);
  for (int round = 0; round < 8 && !loops.empty(); ++round) {
    std::vector<std::uint8_t> touched(w.tris.size(), 0);
    std::size_t split = 0;
    for (const Loop& L : loops)
      if (collinear_loop(w, L)) split += zip_collinear_loop(w, L, touched);
    r.caps_split += split;
    if (split == 0) break;
    loops = boundary_loops(w);
  }
  if (loops.empty()) {
    orient_outward(w, r);
    return;
  }
  // A patch must not repeat a triangle (an isolated triangle's "hole" is the triangle itself).
  auto key = [](Tri t) {
    std::sort(t.begin(), t.end());
    return t;
  };
  std::vector<Tri> keys;
  keys.reserve(w.tris.size());
  for (const Tri& t : w.tris) keys.push_back(key(t));
  std::sort(keys.begin(), keys.end());
  std::set<Tri> added_keys;
  auto known = [&](const Tri& t) {
    Tri k = key(t);
    return std::binary_search(keys.begin(), keys.end(), k) || added_keys.count(k);
  };
  for (const Loop& L : loops) {
    if (L.size() > opt.max_hole_edges) {
      r.holes_too_large.push_back(L.size());
      continue;
    }
    if (collinear_loop(w, L)) {
      r.holes_failed.push_back(L.size());
      continue;
    }
    const std::size_t first = w.tris.size();
    std::size_t added = fill_hole(w, L);
    for (std::size_t t = first; t < w.tris.size() && added; ++t)
      if (known(w.tris[t])) added = 0;
    if (added == 0) {
      w.tris.resize(first);
      if (w.has_patch()) w.patch.resize(first);
      r.holes_failed.push_back(L.size());
    } else {
      for (std::size_t t = first; t < w.tris.size(); ++t) added_keys.insert(key(w.tris[t]));
      r.holes_closed.push_back(L.size());
      r.hole_triangles_added += added;
    }
  }

  // 3b. outward (after the holes are closed, so that volumes and insideness mean something)
  orient_outward(w, r);
}

void add_counts(RepairReport& into, const RepairReport& p) {
  into.exact_welded += p.exact_welded;
  into.tol_welded += p.tol_welded;
  into.weld_tol = p.weld_tol;
  into.max_weld_move = std::max(into.max_weld_move, p.max_weld_move);
  if (p.shortest_edge > 0)
    into.shortest_edge = into.shortest_edge > 0 ? std::min(into.shortest_edge, p.shortest_edge) : p.shortest_edge;
  into.degenerate_dropped += p.degenerate_dropped;
  into.collinear_dropped += p.collinear_dropped;
  into.caps_split += p.caps_split;
  into.duplicates_dropped += p.duplicates_dropped;
  into.needles_collapsed += p.needles_collapsed;
  into.max_needle_move = std::max(into.max_needle_move, p.max_needle_move);
  into.shells += p.shells;
  into.triangles_flipped += p.triangles_flipped;
  into.shells_inverted += p.shells_inverted;
  into.non_orientable += p.non_orientable;
  into.holes_closed.insert(into.holes_closed.end(), p.holes_closed.begin(), p.holes_closed.end());
  into.hole_triangles_added += p.hole_triangles_added;
  into.holes_too_large.insert(into.holes_too_large.end(), p.holes_too_large.begin(), p.holes_too_large.end());
  into.holes_failed.insert(into.holes_failed.end(), p.holes_failed.begin(), p.holes_failed.end());
}

// The triangles of each file, keeping the solid's point numbering; empty unless the solid
// comes from several files and every triangle knows its patch.
std::vector<Work> works_by_file(const TriangleSoup& solid) {
  const std::size_t nf = solid.files.size();
  if (nf < 2 || solid.patch.size() != solid.triangles.size()) return {};
  const std::vector<std::uint32_t> file = file_of_triangles(solid);
  std::vector<Work> parts(nf);
  for (std::size_t t = 0; t < solid.triangles.size(); ++t) {
    parts[file[t]].tris.push_back(solid.triangles[t]);
    parts[file[t]].patch.push_back(solid.patch[t]);
  }
  return parts;
}

// Several files that each repair into a closed surface are separate bodies of one solid (a
// faulted formation's blocks, possibly touching along the fault): repaired one by one, so that
// faces they share are not taken for duplicates. Empty when the files are patches of one surface.
std::vector<Work> repair_parts(const TriangleSoup& solid, const RepairOptions& opt, RepairReport& r) {
  std::vector<Work> parts = works_by_file(solid);
  if (parts.empty()) return {};
  RepairReport sum;
  for (Work& w : parts) {
    w.points = solid.points;  // shared numbering; compacted when merged
    RepairReport pr;
    run_steps(w, opt, solid.name, pr);
    if (!soup::closed(w.tris)) return {};
    add_counts(sum, pr);
  }
  add_counts(r, sum);
  r.parts = parts.size();
  return parts;
}

}  // namespace

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

struct Attempt {
  TriangleSoup out;
  RepairReport report;
  bool valid = false;
};

// Builds the output soup of a repaired Work and runs step 5 on it (no throw).
Attempt finish(const TriangleSoup& solid, Work w, RepairReport r, const RepairOptions& opt,
               Clock::time_point t0) {
  std::sort(r.holes_too_large.rbegin(), r.holes_too_large.rend());
  w.compact();
  Attempt a;
  TriangleSoup& out = a.out;
  out.name = solid.name;
  out.files = solid.files;
  out.patch_names = solid.patch_names;
  out.file_of_patch = solid.file_of_patch;
  out.points = std::move(w.points);
  out.triangles = std::move(w.tris);
  out.patch = std::move(w.patch);
  r.triangles_out = out.triangles.size();
  r.vertices_out = out.points.size();
  r.volume_after = soup::rounded_volume(out.points, out.triangles);
  r.float_exact = float_exact(out.points);
  r.seconds_repair = seconds_since(t0);
  a.valid = true;
  if (opt.recheck) {
    const auto t1 = Clock::now();
    SolidCheck c = check_solid(out, opt.check);
    r.seconds_check = seconds_since(t1);
    r.checked = true;
    r.ok = a.valid = c.valid();
    if (!r.ok) r.remaining = remaining_defects(c, out, r, opt.max_hole_edges);
  }
  a.report = std::move(r);
  return a;
}

// Whether every file of the solid is a closed surface as read.
bool files_closed_as_read(const TriangleSoup& solid) {
  const std::vector<Work> parts = works_by_file(solid);
  return !parts.empty() && std::all_of(parts.begin(), parts.end(), [](const Work& w) { return soup::closed(w.tris); });
}

// Whether repair would leave the soup as it is once it passes the check: every point used and
// in order of first use (so welding and compacting renumber nothing), and the triangles of a
// multi-file solid grouped by file in file order (the order repair puts them back in).
bool numbered_as_repaired(const TriangleSoup& solid) {
  std::uint32_t next = 0;
  for (const Tri& t : solid.triangles)
    for (std::uint32_t v : t) {
      if (v > next) return false;
      if (v == next) ++next;
    }
  if (next != solid.points.size()) return false;
  if (solid.files.size() < 2 || solid.patch.size() != solid.triangles.size()) return true;
  const std::vector<std::uint32_t> file = file_of_triangles(solid);
  return std::is_sorted(file.begin(), file.end());
}

// Input that already passes the check needs no repair: one check then stands for repair and
// re-check (a clean export's common case; the mesher's pre-pass did both). Not when the options
// ask for changes a valid solid can still get (tolerance welding, needle collapsing), nor for
// files that are patches of one surface (repair first tries closing each file by itself). The
// first look stops at a topology defect or a volume that is not positive, so broken or inverted
// input pays little for it.
std::optional<RepairReport> already_valid(const TriangleSoup& solid, const RepairOptions& opt,
                                          const RepairReport& base) {
  if (opt.weld_tol || opt.sliver_ratio > 0 || !opt.recheck || !numbered_as_repaired(solid)) return std::nullopt;
  const auto t = Clock::now();
  CheckOptions co = opt.check;
  co.stop_at_first_defect = true;
  const SolidCheck c = check_solid(solid, co);
  const bool by_file = solid.files.size() > 1 && solid.patch.size() == solid.triangles.size();
  if (!c.valid() || c.vertices != solid.points.size() || (by_file && c.parts != solid.files.size()))
    return std::nullopt;
  RepairReport r = base;
  r.shortest_edge = shortest_edge(solid.points, solid.triangles);
  r.shells = c.shells;
  r.parts = c.parts;
  r.triangles_out = solid.triangles.size();
  r.vertices_out = solid.points.size();
  r.volume_after = r.volume_before;
  r.float_exact = float_exact(solid.points);
  r.checked = r.ok = true;
  r.seconds_check = seconds_since(t);
  return r;
}

}  // namespace

RepairReport repair_solid(TriangleSoup& solid, const RepairOptions& opt) {
  RepairReport base;
  base.name = solid.name;
  base.triangles_in = solid.triangles.size();
  {
    std::vector<std::uint8_t> used(solid.points.size(), 0);
    for (const Tri& t : solid.triangles)
      for (auto v : t) used[v] = 1;
    for (auto u : used) base.vertices_in += u;
  }
  base.volume_before = soup::rounded_volume(solid.points, solid.triangles);
  if (std::optional<RepairReport> r = already_valid(solid, opt, base)) return *r;

  // Several files that each repair into a closed surface are tried as separate bodies first;
  // when that does not pass the check (small patches of one surface closed up as flat
  // pillows, say), the files are repaired as one surface.
  std::optional<Attempt> as_parts;
  {
    const auto t0 = Clock::now();
    RepairReport r = base;
    std::vector<Work> parts = repair_parts(solid, opt, r);
    if (!parts.empty()) {
      Work w;
      w.points = solid.points;  // parts share the input's numbering
      for (Work& p : parts) {
        w.tris.insert(w.tris.end(), p.tris.begin(), p.tris.end());
        w.patch.insert(w.patch.end(), p.patch.begin(), p.patch.end());
      }
      as_parts = finish(solid, std::move(w), std::move(r), opt, t0);
      if (as_parts->valid) {
        solid = std::move(as_parts->out);
        return as_parts->report;
      }
    }
  }
  const auto t0 = Clock::now();
  RepairReport r = base;
  Work w;
  w.points = solid.points;
  w.tris = solid.triangles;
  if (solid.patch.size() == solid.triangles.size()) w.patch = solid.patch;
  run_steps(w, opt, solid.name, r);
  Attempt whole = finish(solid, std::move(w), std::move(r), opt, t0);
  if (whole.valid) {
    solid = std::move(whole.out);
    return whole.report;
  }
  // Report the reading that matches the input: separate bodies when the files were closed.
  const RepairReport& fail = as_parts && files_closed_as_read(solid) ? as_parts->report : whole.report;
  const std::string sum = fail.summary();
  std::string msg = "solid '" + solid.name + "': ";
  for (std::size_t i = 0; i < fail.remaining.size(); ++i) msg += (i ? "; " : "") + fail.remaining[i];
  msg += " (after repair: " + sum.substr(sum.find("': ") + 3) + ")";
  throw RepairError(msg, fail);
}

}  // namespace hulk
