// The comparison report, as JSON and as text.
#include <cstdio>
#include <sstream>

#include "hulk/compare/compare.hpp"

namespace hulk {

namespace {

nlohmann::json box_json(const Box3& b) {
  if (b.empty()) return nullptr;
  return {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z};
}

nlohmann::json vc(const VolumeCount& v) { return {{"cells", v.cells}, {"volume", v.volume}}; }

nlohmann::json side(const CellBoxes& s) {
  return {{"file", s.source},
          {"cells", s.size()},
          {"material_array", s.material_array},
          {"float32_points", s.float32_points},
          {"skipped_cells", s.skipped_cells}};
}

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string box_text(const Box3& b) {
  if (b.empty()) return "none";
  return "[" + fmt(b.lo.x) + ", " + fmt(b.hi.x) + "] x [" + fmt(b.lo.y) + ", " + fmt(b.hi.y) +
         "] x [" + fmt(b.lo.z) + ", " + fmt(b.hi.z) + "]";
}

}  // namespace

nlohmann::json to_json(const CompareResult& r, const CellBoxes& a, const CellBoxes& b) {
  nlohmann::json j;
  j["identical"] = r.identical;
  j["mode"] = r.mode;
  j["coverage"] = r.coverage;
  j["note"] = r.note;
  j["a"] = side(a);
  j["b"] = side(b);
  if (r.lattice.ok) {
    const Vec3 h = r.lattice.spacing();
    j["lattice"] = {{"box", box_json(r.lattice.box)},
                    {"intervals", r.lattice.n},
                    {"spacing", {h.x, h.y, h.z}},
                    {"max_deviation", r.lattice.max_deviation},
                    {"tolerance", r.tolerance}};
  } else {
    j["lattice"] = nullptr;
  }
  j["matched_cells"] = r.matched;
  j["material_changed"] = vc(r.material_changed);
  nlohmann::json pairs = nlohmann::json::array();
  for (auto& [k, v] : r.material_pairs) pairs.push_back({{"a", k.first}, {"b", k.second}, {"volume", v}});
  j["material_pairs"] = pairs;
  j["material_volume"] = r.material_volume;
  nlohmann::json oa = vc(r.only_a), ob = vc(r.only_b);
  if (r.coverage == "full") {
    oa["refined_in_b"] = vc(r.a_refined_in_b);
    oa["coarsened_in_b"] = vc(r.a_coarsened_in_b);
    oa["uncovered"] = vc(r.a_uncovered);
    oa["volume_not_in_b"] = r.a_volume_not_in_b;
    ob["refined_in_a"] = vc(r.b_refined_in_a);
    ob["coarsened_in_a"] = vc(r.b_coarsened_in_a);
    ob["uncovered"] = vc(r.b_uncovered);
    ob["volume_not_in_a"] = r.b_volume_not_in_a;
  }
  j["only_in_a"] = oa;
  j["only_in_b"] = ob;
  j["size"] = {{"max_level_difference", r.max_level_difference},
               {"volume", r.size_volume},
               {"box", box_json(r.size_box)}};
  j["difference_box"] = box_json(r.difference_box);
  nlohmann::json ex = nlohmann::json::array();
  for (const Difference& d : r.examples)
    ex.push_back({{"kind", d.kind},
                  {"box", box_json(d.box)},
                  {"a_material", d.a_material},
                  {"b_material", d.b_material},
                  {"a_edge", d.a_edge},
                  {"b_edge", d.b_edge}});
  j["examples"] = ex;
  j["seconds"] = r.seconds;
  return j;
}

std::string format_compare(const CompareResult& r, const CellBoxes& a, const CellBoxes& b) {
  std::ostringstream o;
  o << "A: " << a.source << " (" << a.size() << " cells, material array '" << a.material_array << "'"
    << (a.float32_points ? ", float32 points" : "") << ")\n";
  o << "B: " << b.source << " (" << b.size() << " cells, material array '" << b.material_array << "'"
    << (b.float32_points ? ", float32 points" : "") << ")\n";
  for (const CellBoxes* s : {&a, &b})
    if (s->skipped_cells) o << "note: " << s->source << ": " << s->skipped_cells << " non-hexahedral cells ignored\n";
  o << "matching: " << r.mode;
  if (r.lattice.ok)
    o << " (lattice " << r.lattice.n[0] << "x" << r.lattice.n[1] << "x" << r.lattice.n[2]
      << " of the smallest cell, max corner deviation " << fmt(r.lattice.max_deviation) << " cell, tolerance "
      << fmt(r.tolerance) << ")";
  o << ", coverage " << r.coverage << "\n";
  if (!r.note.empty()) o << "note: " << r.note << "\n";
  o << "result: " << (r.identical ? "IDENTICAL" : "DIFFERENT") << "\n";
  o << "  equal cells:            " << r.matched << "\n";
  o << "  material changed:       " << r.material_changed.cells << " equal cells, volume "
    << fmt(r.material_changed.volume) << "\n";
  o << "  only in A:              " << r.only_a.cells << " cells, volume " << fmt(r.only_a.volume) << "\n";
  if (r.coverage == "full")
    o << "    refined in B " << r.a_refined_in_b.cells << ", coarsened in B " << r.a_coarsened_in_b.cells
      << ", not covered by B " << r.a_uncovered.cells << " (volume A covers, B not: "
      << fmt(r.a_volume_not_in_b) << ")\n";
  o << "  only in B:              " << r.only_b.cells << " cells, volume " << fmt(r.only_b.volume) << "\n";
  if (r.coverage == "full")
    o << "    refined in A " << r.b_refined_in_a.cells << ", coarsened in A " << r.b_coarsened_in_a.cells
      << ", not covered by A " << r.b_uncovered.cells << " (volume B covers, A not: "
      << fmt(r.b_volume_not_in_a) << ")\n";
  if (!r.material_pairs.empty()) {
    o << "  material differences (A -> B: volume):\n";
    for (auto& [k, v] : r.material_pairs) o << "    " << k.first << " -> " << k.second << ": " << fmt(v) << "\n";
  }
  if (r.coverage == "full")
    o << "  size differences:       volume " << fmt(r.size_volume) << ", max level difference "
      << r.max_level_difference << ", in " << box_text(r.size_box) << "\n";
  o << "  differences within:     " << box_text(r.difference_box) << "\n";
  if (!r.examples.empty()) {
    o << "  first differences:\n";
    for (const Difference& d : r.examples) {
      o << "    " << d.kind << " " << box_text(d.box);
      if (d.kind == "material") o << " material " << d.a_material << " -> " << d.b_material;
      if (d.kind == "size")
        o << " edge " << d.a_edge << " (A) vs " << d.b_edge << " (B) lattice units";
      if (d.kind == "only_a") o << " material " << d.a_material;
      if (d.kind == "only_b") o << " material " << d.b_material;
      o << "\n";
    }
  }
  o << "compared in " << fmt(r.seconds) << " s\n";
  return o.str();
}

}  // namespace hulk
