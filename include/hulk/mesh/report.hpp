// The paper's quality figures per cycle (Tables 2-3): as a text table and as JSON.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "hulk/hexmesh/conforming.hpp"
#include "hulk/mesh/mesher.hpp"

namespace hulk {

// One line per cycle for progress output: "cycle 2: 61,432 cells, 0.41 s".
std::string progress_line(const CycleReport& r);

// Final table: cells, per-level histogram, per-material volume deviation, interface distances,
// phase times.
std::string format_report(const MeshResult& result);

// Same figures for machines (--report FILE).
nlohmann::json report_json(const MeshResult& result);

// The conforming conversion: elements by type, cells split, added nodes, scaled Jacobian range
// of the new elements, time.
std::string format_conforming(const ConformingStats& s);
nlohmann::json conforming_json(const ConformingStats& s);

}  // namespace hulk
