// Human-readable and JSON reports of the check module.
#include <cstdio>
#include <sstream>

#include "check_internal.hpp"

namespace hulk {
namespace {

nlohmann::json defect_json(const Defect& d) {
  return {{"count", d.count}, {"triangles", d.triangles}};
}

nlohmann::json box_json(const Box3& b) {
  if (b.empty()) return nullptr;
  return {{"min", {b.lo.x, b.lo.y, b.lo.z}}, {"max", {b.hi.x, b.hi.y, b.hi.z}}};
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string list(const std::vector<std::size_t>& v) {
  std::string s;
  for (auto x : v) s += (s.empty() ? "" : " ") + std::to_string(x);
  return s;
}

void line(std::ostringstream& os, const char* label, const Defect& d, const std::string& extra = "") {
  char buf[96];
  std::snprintf(buf, sizeof buf, "  %-30s %zu", label, d.count);
  os << buf << extra;
  if (d.any()) os << "  (triangles " << list(d.triangles) << (d.count > d.triangles.size() ? " ..." : "") << ")";
  os << "\n";
}

std::string solid_name(const std::vector<SolidCheck>& checks, std::size_t i) {
  return i < checks.size() ? "\"" + checks[i].name + "\"" : "#" + std::to_string(i);
}

}  // namespace

nlohmann::json to_json(const SolidCheck& c) {
  nlohmann::json si = defect_json(c.self_intersections);
  si["checked"] = c.self_intersections_checked;
  si["pairs"] = c.self_intersection_pairs;
  nlohmann::json bnd = defect_json(c.boundary_edges);
  bnd["loops"] = c.boundary_loops;
  nlohmann::json mis = defect_json(c.misoriented_shells);
  mis["checked"] = c.nesting_checked;
  return {{"name", c.name},
          {"files", c.files},
          {"valid", c.valid()},
          {"triangles", c.triangles},
          {"vertices", c.vertices},
          {"bbox", box_json(c.bbox)},
          {"shells", c.shells},
          {"closed", c.closed()},
          {"manifold", c.manifold()},
          {"consistently_oriented", c.oriented()},
          {"volume", c.volume},
          {"volume_sign", c.volume_sign},
          {"volume_positive", c.volume_sign > 0},
          {"degenerate_triangles", defect_json(c.degenerate)},
          {"duplicate_triangles", defect_json(c.duplicate)},
          {"boundary_edges", bnd},
          {"non_manifold_edges", defect_json(c.non_manifold_edges)},
          {"non_manifold_vertices", defect_json(c.non_manifold_vertices)},
          {"inconsistent_edges", defect_json(c.inconsistent_edges)},
          {"self_intersections", si},
          {"misoriented_shells", mis},
          {"parts", c.parts},
          {"overlapping_parts", defect_json(c.overlapping_parts)}};
}

nlohmann::json to_json(const OverlapReport& r, const std::vector<SolidCheck>& checks) {
  nlohmann::json list = nlohmann::json::array();
  for (const Overlap& o : r.overlaps)
    list.push_back({{"a", o.a},
                    {"b", o.b},
                    {"a_name", o.a < checks.size() ? checks[o.a].name : ""},
                    {"b_name", o.b < checks.size() ? checks[o.b].name : ""},
                    {"kind", o.kind()},
                    {"crossing_pairs", o.crossing_pairs},
                    {"coincident_pairs", o.coincident_pairs},
                    {"wedge_edges", o.wedge_edges},
                    {"inside_vertices", o.inside_vertices},
                    {"witness_points", o.witness_points},
                    {"a_in_b", o.a_in_b},
                    {"b_in_a", o.b_in_a},
                    {"examples", o.examples}});
  return {{"overlaps", list}, {"pairs_checked", r.pairs_checked}, {"skipped", r.skipped}};
}

std::string to_text(const SolidCheck& c) {
  std::ostringstream os;
  os << "solid \"" << c.name << "\"";
  if (!c.files.empty()) {
    os << " (";
    for (std::size_t i = 0; i < c.files.size(); ++i) os << (i ? ", " : "") << c.files[i];
    os << ")";
  }
  os << ": " << (c.valid() ? "valid" : "DEFECTS FOUND") << "\n";
  os << "  triangles " << c.triangles << ", vertices " << c.vertices << ", shells " << c.shells << "\n";
  if (!c.bbox.empty())
    os << "  bounding box (" << num(c.bbox.lo.x) << ", " << num(c.bbox.lo.y) << ", " << num(c.bbox.lo.z)
       << ") - (" << num(c.bbox.hi.x) << ", " << num(c.bbox.hi.y) << ", " << num(c.bbox.hi.z) << ")\n";
  os << "  volume " << num(c.volume) << " ("
     << (c.volume_sign > 0 ? "positive" : c.volume_sign < 0 ? "NEGATIVE: inward normals" : "ZERO")
     << (c.closed() ? "" : "; surface is open, volume not meaningful") << ")\n";
  line(os, "degenerate triangles", c.degenerate);
  line(os, "duplicate triangles", c.duplicate);
  line(os, "boundary edges", c.boundary_edges, " in " + std::to_string(c.boundary_loops) + " loop(s)");
  line(os, "non-manifold edges", c.non_manifold_edges);
  line(os, "non-manifold vertices", c.non_manifold_vertices);
  line(os, "inconsistently oriented edges", c.inconsistent_edges);
  if (c.self_intersections_checked) {
    std::string pairs;
    for (auto& p : c.self_intersection_pairs) pairs += " (" + std::to_string(p[0]) + "," + std::to_string(p[1]) + ")";
    Defect d = c.self_intersections;
    d.triangles.clear();
    line(os, "self-intersecting pairs", d, d.any() ? "  (pairs" + pairs + (d.count > c.self_intersection_pairs.size() ? " ..." : "") + ")" : "");
  } else {
    os << "  self-intersecting pairs        not checked\n";
  }
  if (c.nesting_checked)
    line(os, "misoriented shells", c.misoriented_shells);
  else if (c.closed() && c.manifold() && c.oriented() && c.self_intersections_checked && !c.self_intersections.any())
    os << "  misoriented shells             not decided (a shell touches another at every vertex)\n";
  if (c.parts > 1) line(os, "overlapping parts", c.overlapping_parts, " (of " + std::to_string(c.parts) + " parts)");
  return os.str();
}

std::string to_text(const OverlapReport& r, const std::vector<SolidCheck>& checks) {
  std::ostringstream os;
  os << "overlaps: " << r.overlaps.size() << " (" << r.pairs_checked
     << " solid pair(s) with meeting bounding boxes checked)\n";
  for (const Overlap& o : r.overlaps) {
    os << "  " << solid_name(checks, o.a) << " and " << solid_name(checks, o.b) << " OVERLAP: " << o.kind();
    std::vector<std::string> n;
    if (o.crossing_pairs) n.push_back(std::to_string(o.crossing_pairs) + " crossing triangle pairs");
    if (o.coincident_pairs) n.push_back(std::to_string(o.coincident_pairs) + " coincident pairs");
    if (o.wedge_edges) n.push_back(std::to_string(o.wedge_edges) + " shared edges");
    if (o.inside_vertices) n.push_back(std::to_string(o.inside_vertices) + " vertices inside");
    if (!n.empty()) {
      os << " (";
      for (std::size_t i = 0; i < n.size(); ++i) os << (i ? ", " : "") << n[i];
      os << ")";
    }
    if (!o.examples.empty()) {
      os << "; triangle pairs";
      for (auto& e : o.examples) os << " (" << e[0] << "," << e[1] << ")";
    }
    os << "\n";
  }
  for (std::size_t i : r.skipped)
    os << "  " << solid_name(checks, i)
       << " left out of the overlap check (not a closed, consistently oriented 2-manifold with positive volume)\n";
  return os.str();
}

}  // namespace hulk
