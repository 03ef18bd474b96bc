// Legacy VTK writer: binary big-endian sections, converted in bounded chunks while streaming.
#include "hulk/io/vtk.hpp"

#include <bit>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "hulk/hexmesh/conforming.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "mesh_common.hpp"

namespace hulk::io {

namespace {

std::uint32_t be32(std::uint32_t v) {
  return std::endian::native == std::endian::big ? v : __builtin_bswap32(v);
}
std::uint64_t be64(std::uint64_t v) {
  return std::endian::native == std::endian::big ? v : __builtin_bswap64(v);
}

// Names are whitespace-delimited tokens in legacy VTK; encode like VTK's writer does.
std::string encode_name(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '_' || c == '-' || c == '.') {
      out += char(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out.empty() ? "unnamed" : out;
}

// Streams big-endian 32-bit words through a bounded buffer.
class WordWriter {
 public:
  explicit WordWriter(AtomicFile& f) : f_(f) { buf_.reserve(kChunk); }
  void put(std::uint32_t v) {
    buf_.push_back(be32(v));
    if (buf_.size() == kChunk) flush();
  }
  void flush() {
    if (!buf_.empty()) f_.write(buf_.data(), buf_.size() * 4);
    buf_.clear();
  }

 private:
  static constexpr std::size_t kChunk = 1 << 18;
  AtomicFile& f_;
  std::vector<std::uint32_t> buf_;
};

// ASCII version 3.0, the variant deal.II's GridIn::read_vtk reads: material ids first as
// `MaterialID` (deal.II's name, int), then `MaterialIDs` and `level`; no FIELD data (deal.II takes
// FIELD arrays as cell data and refuses the one-value material name arrays).
template <class Mesh, class Nodes, class Type>
void write_vtk_ascii3(AtomicFile& out, const Mesh& mesh, Nodes cell_nodes, Type cell_type,
                      const std::string& title) {
  using detail::fmt_double;
  const std::size_t np = mesh.num_nodes(), nc = mesh.num_cells();
  out.write("# vtk DataFile Version 3.0\n" + title + "\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS " +
            std::to_string(np) + " double\n");
  std::string s;
  auto flush = [&](bool force) {
    if (force || s.size() > (1u << 16)) out.write(s), s.clear();
  };
  for (const Vec3& p : mesh.nodes()) {
    s += fmt_double(p.x) + " " + fmt_double(p.y) + " " + fmt_double(p.z) + "\n";
    flush(false);
  }
  s += "CELLS " + std::to_string(nc) + " " + std::to_string(nc + mesh.connectivity().size()) + "\n";
  for (std::size_t c = 0; c < nc; ++c) {
    const auto nodes = cell_nodes(c);
    s += std::to_string(nodes.size());
    for (auto v : nodes) s += " " + std::to_string(v);
    s += "\n";
    flush(false);
  }
  s += "CELL_TYPES " + std::to_string(nc) + "\n";
  for (std::size_t c = 0; c < nc; ++c) s += std::to_string(cell_type(c)) + "\n", flush(false);
  s += "CELL_DATA " + std::to_string(nc) + "\n";
  for (const char* name : {"MaterialID", "MaterialIDs", "level"}) {
    s += std::string("SCALARS ") + name + " int 1\nLOOKUP_TABLE default\n";
    const bool is_level = name[0] == 'l';
    for (std::size_t c = 0; c < nc; ++c) {
      s += std::to_string(is_level ? int(mesh.level()[c]) : mesh.material()[c]) + "\n";
      flush(false);
    }
  }
  flush(true);
}

// cell_nodes(c): the corner span of cell c; cell_type(c): its VTK type.
template <class Mesh, class Nodes, class Type>
void write_cells(const std::string& path, const Mesh& mesh, Nodes cell_nodes, Type cell_type,
                 const WriteOptions& opts) {
  const std::size_t np = mesh.num_nodes(), nc = mesh.num_cells();
  const std::size_t list = nc + mesh.connectivity().size();
  if (list > 0x7fffffffu || np > 0x7fffffffu)
    throw std::runtime_error("legacy VTK: mesh too large for 32-bit cell lists; use .vtu");
  AtomicFile out(path, opts.fail_after_bytes);
  std::string title = opts.title;
  for (char& c : title)
    if (c == '\n' || c == '\r') c = ' ';
  if (title.size() > 255) title.resize(255);
  if (opts.vtk_ascii_3) {
    write_vtk_ascii3(out, mesh, cell_nodes, cell_type, title);
    out.commit();
    return;
  }
  out.write("# vtk DataFile Version 4.2\n" + title + "\nBINARY\nDATASET UNSTRUCTURED_GRID\n");

  out.write("POINTS " + std::to_string(np) + " double\n");
  {
    std::vector<std::uint64_t> buf;
    buf.reserve(3 << 16);
    for (std::size_t i = 0; i < np; ++i) {
      const Vec3& p = mesh.nodes()[i];
      for (int a = 0; a < 3; ++a) buf.push_back(be64(std::bit_cast<std::uint64_t>(p[a])));
      if (buf.size() >= (3 << 16)) {
        out.write(buf.data(), buf.size() * 8);
        buf.clear();
      }
    }
    out.write(buf.data(), buf.size() * 8);
  }
  out.write("\nCELLS " + std::to_string(nc) + " " + std::to_string(list) + "\n");
  WordWriter w(out);
  for (std::size_t c = 0; c < nc; ++c) {
    const auto nodes = cell_nodes(c);
    w.put(std::uint32_t(nodes.size()));
    for (auto v : nodes) w.put(v);
  }
  w.flush();
  out.write("\nCELL_TYPES " + std::to_string(nc) + "\n");
  for (std::size_t c = 0; c < nc; ++c) w.put(std::uint32_t(cell_type(c)));
  w.flush();
  out.write("\n");
  if (!mesh.materials().empty()) {
    out.write("FIELD FieldData " + std::to_string(mesh.materials().size()) + "\n");
    for (const Material& m : mesh.materials()) {
      out.write(encode_name(m.name) + " 1 1 int\n");
      const std::uint32_t v = be32(std::uint32_t(m.id));
      out.write(&v, 4);
      out.write("\n");
    }
  }
  out.write("CELL_DATA " + std::to_string(nc) + "\nSCALARS MaterialIDs int 1\nLOOKUP_TABLE default\n");
  for (std::size_t c = 0; c < nc; ++c) w.put(std::uint32_t(mesh.material()[c]));
  w.flush();
  out.write("\nSCALARS level int 1\nLOOKUP_TABLE default\n");
  for (std::size_t c = 0; c < nc; ++c) w.put(mesh.level()[c]);
  w.flush();
  out.write("\n");
  out.commit();
}

}  // namespace

void write_vtk(const std::string& path, const HexMesh& mesh, const WriteOptions& opts) {
  write_cells(path, mesh, [&](std::size_t c) { return mesh.hex(c); },
              [](std::size_t) { return 12; }, opts);  // VTK_HEXAHEDRON
}

void write_vtk(const std::string& path, const ConformingMesh& mesh, const WriteOptions& opts) {
  write_cells(path, mesh, [&](std::size_t c) { return mesh.element(c); },
              [&](std::size_t c) { return kVtkCellType[int(mesh.type(c))]; }, opts);
}

}  // namespace hulk::io
