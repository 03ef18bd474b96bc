// Gmsh MSH 4.1 writer, ASCII and binary (see gmsh.hpp).
#include "hulk/io/gmsh.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <map>

#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/material_numbering.hpp"
#include "mesh_common.hpp"

namespace hulk::io {

static_assert(std::endian::native == std::endian::little, "the binary MSH writer assumes little endian");

namespace {

// Writes a number either as text (followed by `sep`) or as raw bytes of type T.
class Out {
 public:
  Out(AtomicFile& f, bool binary) : f_(f), bin_(binary) {}
  template <class T>
  void num(T v, char sep = ' ') {
    if (bin_) {
      f_.write(&v, sizeof v);
    } else {
      if constexpr (std::is_floating_point_v<T>) s_ += detail::fmt_double(v);
      else s_ += std::to_string(v);
      s_ += sep;
      if (s_.size() > (1u << 16)) flush();
    }
  }
  void text(const std::string& t) {
    flush();
    f_.write(t);
  }
  void endl() {
    if (!bin_) {
      if (!s_.empty() && s_.back() == ' ') s_.back() = '\n';
      else s_ += '\n';
    }
  }
  void flush() {
    if (!s_.empty()) f_.write(s_);
    s_.clear();
  }

 private:
  AtomicFile& f_;
  bool bin_;
  std::string s_;
};

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) o += c == '"' ? '\'' : c;  // MSH names cannot escape quotes
  return o + "\"";
}

}  // namespace

int gmsh_physical_tag(const HexMesh& mesh, std::int32_t id) {
  return int(PositiveMaterialIds(mesh)(id));
}

void write_gmsh(const std::string& path, const HexMesh& mesh, const WriteOptions& opts, bool binary) {
  const std::size_t nn = mesh.num_nodes(), nc = mesh.num_cells();
  std::map<std::int32_t, std::vector<std::uint32_t>> blocks;
  for (std::uint32_t c = 0; c < nc; ++c) blocks[mesh.material()[c]].push_back(c);
  std::vector<std::vector<BoundaryFace>> surf(6);
  for (const BoundaryFace& b : mesh.boundary()) surf[b.face].push_back(b);
  const auto dropped = detail::dropped_faces(mesh);
  if (!dropped.empty()) surf.push_back(dropped);
  std::size_t nsurf_elems = 0;
  for (auto& s : surf) nsurf_elems += s.size();

  AtomicFile f(path, opts.fail_after_bytes);
  Out o(f, binary);
  o.text(binary ? "$MeshFormat\n4.1 1 8\n" : "$MeshFormat\n4.1 0 8\n");
  if (binary) {
    const int one = 1;
    f.write(&one, sizeof one);
    o.text("\n");
  }
  o.text("$EndMeshFormat\n$PhysicalNames\n");
  std::string names = std::to_string(blocks.size() + surf.size()) + "\n";
  for (std::size_t s = 0; s < surf.size(); ++s)
    names += "2 " + std::to_string(s + 1) + " " +
             quoted(s < 6 ? kBoxSideName[s] : "dropped_boundary") + "\n";
  const PositiveMaterialIds tag(mesh);
  for (auto& [id, cells] : blocks)
    names += "3 " + std::to_string(tag(id)) + " " + quoted(mesh.material_name(id)) + "\n";
  o.text(names + "$EndPhysicalNames\n$Entities\n");

  // Entities: no points or curves; surfaces 1..6(7), volumes 1..k.
  const Box3 box = mesh.forest().box();
  o.num<std::size_t>(0), o.num<std::size_t>(0), o.num<std::size_t>(surf.size()),
      o.num<std::size_t>(blocks.size()), o.endl();
  for (std::size_t s = 0; s < surf.size(); ++s) {
    Box3 b;
    for (const BoundaryFace& bf : surf[s]) b.add(mesh.cell_box(bf.cell));
    if (s < 6) {  // flatten onto the box side
      const int a = int(s) / 2;
      b.lo[a] = b.hi[a] = (s & 1) ? box.hi[a] : box.lo[a];
    }
    if (b.empty()) b = Box3{box.lo, box.lo};
    o.num<int>(int(s + 1));
    for (int a = 0; a < 3; ++a) o.num<double>(b.lo[a]);
    for (int a = 0; a < 3; ++a) o.num<double>(b.hi[a]);
    o.num<std::size_t>(1), o.num<int>(int(s + 1)), o.num<std::size_t>(0), o.endl();
  }
  int vtag = 0;
  for (auto& [id, cells] : blocks) {
    Box3 b;
    for (std::uint32_t c : cells) b.add(mesh.cell_box(c));
    o.num<int>(++vtag);
    for (int a = 0; a < 3; ++a) o.num<double>(b.lo[a]);
    for (int a = 0; a < 3; ++a) o.num<double>(b.hi[a]);
    o.num<std::size_t>(1), o.num<int>(int(tag(id))), o.num<std::size_t>(0), o.endl();
  }
  o.flush();
  o.text(binary ? "\n$EndEntities\n$Nodes\n" : "$EndEntities\n$Nodes\n");

  o.num<std::size_t>(nn ? 1 : 0), o.num<std::size_t>(nn), o.num<std::size_t>(nn ? 1 : 0),
      o.num<std::size_t>(nn), o.endl();
  if (nn) {
    o.num<int>(3), o.num<int>(1), o.num<int>(0), o.num<std::size_t>(nn), o.endl();
    for (std::size_t v = 0; v < nn; ++v) o.num<std::size_t>(v + 1, '\n');
    for (std::size_t v = 0; v < nn; ++v) {
      const Vec3& p = mesh.nodes()[v];
      o.num<double>(p.x), o.num<double>(p.y), o.num<double>(p.z), o.endl();
    }
  }
  o.flush();
  o.text(binary ? "\n$EndNodes\n$Elements\n" : "$EndNodes\n$Elements\n");

  std::size_t nblocks = blocks.size();
  for (auto& s : surf) nblocks += !s.empty();
  const std::size_t ne = nc + nsurf_elems;
  o.num<std::size_t>(nblocks), o.num<std::size_t>(ne), o.num<std::size_t>(ne ? 1 : 0),
      o.num<std::size_t>(ne), o.endl();
  vtag = 0;
  for (auto& [id, cells] : blocks) {
    o.num<int>(3), o.num<int>(++vtag), o.num<int>(5), o.num<std::size_t>(cells.size()), o.endl();
    for (std::uint32_t c : cells) {
      o.num<std::size_t>(std::size_t(c) + 1);
      for (std::uint32_t v : mesh.hex(c)) o.num<std::size_t>(std::size_t(v) + 1);
      o.endl();
    }
  }
  std::size_t etag = nc;
  for (std::size_t s = 0; s < surf.size(); ++s) {
    if (surf[s].empty()) continue;
    o.num<int>(2), o.num<int>(int(s + 1)), o.num<int>(3), o.num<std::size_t>(surf[s].size()), o.endl();
    for (const BoundaryFace& bf : surf[s]) {
      o.num<std::size_t>(++etag);
      const auto h = mesh.hex(bf.cell);
      for (int k = 0; k < 4; ++k) o.num<std::size_t>(std::size_t(h[kHexFace[bf.face][k]]) + 1);
      o.endl();
    }
  }
  o.flush();
  o.text(binary ? "\n$EndElements\n" : "$EndElements\n");
  // Readers skip sections they do not know (the MSH specification's way to comment).
  std::string comments = "$Comments\nhulk-robust " HULK_VERSION ": physical volume tag = material id";
  const auto moved = tag.describe(mesh);
  if (!moved.empty()) comments += " (tags are positive; moved:";
  for (const auto& m : moved) comments += " " + m + ";";
  if (!moved.empty()) comments.back() = ')';
  o.text(comments + "\n$EndComments\n");
  f.commit();
}

}  // namespace hulk::io
