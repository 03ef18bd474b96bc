// Gmsh MSH 4.1 writer, ASCII and binary (see gmsh.hpp).
#include "hulk/io/gmsh.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <map>

#include "hulk/hexmesh/conforming.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/material_numbering.hpp"
#include "mesh_common.hpp"

namespace hulk::io {

int gmsh_physical_tag(std::span<const Material> materials, std::int32_t id) {
  return int(PositiveMaterialIds(materials)(id));
}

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

// Declared ahead of write_parts, defined below.
Box3 mesh_box(const HexMesh& mesh);
Box3 mesh_box(const ConformingMesh& mesh);

// What the writer needs from a mesh, whatever its cell types: volume elements grouped by
// material then type, boundary faces (3 or 4 nodes, outward) grouped by named surface.
struct Face {
  std::array<std::uint32_t, 4> v{};
  int n = 4;
};
struct Surface {
  std::string name;
  int box_side = -1;  // 0..5 when the surface lies on a box side
  std::vector<Face> faces;
};
struct VolumeBlock {
  std::int32_t material = 0;
  int entity = 0;       // volume entity tag (1..k in material order)
  int gmsh_type = 5;    // 5 hexahedron, 7 pyramid, 4 tetrahedron
  std::vector<std::uint32_t> cells;
};

template <class Mesh, class Nodes>
void write_parts(const std::string& path, const Mesh& mesh, Nodes cell_nodes,
                 const std::vector<VolumeBlock>& blocks, const std::vector<Surface>& surf,
                 const WriteOptions& opts, bool binary) {
  const std::size_t nn = mesh.num_nodes(), nc = mesh.num_cells();
  std::size_t nsurf_elems = 0;
  for (auto& s : surf) nsurf_elems += s.faces.size();
  std::map<std::int32_t, int> entity;  // material -> volume entity
  for (const VolumeBlock& b : blocks) entity.emplace(b.material, b.entity);

  AtomicFile f(path, opts.fail_after_bytes);
  Out o(f, binary);
  o.text(binary ? "$MeshFormat\n4.1 1 8\n" : "$MeshFormat\n4.1 0 8\n");
  if (binary) {
    const int one = 1;
    f.write(&one, sizeof one);
    o.text("\n");
  }
  o.text("$EndMeshFormat\n$PhysicalNames\n");
  std::string names = std::to_string(entity.size() + surf.size()) + "\n";
  for (std::size_t s = 0; s < surf.size(); ++s)
    names += "2 " + std::to_string(s + 1) + " " + quoted(surf[s].name) + "\n";
  const PositiveMaterialIds tag(mesh.materials());
  for (auto& [id, entity_tag] : entity)
    names += "3 " + std::to_string(tag(id)) + " " + quoted(mesh.material_name(id)) + "\n";
  o.text(names + "$EndPhysicalNames\n$Entities\n");

  // Entities: no points or curves; surfaces 1..6(7), volumes 1..k.
  const Box3 box = mesh_box(mesh);
  auto nodes_box = [&](auto&& range, Box3& b) {
    for (std::uint32_t v : range) b.add(mesh.nodes()[v]);
  };
  o.num<std::size_t>(0), o.num<std::size_t>(0), o.num<std::size_t>(surf.size()),
      o.num<std::size_t>(entity.size()), o.endl();
  for (std::size_t s = 0; s < surf.size(); ++s) {
    Box3 b;
    for (const Face& fc : surf[s].faces) nodes_box(std::span(fc.v.data(), fc.n), b);
    if (surf[s].box_side >= 0) {  // flatten onto the box side
      const int a = surf[s].box_side / 2;
      b.lo[a] = b.hi[a] = (surf[s].box_side & 1) ? box.hi[a] : box.lo[a];
    }
    if (b.empty()) b = Box3{box.lo, box.lo};
    o.num<int>(int(s + 1));
    for (int a = 0; a < 3; ++a) o.num<double>(b.lo[a]);
    for (int a = 0; a < 3; ++a) o.num<double>(b.hi[a]);
    o.num<std::size_t>(1), o.num<int>(int(s + 1)), o.num<std::size_t>(0), o.endl();
  }
  for (auto& [id, entity_tag] : entity) {
    Box3 b;
    for (const VolumeBlock& blk : blocks)
      if (blk.material == id)
        for (std::uint32_t c : blk.cells) nodes_box(cell_nodes(c), b);
    o.num<int>(entity_tag);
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

  // Surface blocks: quads then triangles of each surface.
  std::size_t nblocks = blocks.size();
  for (auto& s : surf)
    for (int n : {4, 3})
      nblocks += std::any_of(s.faces.begin(), s.faces.end(), [&](const Face& fc) { return fc.n == n; });
  const std::size_t ne = nc + nsurf_elems;
  o.num<std::size_t>(nblocks), o.num<std::size_t>(ne), o.num<std::size_t>(ne ? 1 : 0),
      o.num<std::size_t>(ne), o.endl();
  for (const VolumeBlock& b : blocks) {
    o.num<int>(3), o.num<int>(b.entity), o.num<int>(b.gmsh_type), o.num<std::size_t>(b.cells.size()), o.endl();
    for (std::uint32_t c : b.cells) {
      o.num<std::size_t>(std::size_t(c) + 1);
      for (std::uint32_t v : cell_nodes(c)) o.num<std::size_t>(std::size_t(v) + 1);
      o.endl();
    }
  }
  std::size_t etag = nc;
  for (std::size_t s = 0; s < surf.size(); ++s)
    for (int n : {4, 3}) {
      const std::size_t count = std::count_if(surf[s].faces.begin(), surf[s].faces.end(),
                                              [&](const Face& fc) { return fc.n == n; });
      if (!count) continue;
      o.num<int>(2), o.num<int>(int(s + 1)), o.num<int>(n == 4 ? 3 : 2), o.num<std::size_t>(count), o.endl();
      for (const Face& fc : surf[s].faces) {
        if (fc.n != n) continue;
        o.num<std::size_t>(++etag);
        for (int k = 0; k < n; ++k) o.num<std::size_t>(std::size_t(fc.v[k]) + 1);
        o.endl();
      }
    }
  o.flush();
  o.text(binary ? "\n$EndElements\n" : "$EndElements\n");
  // Readers skip sections they do not know (the MSH specification's way to comment).
  std::string comments = "$Comments\nhulk-robust " HULK_VERSION ": physical volume tag = material id";
  const auto moved = tag.describe(mesh.materials());
  if (!moved.empty()) comments += " (tags are positive; moved:";
  for (const auto& m : moved) comments += " " + m + ";";
  if (!moved.empty()) comments.back() = ')';
  o.text(comments + "\n$EndComments\n");
  f.commit();
}

Box3 mesh_box(const HexMesh& mesh) { return mesh.forest().box(); }
Box3 mesh_box(const ConformingMesh& mesh) { return mesh.box(); }

std::vector<Surface> box_surfaces() {
  std::vector<Surface> surf(6);
  for (int s = 0; s < 6; ++s) surf[s].name = kBoxSideName[s], surf[s].box_side = s;
  return surf;
}

}  // namespace

int gmsh_physical_tag(const HexMesh& mesh, std::int32_t id) { return gmsh_physical_tag(mesh.materials(), id); }

void write_gmsh(const std::string& path, const HexMesh& mesh, const WriteOptions& opts, bool binary) {
  std::map<std::int32_t, std::vector<std::uint32_t>> by_material;
  for (std::uint32_t c = 0; c < mesh.num_cells(); ++c) by_material[mesh.material()[c]].push_back(c);
  std::vector<VolumeBlock> blocks;
  for (auto& [id, cells] : by_material)
    blocks.push_back({id, int(blocks.size() + 1), 5, std::move(cells)});
  auto hex_face = [&](const BoundaryFace& b) {
    Face fc;
    for (int k = 0; k < 4; ++k) fc.v[k] = mesh.hex(b.cell)[kHexFace[b.face][k]];
    return fc;
  };
  std::vector<Surface> surf = box_surfaces();
  for (const BoundaryFace& b : mesh.boundary()) surf[b.face].faces.push_back(hex_face(b));
  const auto dropped = detail::dropped_faces(mesh);
  if (!dropped.empty()) {
    surf.push_back({"dropped_boundary", -1, {}});
    for (const BoundaryFace& b : dropped) surf.back().faces.push_back(hex_face(b));
  }
  write_parts(path, mesh, [&](std::size_t c) { return mesh.hex(c); }, blocks, surf, opts, binary);
}

void write_gmsh(const std::string& path, const ConformingMesh& mesh, const WriteOptions& opts, bool binary) {
  static constexpr int kGmshType[kElementTypes] = {5, 7, 4};
  std::map<std::pair<std::int32_t, int>, std::vector<std::uint32_t>> by_material;
  for (std::uint32_t e = 0; e < mesh.num_cells(); ++e)
    by_material[{mesh.material()[e], int(mesh.type(e))}].push_back(e);
  std::vector<VolumeBlock> blocks;
  int entity = 0;
  std::int32_t last = 0;
  for (auto& [key, cells] : by_material) {
    if (blocks.empty() || key.first != last) ++entity;
    last = key.first;
    blocks.push_back({key.first, entity, kGmshType[key.second], std::move(cells)});
  }
  auto side_face = [&](const ElementSide& s) {
    Face fc;
    const auto el = mesh.element(s.element);
    const ElementType t = mesh.type(s.element);
    const int* loc = t == ElementType::Hex8 ? kHexFace[s.side]
                     : t == ElementType::Pyramid5 ? kPyramidFace[s.side] : kTetFace[s.side];
    fc.n = t == ElementType::Tet4 || (t == ElementType::Pyramid5 && s.side != kPyramidBase) ? 3 : 4;
    for (int k = 0; k < fc.n; ++k) fc.v[k] = el[loc[k]];
    return fc;
  };
  std::vector<Surface> surf = box_surfaces();
  for (int s = 0; s < 6; ++s)
    for (const ElementSide& x : mesh.box_sides(s)) surf[s].faces.push_back(side_face(x));
  if (!mesh.dropped_sides().empty()) {
    surf.push_back({"dropped_boundary", -1, {}});
    for (const ElementSide& x : mesh.dropped_sides()) surf.back().faces.push_back(side_face(x));
  }
  write_parts(path, mesh, [&](std::size_t e) { return mesh.element(e); }, blocks, surf, opts, binary);
}

}  // namespace hulk::io
