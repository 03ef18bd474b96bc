// Canonical mesh digests (see digest.hpp for the exact byte layout hashed).
#include "hulk/compare/digest.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <map>

#include "compare_internal.hpp"
#include "hulk/hexmesh/hexmesh.hpp"

namespace hulk {

using namespace detail;

std::string Fnv1a64::hex() const {
  char b[32];
  std::snprintf(b, sizeof b, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return b;
}

namespace {

// Little-endian bytes regardless of the host.
template <class U>
void put(unsigned char*& p, U v) {
  for (std::size_t i = 0; i < sizeof(U); ++i) *p++ = static_cast<unsigned char>(v >> (8 * i));
}

std::uint64_t ordered(double x) {
  const std::uint64_t u = std::bit_cast<std::uint64_t>(x + 0.0);
  return (u >> 63) ? ~u : u | (std::uint64_t(1) << 63);
}

}  // namespace

nlohmann::json cells_digest(const CellBoxes& cells, double tolerance) {
  nlohmann::json j;
  j["hulk_digest"] = 1;
  const Lattice L = find_lattice({&cells}, tolerance);
  Box3 box;
  for (const Box3& b : cells.box) box.add(b);
  std::map<std::int32_t, std::pair<std::size_t, u128>> lat_mat;   // lattice volumes
  std::map<std::int32_t, std::pair<std::size_t, double>> real_mat;  // exact mode volumes
  Fnv1a64 h;
  if (L.ok) {
    j["key"] = "lattice";
    std::vector<LatticeCell> lc = lattice_cells(cells, L, 2);
    parallel_sort(lc, 2, corner_less);
    unsigned char head[13 + 24], *p = head;
    for (char c : std::string("hulk-digest-1")) *p++ = static_cast<unsigned char>(c);
    for (int a = 0; a < 3; ++a) put(p, std::uint64_t(L.n[a]));
    h.add(head, sizeof head);
    std::map<std::uint32_t, std::size_t> edges;
    bool cubes = true;
    std::vector<unsigned char> buf;
    buf.reserve(28 * 8192);
    for (const LatticeCell& c : lc) {
      unsigned char rec[28], *q = rec;
      put(q, c.x), put(q, c.y), put(q, c.z), put(q, c.sx), put(q, c.sy), put(q, c.sz);
      put(q, static_cast<std::uint32_t>(c.material));
      buf.insert(buf.end(), rec, rec + 28);
      if (buf.size() >= 28 * 8192) h.add(buf.data(), buf.size()), buf.clear();
      auto& m = lat_mat[c.material];
      ++m.first;
      m.second += u128(c.sx) * c.sy * c.sz;
      if (c.sx == c.sy && c.sx == c.sz) ++edges[c.sx];
      else cubes = false;
    }
    h.add(buf.data(), buf.size());
    j["lattice"] = L.n;
    if (cubes) {
      nlohmann::json e = nlohmann::json::object();
      for (auto& [s, n] : edges) e[std::to_string(s)] = n;
      j["edges"] = e;
    }
  } else {
    j["key"] = "exact";
    std::vector<std::uint32_t> order(cells.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
    auto key = [&](std::uint32_t i) {
      const Box3& b = cells.box[i];
      return std::array<std::uint64_t, 6>{ordered(b.lo.x), ordered(b.lo.y), ordered(b.lo.z),
                                          ordered(b.hi.x), ordered(b.hi.y), ordered(b.hi.z)};
    };
    parallel_sort(order, 2, [&](std::uint32_t a, std::uint32_t b) { return key(a) < key(b); });
    const char tag[] = "hulk-digest-1-exact";
    h.add(tag, sizeof tag - 1);
    for (std::uint32_t i : order) {
      const Box3& b = cells.box[i];
      unsigned char rec[52], *q = rec;
      for (double v : {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z}) put(q, std::bit_cast<std::uint64_t>(v));
      put(q, static_cast<std::uint32_t>(cells.material[i]));
      h.add(rec, sizeof rec);
      auto& m = real_mat[cells.material[i]];
      ++m.first;
      m.second += b.volume();
    }
  }
  j["cells"] = cells.size();
  j["box"] = box.empty() ? nlohmann::json(nullptr) : nlohmann::json{box.lo.x, box.lo.y, box.lo.z, box.hi.x, box.hi.y, box.hi.z};
  nlohmann::json mats = nlohmann::json::array();
  if (L.ok) {
    const Vec3 s = L.spacing();
    for (auto& [m, cv] : lat_mat)
      mats.push_back({{"material", m}, {"cells", cv.first}, {"volume", static_cast<double>(cv.second) * (s.x * s.y * s.z)}});
  } else {
    for (auto& [m, cv] : real_mat) mats.push_back({{"material", m}, {"cells", cv.first}, {"volume", cv.second}});
  }
  j["materials"] = mats;
  j["hash"] = h.hex();
  return j;
}

nlohmann::json mesh_digest(const HexMesh& mesh) { return cells_digest(cell_boxes(mesh)); }

nlohmann::json file_digest(const std::string& path, const std::string& material_array) {
  return cells_digest(read_cell_boxes(path, material_array));
}

std::vector<std::string> digest_differences(const nlohmann::json& e, const nlohmann::json& a, double rel_tol) {
  std::vector<std::string> d;
  auto field = [](const nlohmann::json& j, const char* k) { return j.contains(k) ? j[k] : nlohmann::json(); };
  for (const char* k : {"hulk_digest", "key", "cells", "hash", "lattice", "edges"})
    if (field(e, k) != field(a, k))
      d.push_back(std::string(k) + ": expected " + field(e, k).dump() + ", got " + field(a, k).dump());
  const nlohmann::json eb = field(e, "box"), ab = field(a, "box");
  if (eb.is_array() && ab.is_array() && eb.size() == 6 && ab.size() == 6) {
    double ext = 0;
    for (int i = 0; i < 3; ++i) ext = std::max(ext, eb[i + 3].get<double>() - eb[i].get<double>());
    for (int i = 0; i < 6; ++i)
      if (!(std::abs(eb[i].get<double>() - ab[i].get<double>()) <= rel_tol * ext)) {
        d.push_back("box: expected " + eb.dump() + ", got " + ab.dump());
        break;
      }
  } else if (eb != ab) {
    d.push_back("box: expected " + eb.dump() + ", got " + ab.dump());
  }
  std::map<long long, nlohmann::json> em, am;
  for (auto& m : field(e, "materials")) em[m.value("material", 0LL)] = m;
  for (auto& m : field(a, "materials")) am[m.value("material", 0LL)] = m;
  for (auto& [id, m] : em) {
    auto it = am.find(id);
    if (it == am.end()) {
      d.push_back("material " + std::to_string(id) + ": missing");
      continue;
    }
    if (m.value("cells", 0ULL) != it->second.value("cells", 0ULL))
      d.push_back("material " + std::to_string(id) + ": expected " + std::to_string(m.value("cells", 0ULL)) +
                  " cells, got " + std::to_string(it->second.value("cells", 0ULL)));
    const double ev = m.value("volume", 0.0), av = it->second.value("volume", 0.0);
    if (!(std::abs(ev - av) <= rel_tol * std::max(std::abs(ev), std::abs(av))))
      d.push_back("material " + std::to_string(id) + ": expected volume " + nlohmann::json(ev).dump() +
                  ", got " + nlohmann::json(av).dump());
  }
  for (auto& [id, m] : am)
    if (!em.count(id)) d.push_back("material " + std::to_string(id) + ": unexpected");
  return d;
}

}  // namespace hulk
