// Exodus II writer through the Exodus C library (libexoIIv2c, API 6.02).
#include "hulk/io/exodus.hpp"

#include <exodusII.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <stdexcept>

#include "hulk/common/error.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/writer.hpp"
#include "mesh_common.hpp"

namespace hulk::io {

namespace {

// One open Exodus file under the temporary name of an AtomicFile; removed unless committed.
class ExoFile {
 public:
  ExoFile(const std::string& path, int mode) : path_(path), file_(path) {
    int cpu_ws = sizeof(double), io_ws = sizeof(double);
    ex_opts(EX_DEFAULT);  // report errors by return code, print nothing, never abort
    id_ = ex_create(file_.external_path().c_str(), mode | EX_CLOBBER, &cpu_ws, &io_ws);
    if (id_ < 0) fail("ex_create");
  }
  ~ExoFile() {
    if (id_ >= 0) ex_close(id_);
  }
  int id() const { return id_; }
  void check(int rc, const char* what) const {
    if (rc < 0) fail(what);
  }
  [[noreturn]] void fail(const char* what) const {
    const char *msg = nullptr, *func = nullptr;
    int code = 0;
    ex_get_err(&msg, &func, &code);
    throw OutputError("Exodus: " + std::string(what) + " failed for '" + path_ + "'" +
                      (msg && *msg ? ": " + std::string(msg) : std::string()));
  }
  void commit() {
    const int rc = ex_close(id_);
    id_ = -1;
    if (rc < 0) fail("ex_close");
    file_.commit();
  }

 private:
  std::string path_;
  AtomicFile file_;
  int id_ = -1;
};

std::vector<char*> c_strings(std::vector<std::string>& v) {
  std::vector<char*> p;
  for (auto& s : v) p.push_back(s.data());
  return p;
}

// Lines of at most `width` characters (Exodus info records are 80), broken at spaces; a word
// longer than a line (a long path) is the only thing ever cut, at the width.
void wrap(std::vector<std::string>& out, const std::string& text, std::size_t width) {
  const std::size_t first = out.size();
  std::string line;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t end = std::min(text.find(' ', i), text.size());
    std::string word = text.substr(i, end - i);
    i = end + 1;
    if (word.empty()) continue;
    while (word.size() > width) {
      if (!line.empty()) out.push_back(line), line.clear();
      out.push_back(word.substr(0, width));
      word.erase(0, width);
    }
    if (!line.empty() && line.size() + 1 + word.size() > width) out.push_back(line), line.clear();
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty() || out.size() == first) out.push_back(line);
}

}  // namespace

void write_exodus(const std::string& path, const HexMesh& mesh, const WriteOptions& opts) {
  const std::size_t nn = mesh.num_nodes(), nc = mesh.num_cells();
  for (const Material& m : mesh.materials())
    if (m.id < 0)
      throw ModelError("Exodus output '" + path + "': material '" + m.name + "' has id " +
                       std::to_string(m.id) + "; Exodus block ids must be >= 0");

  // Blocks: materials that have cells, in id order; element order is block by block.
  std::map<std::int32_t, std::vector<std::uint32_t>> blocks;
  for (std::uint32_t c = 0; c < nc; ++c) blocks[mesh.material()[c]].push_back(c);
  std::vector<std::int64_t> elem_pos(nc);  // cell -> 1-based element number in the file
  std::vector<std::int64_t> elem_map;
  elem_map.reserve(nc);
  for (auto& [id, cells] : blocks)
    for (std::uint32_t c : cells) {
      elem_map.push_back(std::int64_t(c) + 1);
      elem_pos[c] = std::int64_t(elem_map.size());
    }

  // Side sets: box faces, dropped boundary, material pairs.
  struct SideSet {
    std::string name;
    std::vector<std::int64_t> elems, sides;
  };
  std::vector<SideSet> sides(6);
  for (int s = 0; s < 6; ++s) sides[s].name = kBoxSideName[s];
  for (const BoundaryFace& b : mesh.boundary()) {
    sides[b.face].elems.push_back(elem_pos[b.cell]);
    sides[b.face].sides.push_back(kExodusHexSide[b.face]);
  }
  const auto dropped = detail::dropped_faces(mesh);
  if (!dropped.empty()) {
    SideSet d{"dropped_boundary", {}, {}};
    for (const BoundaryFace& b : dropped) {
      d.elems.push_back(elem_pos[b.cell]);
      d.sides.push_back(kExodusHexSide[b.face]);
    }
    sides.push_back(std::move(d));
  }
  if (opts.material_sidesets) {
    const auto faces = detail::material_interfaces(mesh);
    for (std::size_t i = 0; i < faces.size(); ++i) {
      if (i == 0 || faces[i].material != faces[i - 1].material || faces[i].other != faces[i - 1].other)
        sides.push_back({mesh.material_name(faces[i].material) + "_to_" +
                             mesh.material_name(faces[i].other), {}, {}});
      sides.back().elems.push_back(elem_pos[faces[i].cell]);
      sides.back().sides.push_back(kExodusHexSide[faces[i].face]);
    }
  }

  // Node sets on the six box faces (hanging nodes on a face included).
  std::vector<std::vector<std::int64_t>> node_sets(6);
  const Forest& f = mesh.forest();
  for (std::size_t v = 0; v < nn; ++v)
    for (int a = 0; a < 3; ++a) {
      const std::uint32_t c = mesh.node_lattice()[v][a];
      if (c == 0) node_sets[2 * a].push_back(std::int64_t(v) + 1);
      if (c == f.lattice_extent(a)) node_sets[2 * a + 1].push_back(std::int64_t(v) + 1);
    }

  // Names longer than Exodus' default 32 characters need a wider name dimension.
  std::size_t name_len = 32;
  for (const Material& m : mesh.materials()) name_len = std::max(name_len, m.name.size());
  for (const SideSet& s : sides) name_len = std::max(name_len, s.name.size());
  name_len = std::min<std::size_t>(name_len, 255);

  const bool big = nn > 0x7fffffffu || 8 * nc > 0x7fffffffu;
  int mode = EX_ALL_INT64_API | (big ? (EX_NETCDF4 | EX_ALL_INT64_DB) : EX_LARGE_MODEL);
  ExoFile exo(path, mode);
  const int id = exo.id();
  exo.check(ex_set_max_name_length(id, int(name_len)), "ex_set_max_name_length");
  std::string title = opts.title.substr(0, MAX_LINE_LENGTH);
  exo.check(ex_put_init(id, title.c_str(), 3, std::int64_t(nn), std::int64_t(nc),
                        std::int64_t(blocks.size()), 6, std::int64_t(sides.size())),
            "ex_put_init");

  // QA and info records.
  {
    std::time_t t = std::time(nullptr);
    if (const char* sde = std::getenv("SOURCE_DATE_EPOCH")) t = std::time_t(std::atoll(sde));
    std::tm tm{};
    gmtime_r(&t, &tm);
    char date[MAX_STR_LENGTH + 1], clock[MAX_STR_LENGTH + 1];
    std::strftime(date, sizeof date, "%Y/%m/%d", &tm);
    std::strftime(clock, sizeof clock, "%H:%M:%S", &tm);
    std::string qa[4] = {"hulk-robust", HULK_VERSION, date, clock};
    char* rec[1][4];
    for (int i = 0; i < 4; ++i) rec[0][i] = qa[i].data();
    exo.check(ex_put_qa(id, 1, rec), "ex_put_qa");

    std::vector<std::string> info;
    info.push_back("hulk-robust " HULK_VERSION " adaptive hexahedral mesh (HULK octree)");
    wrap(info, "command: " + (opts.command_line.empty() ? std::string("(library call)")
                                                        : opts.command_line),
         MAX_LINE_LENGTH);
    const auto hanging = detail::hanging_nodes(mesh);
    wrap(info, "non-conforming at level jumps: " + std::to_string(hanging.size()) +
                   " hanging nodes, " + std::to_string(detail::level_jumps(mesh)) +
                   " coarse-fine face contacts; element ids = cell index + 1",
         MAX_LINE_LENGTH);
    auto p = c_strings(info);
    exo.check(ex_put_info(id, int(p.size()), p.data()), "ex_put_info");
  }

  {
    std::vector<double> x(nn), y(nn), z(nn);
    for (std::size_t v = 0; v < nn; ++v) {
      const Vec3& p = mesh.nodes()[v];
      x[v] = p.x, y[v] = p.y, z[v] = p.z;
    }
    exo.check(ex_put_coord(id, x.data(), y.data(), z.data()), "ex_put_coord");
    std::vector<std::string> cn{"x", "y", "z"};
    auto p = c_strings(cn);
    exo.check(ex_put_coord_names(id, p.data()), "ex_put_coord_names");
    std::vector<std::int64_t> node_map(nn);
    for (std::size_t v = 0; v < nn; ++v) node_map[v] = std::int64_t(v) + 1;
    exo.check(ex_put_id_map(id, EX_NODE_MAP, node_map.data()), "ex_put_id_map(nodes)");
  }

  for (auto& [bid, cells] : blocks) {
    exo.check(ex_put_block(id, EX_ELEM_BLOCK, bid, "HEX8", std::int64_t(cells.size()), 8, 0, 0, 0),
              "ex_put_block");
    std::vector<std::int64_t> conn(8 * cells.size());
    for (std::size_t e = 0; e < cells.size(); ++e)
      for (int k = 0; k < 8; ++k) conn[8 * e + k] = std::int64_t(mesh.hex(cells[e])[k]) + 1;
    exo.check(ex_put_conn(id, EX_ELEM_BLOCK, bid, conn.data(), nullptr, nullptr), "ex_put_conn");
    const std::string name = mesh.material_name(bid).substr(0, name_len);
    exo.check(ex_put_name(id, EX_ELEM_BLOCK, bid, name.c_str()), "ex_put_name(block)");
  }
  exo.check(ex_put_id_map(id, EX_ELEM_MAP, elem_map.data()), "ex_put_id_map(elements)");

  for (int s = 0; s < 6; ++s) {
    exo.check(ex_put_set_param(id, EX_NODE_SET, s + 1, std::int64_t(node_sets[s].size()), 0),
              "ex_put_set_param(node set)");
    if (!node_sets[s].empty())
      exo.check(ex_put_set(id, EX_NODE_SET, s + 1, node_sets[s].data(), nullptr), "ex_put_set(node set)");
    exo.check(ex_put_name(id, EX_NODE_SET, s + 1, kBoxSideName[s]), "ex_put_name(node set)");
  }
  for (std::size_t s = 0; s < sides.size(); ++s) {
    const ex_entity_id sid = ex_entity_id(s + 1);
    exo.check(ex_put_set_param(id, EX_SIDE_SET, sid, std::int64_t(sides[s].elems.size()), 0),
              "ex_put_set_param(side set)");
    if (!sides[s].elems.empty())
      exo.check(ex_put_set(id, EX_SIDE_SET, sid, sides[s].elems.data(), sides[s].sides.data()),
                "ex_put_set(side set)");
    const std::string name = sides[s].name.substr(0, name_len);
    exo.check(ex_put_name(id, EX_SIDE_SET, sid, name.c_str()), "ex_put_name(side set)");
  }

  // Element variables at one time step: material id and refinement level.
  if (!blocks.empty()) {
    exo.check(ex_put_variable_param(id, EX_ELEM_BLOCK, 2), "ex_put_variable_param");
    std::vector<std::string> vn{"material", "level"};
    auto p = c_strings(vn);
    exo.check(ex_put_variable_names(id, EX_ELEM_BLOCK, 2, p.data()), "ex_put_variable_names");
    const double t0 = 0.0;
    exo.check(ex_put_time(id, 1, &t0), "ex_put_time");
    for (auto& [bid, cells] : blocks) {
      std::vector<double> mat(cells.size(), double(bid)), lev(cells.size());
      for (std::size_t e = 0; e < cells.size(); ++e) lev[e] = mesh.level()[cells[e]];
      exo.check(ex_put_var(id, 1, EX_ELEM_BLOCK, 1, bid, std::int64_t(cells.size()), mat.data()),
                "ex_put_var(material)");
      exo.check(ex_put_var(id, 1, EX_ELEM_BLOCK, 2, bid, std::int64_t(cells.size()), lev.data()),
                "ex_put_var(level)");
    }
  }
  if (opts.fail_after_bytes) throw OutputError("write failed for '" + path + "': simulated I/O error");
  exo.commit();
}

}  // namespace hulk::io
