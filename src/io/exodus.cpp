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
#include "hulk/hexmesh/conforming.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "mesh_common.hpp"

namespace hulk::io {

namespace {

// One open Exodus file under a temporary name; closed and removed unless committed.
class ExoFile {
 public:
  ExoFile(const std::string& path, int mode) : path_(path), temp_(detail::temp_name(path)) {
    int cpu_ws = sizeof(double), io_ws = sizeof(double);
    ex_opts(EX_DEFAULT);  // report errors by return code, print nothing, never abort
    id_ = ex_create(temp_.c_str(), mode | EX_NOCLOBBER, &cpu_ws, &io_ws);
    if (id_ < 0) fail("ex_create");
  }
  ~ExoFile() {
    if (id_ >= 0) ex_close(id_);
    if (!committed_) ::unlink(temp_.c_str());
  }
  int id() const { return id_; }
  void check(int rc, const char* what) const {
    if (rc < 0) fail(what);
  }
  [[noreturn]] void fail(const char* what) const {
    const char *msg = nullptr, *func = nullptr;
    int code = 0;
    ex_get_err(&msg, &func, &code);
    throw std::runtime_error("Exodus: " + std::string(what) + " failed for '" + path_ + "'" +
                             (msg && *msg ? ": " + std::string(msg) : std::string()));
  }
  void commit() {
    const int rc = ex_close(id_);
    id_ = -1;
    if (rc < 0) fail("ex_close");
    if (::rename(temp_.c_str(), path_.c_str()) != 0)
      throw std::runtime_error("cannot rename temporary file to '" + path_ + "'");
    committed_ = true;
  }

 private:
  std::string path_, temp_;
  int id_ = -1;
  bool committed_ = false;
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

// The file's content, whatever the element types.
struct Block {
  std::int64_t id = 0;
  const char* type = "HEX8";
  int nodes_per = 8;
  std::string name;
  std::vector<std::uint32_t> elems;  // mesh cell/element indices
};
struct SideSet {
  std::string name;
  std::vector<std::int64_t> elems, sides;
};

template <class Mesh, class Nodes>
void write_content(const std::string& path, const Mesh& mesh, Nodes elem_nodes,
                   const std::vector<Block>& blocks, const std::vector<std::int64_t>& elem_pos,
                   const std::vector<SideSet>& sides, const std::vector<std::string>& notes,
                   const std::array<std::uint32_t, 3>& extent, const WriteOptions& opts) {
  const std::size_t nn = mesh.num_nodes(), nc = mesh.num_cells();
  std::vector<std::int64_t> elem_map(nc);  // file position -> mesh index + 1
  for (std::size_t c = 0; c < nc; ++c) elem_map[elem_pos[c] - 1] = std::int64_t(c) + 1;

  // Node sets on the six box faces (hanging nodes on a face included).
  std::vector<std::vector<std::int64_t>> node_sets(6);
  for (std::size_t v = 0; v < nn; ++v)
    for (int a = 0; a < 3; ++a) {
      const std::uint32_t c = mesh.node_lattice()[v][a];
      if (c == 0) node_sets[2 * a].push_back(std::int64_t(v) + 1);
      if (c == extent[a]) node_sets[2 * a + 1].push_back(std::int64_t(v) + 1);
    }

  // Names longer than Exodus' default 32 characters need a wider name dimension.
  std::size_t name_len = 32;
  for (const Block& b : blocks) name_len = std::max(name_len, b.name.size());
  for (const SideSet& s : sides) name_len = std::max(name_len, s.name.size());
  name_len = std::min<std::size_t>(name_len, 255);

  const bool big = nn > 0x7fffffffu || mesh.connectivity().size() > 0x7fffffffu;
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
    for (const std::string& n : notes) wrap(info, n, MAX_LINE_LENGTH);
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

  for (const Block& b : blocks) {
    exo.check(ex_put_block(id, EX_ELEM_BLOCK, b.id, b.type, std::int64_t(b.elems.size()), b.nodes_per, 0, 0, 0),
              "ex_put_block");
    std::vector<std::int64_t> conn;
    conn.reserve(std::size_t(b.nodes_per) * b.elems.size());
    for (std::uint32_t e : b.elems)
      for (std::uint32_t v : elem_nodes(e)) conn.push_back(std::int64_t(v) + 1);
    exo.check(ex_put_conn(id, EX_ELEM_BLOCK, b.id, conn.data(), nullptr, nullptr), "ex_put_conn");
    const std::string name = b.name.substr(0, name_len);
    exo.check(ex_put_name(id, EX_ELEM_BLOCK, b.id, name.c_str()), "ex_put_name(block)");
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
    for (const Block& b : blocks) {
      std::vector<double> mat(b.elems.size()), lev(b.elems.size());
      for (std::size_t e = 0; e < b.elems.size(); ++e) {
        mat[e] = mesh.material()[b.elems[e]];
        lev[e] = mesh.level()[b.elems[e]];
      }
      exo.check(ex_put_var(id, 1, EX_ELEM_BLOCK, 1, b.id, std::int64_t(b.elems.size()), mat.data()),
                "ex_put_var(material)");
      exo.check(ex_put_var(id, 1, EX_ELEM_BLOCK, 2, b.id, std::int64_t(b.elems.size()), lev.data()),
                "ex_put_var(level)");
    }
  }
  if (opts.fail_after_bytes) throw std::runtime_error("write failed for '" + path + "': simulated I/O error");
  exo.commit();
}

template <class Mesh>
void require_nonnegative_ids(const std::string& path, const Mesh& mesh) {
  for (const Material& m : mesh.materials())
    if (m.id < 0)
      throw ModelError("Exodus output '" + path + "': material '" + m.name + "' has id " +
                       std::to_string(m.id) + "; Exodus block ids must be >= 0");
}

// Element positions in the file (1-based): block by block.
std::vector<std::int64_t> positions(const std::vector<Block>& blocks, std::size_t n) {
  std::vector<std::int64_t> pos(n);
  std::int64_t next = 0;
  for (const Block& b : blocks)
    for (std::uint32_t e : b.elems) pos[e] = ++next;
  return pos;
}

}  // namespace

void write_exodus(const std::string& path, const HexMesh& mesh, const WriteOptions& opts) {
  require_nonnegative_ids(path, mesh);
  // Blocks: materials that have cells, in id order; element order is block by block.
  std::map<std::int32_t, std::vector<std::uint32_t>> by_material;
  for (std::uint32_t c = 0; c < mesh.num_cells(); ++c) by_material[mesh.material()[c]].push_back(c);
  std::vector<Block> blocks;
  for (auto& [id, cells] : by_material) blocks.push_back({id, "HEX8", 8, mesh.material_name(id), std::move(cells)});
  const std::vector<std::int64_t> elem_pos = positions(blocks, mesh.num_cells());

  // Side sets: box faces, dropped boundary, material pairs.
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
  const auto hanging = detail::hanging_nodes(mesh);
  const std::string note = "non-conforming at level jumps: " + std::to_string(hanging.size()) +
                           " hanging nodes, " + std::to_string(detail::level_jumps(mesh)) +
                           " coarse-fine face contacts; element ids = cell index + 1";
  const Forest& f = mesh.forest();
  write_content(path, mesh, [&](std::uint32_t c) { return mesh.hex(c); }, blocks, elem_pos, sides,
                {note}, {f.lattice_extent(0), f.lattice_extent(1), f.lattice_extent(2)}, opts);
}

std::int64_t exodus_block_stride(std::span<const Material> materials) {
  std::int64_t k = 10;
  const std::int64_t hi = materials.empty() ? 0 : materials.back().id;
  while (k <= hi) k *= 10;
  return k;
}

void write_exodus(const std::string& path, const ConformingMesh& mesh, const WriteOptions& opts) {
  require_nonnegative_ids(path, mesh);
  static constexpr const char* kSuffix[kElementTypes] = {"", "_pyramid5", "_tet4"};
  static constexpr const char* kExoType[kElementTypes] = {"HEX8", "PYRAMID", "TETRA"};  // names meshio and SEACAS know
  const std::int64_t stride = exodus_block_stride(mesh.materials());
  std::map<std::pair<int, std::int32_t>, std::vector<std::uint32_t>> by_type;
  for (std::uint32_t e = 0; e < mesh.num_cells(); ++e)
    by_type[{int(mesh.type(e)), mesh.material()[e]}].push_back(e);
  std::vector<Block> blocks;
  for (auto& [key, elems] : by_type) {
    const auto [t, id] = key;
    blocks.push_back({std::int64_t(id) + t * stride, kExoType[t], kElementNodes[t],
                      mesh.material_name(id) + kSuffix[t], std::move(elems)});
  }
  const std::vector<std::int64_t> elem_pos = positions(blocks, mesh.num_cells());
  auto exo_side = [&](const std::uint32_t e, int side) {
    return mesh.type(e) == ElementType::Hex8 ? kExodusHexSide[side] : side + 1;
  };
  auto add = [&](SideSet& s, std::uint32_t e, int side) {
    s.elems.push_back(elem_pos[e]);
    s.sides.push_back(exo_side(e, side));
  };
  std::vector<SideSet> sides(6);
  for (int s = 0; s < 6; ++s) {
    sides[s].name = kBoxSideName[s];
    for (const ElementSide& x : mesh.box_sides(s)) add(sides[s], x.element, x.side);
  }
  if (!mesh.dropped_sides().empty()) {
    sides.push_back({"dropped_boundary", {}, {}});
    for (const ElementSide& x : mesh.dropped_sides()) add(sides.back(), x.element, x.side);
  }
  if (opts.material_sidesets) {
    const auto& faces = mesh.interface_sides();
    for (std::size_t i = 0; i < faces.size(); ++i) {
      if (i == 0 || faces[i].material != faces[i - 1].material || faces[i].other != faces[i - 1].other)
        sides.push_back({mesh.material_name(faces[i].material) + "_to_" + mesh.material_name(faces[i].other), {}, {}});
      add(sides.back(), faces[i].element, faces[i].side);
    }
  }
  const ConformingStats& st = mesh.stats();
  const std::string note =
      "conforming: " + std::to_string(st.transition_cells) + " cells with hanging nodes split into " +
      std::to_string(st.count[1]) + " PYRAMID and " + std::to_string(st.count[2]) +
      " TETRA; block id = material id (HEX8), + " + std::to_string(stride) + " (PYRAMID), + " +
      std::to_string(2 * stride) + " (TETRA); element ids = element index + 1";
  write_content(path, mesh, [&](std::uint32_t e) { return mesh.element(e); }, blocks, elem_pos, sides,
                {note}, mesh.lattice_extent(), opts);
}

}  // namespace hulk::io
