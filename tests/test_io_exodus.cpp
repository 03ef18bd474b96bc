// Exodus II writer, read back through the Exodus library itself and through meshio + netCDF4.
#include <catch2/catch.hpp>
#include <exodusII.h>

#include <map>
#include <set>
#include <sstream>

#include "hulk/common/error.hpp"
#include "hulk/io/exodus.hpp"
#include "hulk/io/writer.hpp"
#include "io_test_common.hpp"

using namespace hulk;
using namespace iotest;

namespace {

// Independent counts from the forest's own neighbour search and cell boxes.
struct Expected {
  std::map<int, std::size_t> cells_per_material;
  std::size_t box_faces[6] = {0, 0, 0, 0, 0, 0};
  std::size_t box_nodes[6] = {0, 0, 0, 0, 0, 0};
  std::map<std::pair<int, int>, std::set<std::pair<std::uint32_t, int>>> interface;  // (A,B) -> (cell, face)
  std::size_t dropped = 0;
};

Expected expected(const HexMesh& m) {
  Expected e;
  const Forest& f = m.forest();
  const Box3 box = f.box();
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    ++e.cells_per_material[m.material()[c]];
    const Box3 b = m.cell_box(c);
    for (int a = 0; a < 3; ++a) {
      e.box_faces[2 * a] += b.lo[a] == box.lo[a];
      e.box_faces[2 * a + 1] += b.hi[a] == box.hi[a];
    }
    const std::size_t leaf = m.cell_leaf()[c];
    for (int face = 0; face < 6; ++face) {
      bool to_dropped = false;
      for (std::uint32_t nb : f.face_neighbors(leaf, face)) {
        const std::uint32_t o = m.leaf_cell()[nb];
        if (o == HexMesh::kNoCell) {
          to_dropped = true;
          continue;
        }
        const int ma = m.material()[c], mb = m.material()[o];
        if (ma < mb) e.interface[{ma, mb}].insert({std::uint32_t(c), face});
      }
      e.dropped += to_dropped;
    }
  }
  for (const Vec3& p : m.nodes())
    for (int a = 0; a < 3; ++a) {
      e.box_nodes[2 * a] += p[a] == box.lo[a];
      e.box_nodes[2 * a + 1] += p[a] == box.hi[a];
    }
  return e;
}

std::vector<std::string> names(int exoid, ex_entity_type type, int n) {
  std::vector<std::vector<char>> buf(n, std::vector<char>(257, 0));
  std::vector<char*> p;
  for (auto& b : buf) p.push_back(b.data());
  REQUIRE(ex_get_names(exoid, type, p.data()) >= 0);
  std::vector<std::string> out;
  for (auto& b : buf) out.emplace_back(b.data());
  return out;
}

void check_with_exodus_library(const fs::path& file, const HexMesh& m, const Expected& e,
                               const std::string& command) {
  int cpu_ws = 8, io_ws = 0;
  float version = 0;
  const int id = ex_open(file.c_str(), EX_READ, &cpu_ws, &io_ws, &version);
  REQUIRE(id >= 0);
  ex_set_int64_status(id, EX_ALL_INT64_API);
  ex_set_max_name_length(id, 256);
  char title[MAX_LINE_LENGTH + 1];
  std::int64_t dim, nn, ne, nb, nns, nss;
  REQUIRE(ex_get_init(id, title, &dim, &nn, &ne, &nb, &nns, &nss) >= 0);
  REQUIRE(dim == 3);
  REQUIRE(std::size_t(nn) == m.num_nodes());
  REQUIRE(std::size_t(ne) == m.num_cells());
  REQUIRE(std::size_t(nb) == e.cells_per_material.size());
  REQUIRE(nns == 6);

  std::vector<double> x(nn), y(nn), z(nn);
  REQUIRE(ex_get_coord(id, x.data(), y.data(), z.data()) >= 0);
  std::vector<std::int64_t> node_map(nn), elem_map(ne);
  REQUIRE(ex_get_id_map(id, EX_NODE_MAP, node_map.data()) >= 0);
  REQUIRE(ex_get_id_map(id, EX_ELEM_MAP, elem_map.data()) >= 0);
  for (std::int64_t v = 0; v < nn; ++v) {
    const Vec3 p = m.nodes()[node_map[v] - 1];
    REQUIRE(x[v] == p.x);
    REQUIRE(y[v] == p.y);
    REQUIRE(z[v] == p.z);
  }
  std::set<std::int64_t> ids(elem_map.begin(), elem_map.end());
  REQUIRE(ids.size() == m.num_cells());  // every cell exactly once
  REQUIRE(*ids.begin() == 1);
  REQUIRE(*ids.rbegin() == std::int64_t(m.num_cells()));

  std::vector<std::int64_t> bids(nb);
  REQUIRE(ex_get_ids(id, EX_ELEM_BLOCK, bids.data()) >= 0);
  const auto bnames = names(id, EX_ELEM_BLOCK, int(nb));
  std::int64_t first = 0;  // elements are numbered block by block
  std::vector<int> var_index(2, 0);
  int nvars = 0;
  REQUIRE(ex_get_variable_param(id, EX_ELEM_BLOCK, &nvars) >= 0);
  REQUIRE(nvars == 2);
  {
    std::vector<std::vector<char>> vb(2, std::vector<char>(257, 0));
    char* vp[2] = {vb[0].data(), vb[1].data()};
    REQUIRE(ex_get_variable_names(id, EX_ELEM_BLOCK, 2, vp) >= 0);
    REQUIRE(std::string(vp[0]) == "material");
    REQUIRE(std::string(vp[1]) == "level");
  }
  auto it = e.cells_per_material.begin();
  for (std::int64_t b = 0; b < nb; ++b, ++it) {
    REQUIRE(bids[b] == it->first);
    REQUIRE(bnames[b] == m.material_name(int(bids[b])));
    char type[MAX_STR_LENGTH + 1];
    std::int64_t nel, npe, ned, nfa, nat;
    REQUIRE(ex_get_block(id, EX_ELEM_BLOCK, bids[b], type, &nel, &npe, &ned, &nfa, &nat) >= 0);
    REQUIRE(std::string(type) == "HEX8");
    REQUIRE(std::size_t(nel) == it->second);
    REQUIRE(npe == 8);
    std::vector<std::int64_t> conn(8 * nel);
    REQUIRE(ex_get_conn(id, EX_ELEM_BLOCK, bids[b], conn.data(), nullptr, nullptr) >= 0);
    std::vector<double> mat(nel), lev(nel);
    REQUIRE(ex_get_var(id, 1, EX_ELEM_BLOCK, 1, bids[b], nel, mat.data()) >= 0);
    REQUIRE(ex_get_var(id, 1, EX_ELEM_BLOCK, 2, bids[b], nel, lev.data()) >= 0);
    for (std::int64_t k = 0; k < nel; ++k) {
      const std::size_t cell = std::size_t(elem_map[first + k] - 1);
      REQUIRE(m.material()[cell] == bids[b]);
      REQUIRE(mat[k] == double(bids[b]));
      REQUIRE(lev[k] == double(m.level()[cell]));
      for (int j = 0; j < 8; ++j) REQUIRE(conn[8 * k + j] == std::int64_t(m.hex(cell)[j]) + 1);
    }
    first += nel;
  }

  // Node sets and side sets by name.
  const auto nsn = names(id, EX_NODE_SET, 6);
  for (int s = 0; s < 6; ++s) {
    REQUIRE(nsn[s] == kBoxSideName[s]);
    std::int64_t n, ndf;
    REQUIRE(ex_get_set_param(id, EX_NODE_SET, s + 1, &n, &ndf) >= 0);
    REQUIRE(std::size_t(n) == e.box_nodes[s]);
  }
  const auto ssn = names(id, EX_SIDE_SET, int(nss));
  std::size_t expect_sets = 6 + (e.dropped ? 1 : 0) + e.interface.size();
  REQUIRE(std::size_t(nss) == expect_sets);
  std::vector<std::int64_t> sids(nss);
  REQUIRE(ex_get_ids(id, EX_SIDE_SET, sids.data()) >= 0);
  std::size_t matched_interfaces = 0;
  for (std::int64_t s = 0; s < nss; ++s) {
    std::int64_t n, ndf;
    REQUIRE(ex_get_set_param(id, EX_SIDE_SET, sids[s], &n, &ndf) >= 0);
    std::vector<std::int64_t> el(n), si(n);
    if (n) REQUIRE(ex_get_set(id, EX_SIDE_SET, sids[s], el.data(), si.data()) >= 0);
    if (s < 6) {
      REQUIRE(ssn[s] == kBoxSideName[s]);
      REQUIRE(std::size_t(n) == e.box_faces[s]);
      for (std::int64_t k = 0; k < n; ++k) {
        REQUIRE(si[k] == io::kExodusHexSide[s]);
        const Box3 b = m.cell_box(std::size_t(elem_map[el[k] - 1] - 1));
        const int a = int(s) / 2;
        REQUIRE((s & 1 ? b.hi[a] == m.forest().box().hi[a] : b.lo[a] == m.forest().box().lo[a]));
      }
    } else if (ssn[s] == "dropped_boundary") {
      REQUIRE(std::size_t(n) == e.dropped);
    } else {
      for (auto& [pair, faces] : e.interface) {
        if (ssn[s] != m.material_name(pair.first) + "_to_" + m.material_name(pair.second)) continue;
        ++matched_interfaces;
        REQUIRE(std::size_t(n) == faces.size());
        const int to_exo[6] = {4, 2, 1, 3, 5, 6};
        for (std::int64_t k = 0; k < n; ++k) {
          const std::uint32_t cell = std::uint32_t(elem_map[el[k] - 1] - 1);
          int face = -1;
          for (int f = 0; f < 6; ++f) face = to_exo[f] == si[k] ? f : face;
          REQUIRE(faces.count({cell, face}) == 1);
        }
      }
    }
  }
  REQUIRE(matched_interfaces == e.interface.size());

  // QA and info records carry the version and the command line.
  REQUIRE(ex_inquire_int(id, EX_INQ_QA) == 1);
  char* qa[1][4];
  std::vector<std::vector<char>> qbuf(4, std::vector<char>(MAX_STR_LENGTH + 1, 0));
  for (int i = 0; i < 4; ++i) qa[0][i] = qbuf[i].data();
  REQUIRE(ex_get_qa(id, qa) >= 0);
  REQUIRE(std::string(qa[0][0]) == "hulk-robust");
  REQUIRE(std::string(qa[0][1]) == HULK_VERSION);
  const int ninfo = int(ex_inquire_int(id, EX_INQ_INFO));
  std::vector<std::vector<char>> ibuf(ninfo, std::vector<char>(MAX_LINE_LENGTH + 1, 0));
  std::vector<char*> ip;
  for (auto& b : ibuf) ip.push_back(b.data());
  REQUIRE(ex_get_info(id, ip.data()) >= 0);
  // Records are broken at spaces: joined with spaces they give the text back, and no word of
  // the command line (all shorter than a record) is cut.
  std::string all;
  std::set<std::string> words_in_records;
  for (auto& b : ibuf) {
    const std::string rec = b.data();
    REQUIRE(rec.size() <= std::size_t(MAX_LINE_LENGTH));
    all += (all.empty() ? "" : " ") + rec;
    std::istringstream ws(rec);
    for (std::string w; ws >> w;) words_in_records.insert(w);
  }
  REQUIRE(all.find("command: " + command) != std::string::npos);
  std::istringstream cs(command);
  for (std::string w; cs >> w;) REQUIRE(words_in_records.count(w) == 1);
  REQUIRE(all.find("hanging nodes") != std::string::npos);
  ex_close(id);
}

const char* kMeshio = R"PY(
import json, sys
import numpy as np
import meshio
import netCDF4
m = meshio.read(sys.argv[1])
out = {"points": int(len(m.points)), "blocks": [], "material": [], "level": []}
for c in m.cells:
    out["blocks"].append([c.type, int(len(c.data))])
for a in m.cell_data.get("material", []):
    out["material"].append(sorted(set(int(v) for v in np.asarray(a))))
for a in m.cell_data.get("level", []):
    out["level"].append(int(np.asarray(a).max()))
out["xmin"] = float(m.points[:, 0].min()); out["zmax"] = float(m.points[:, 2].max())
d = netCDF4.Dataset(sys.argv[1])
def strings(var):
    return ["".join(ch.decode() for ch in row if ch != b"" and ch != b"\x00") for row in np.asarray(d.variables[var][:]).astype("S1")]
out["eb_names"] = strings("eb_names")
out["ss_names"] = strings("ss_names")
out["ss_sizes"] = [int(d.dimensions["num_side_ss%d" % (i + 1)].size) if ("num_side_ss%d" % (i + 1)) in d.dimensions else 0 for i in range(len(out["ss_names"]))]
out["eb_prop1"] = [int(v) for v in d.variables["eb_prop1"][:]]
json.dump(out, open(sys.argv[2], "w"))
)PY";

}  // namespace

TEST_CASE("Exodus: read back through the Exodus library and meshio/netCDF4", "[io][exodus]") {
  for (bool drop : {false, true}) {
    HexMesh m = sample_mesh(drop);
    REQUIRE(m.num_cells() > 1000);
    const Expected e = expected(m);
    REQUIRE(e.interface.size() == (drop ? 1u : 3u));
    REQUIRE(std::set<int>(m.level().begin(), m.level().end()).size() >= 3);
    const fs::path dir = work_dir("test_io_exodus");
    const fs::path file = dir / (drop ? "drop.exo" : "full.exo");
    io::WriteOptions o;
    o.command_line = "hulk-robust mesh --solid 'a b.stl' --solid west=/data/projects/basin/formations/"
                     "upper_sandstone_west.stl --solid east=/data/projects/basin/formations/upper_sandstone_east.stl "
                     "--cycles 4 --eps-factor 0.005 -o " + file.filename().string();
    io::write_mesh(file.string(), m, o);
    check_with_exodus_library(file, m, e, o.command_line);

    auto j = run_python(dir, "read_exodus.py", kMeshio, file.string(), file.string() + ".json");
    REQUIRE(j["points"].get<std::size_t>() == m.num_nodes());
    REQUIRE(j["blocks"].size() == e.cells_per_material.size());
    std::size_t b = 0;
    for (auto& [mid, count] : e.cells_per_material) {
      REQUIRE(j["blocks"][b][0] == "hexahedron");
      REQUIRE(j["blocks"][b][1].get<std::size_t>() == count);
      REQUIRE(j["material"][b] == nlohmann::json::array({mid}));
      REQUIRE(j["eb_names"][b] == m.material_name(mid));
      REQUIRE(j["eb_prop1"][b].get<int>() == mid);
      ++b;
    }
    REQUIRE(j["xmin"].get<double>() == -10.0);
    REQUIRE(j["zmax"].get<double>() == (drop ? Approx(7.0).margin(10.0) : Approx(7.0)));
    for (int s = 0; s < 6; ++s) {
      REQUIRE(j["ss_names"][s] == kBoxSideName[s]);
      REQUIRE(j["ss_sizes"][s].get<std::size_t>() == e.box_faces[s]);
    }
    // ncdump parses the file too (netCDF's own tool).
    const std::string cmd = "ncdump -h " + file.string() + " > " + file.string() + ".cdl";
    REQUIRE(std::system(cmd.c_str()) == 0);
    REQUIRE(slurp(file.string() + ".cdl").find("connect1") != std::string::npos);
  }
}

TEST_CASE("Exodus: ids, atomic replacement and bad input", "[io][exodus]") {
  const fs::path dir = work_dir("test_io_exodus") / "atomic";
  fs::remove_all(dir);
  fs::create_directories(dir);
  HexMesh m = structured_mesh(3, 2, 2, 1);
  const fs::path p = dir / "grid.e";
  REQUIRE(io::format_from_path(p.string()) == io::Format::Exodus);
  io::WriteOptions bad;
  bad.fail_after_bytes = 1;
  REQUIRE_THROWS_AS(io::write_mesh(p.string(), m, bad), OutputError);
  REQUIRE(!fs::exists(p));
  REQUIRE(temp_files(dir) == 0);
  io::write_mesh(p.string(), m);
  const std::string before = slurp(p);
  REQUIRE_THROWS_AS(io::write_mesh(p.string(), m, bad), OutputError);
  REQUIRE(slurp(p) == before);
  REQUIRE(temp_files(dir) == 0);
  // --format override writes Exodus under any name.
  io::WriteOptions fo;
  fo.format = io::format_from_name("exodus");
  io::write_mesh((dir / "grid.data").string(), m, fo);
  REQUIRE(slurp(dir / "grid.data").substr(0, 3) == "CDF");
  // Material 0 (the usual background id) is a valid block id, read back by meshio too.
  {
    Forest g(Box3{{0, 0, 0}, {2, 1, 1}}, 2, 1, 1, 2);
    std::vector<std::int32_t> mz{0, 5};
    HexMesh zm(g, mz, {}, {{0, "background"}, {5, "ore"}});
    const fs::path zp = dir / "zero.exo";
    io::write_mesh(zp.string(), zm);
    int cpu_ws = 8, io_ws = 0;
    float version = 0;
    const int id = ex_open(zp.c_str(), EX_READ, &cpu_ws, &io_ws, &version);
    REQUIRE(id >= 0);
    std::int64_t ids[2] = {-7, -7};
    ex_set_int64_status(id, EX_ALL_INT64_API);
    REQUIRE(ex_get_ids(id, EX_ELEM_BLOCK, ids) >= 0);
    REQUIRE(ids[0] == 0);
    REQUIRE(ids[1] == 5);
    ex_close(id);
    auto j = run_python(dir, "read_exodus.py", kMeshio, zp.string(), zp.string() + ".json");
    REQUIRE(j["eb_prop1"] == nlohmann::json::array({0, 5}));
    REQUIRE(j["material"] == nlohmann::json::array({nlohmann::json::array({0}), nlohmann::json::array({5})}));
  }
  // Negative material ids cannot be Exodus block ids.
  Forest f(Box3{{0, 0, 0}, {1, 1, 1}}, 2, 1, 1, 2);
  std::vector<std::int32_t> mat{-1, 2};
  HexMesh neg(f, mat);
  REQUIRE_THROWS_AS(io::write_mesh((dir / "neg.exo").string(), neg), ModelError);
  REQUIRE(temp_files(dir) == 0);
}
