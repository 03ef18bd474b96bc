// MFEM mesh v1.1 writer with vertex_parents for hanging nodes (see mfem.hpp).
#include "hulk/io/mfem.hpp"

#include <algorithm>
#include <unordered_map>

#include "hulk/common/error.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/material_numbering.hpp"
#include "mesh_common.hpp"

namespace hulk::io {

namespace {

struct Key {
  std::uint32_t x, y, z;
  bool operator==(const Key&) const = default;
};
struct KeyHash {
  std::size_t operator()(const Key& k) const {
    std::uint64_t h = k.x * 0x9E3779B97F4A7C15ull ^ (k.y + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full ^
                      (k.z + 0x165667B19E3779F9ull) * 0x85EBCA77C2B2AE63ull;
    return std::size_t(h ^ (h >> 29));
  }
};

struct Parents {
  std::uint32_t v, p1, p2;
};

std::vector<Parents> vertex_parents(const HexMesh& mesh, const std::string& path) {
  const auto hanging = detail::hanging_nodes(mesh);
  const auto& lat = mesh.node_lattice();
  std::unordered_map<Key, std::uint32_t, KeyHash> where;
  for (const auto& h : hanging) where[{lat[h.node][0], lat[h.node][1], lat[h.node][2]}] = h.node;
  const Forest& f = mesh.forest();
  std::vector<Parents> out;
  for (const auto& h : hanging) {
    const Octant& o = f[mesh.cell_leaf()[h.cell]];
    const std::uint32_t s = f.edge(o.level), half = s / 2;
    const std::uint32_t anchor[3] = {o.x, o.y, o.z};
    int halves[3], nh = 0;
    bool ok = s >= 2;
    for (int a = 0; a < 3 && ok; ++a) {
      const std::uint32_t t = lat[h.node][a] - anchor[a];
      if (t == half) halves[nh++] = a;
      else ok = t == 0 || t == s;
    }
    if (!ok || nh == 0 || nh == 3)
      throw ModelError("MFEM output '" + path + "': hanging node " + std::to_string(h.node) +
                       " is not an edge or face midpoint of its coarse cell; MFEM needs 2:1 balance "
                       "at vertices (--balance vertex)");
    auto corner = [&](int axis, std::uint32_t value) -> std::uint32_t {
      Key k{lat[h.node][0], lat[h.node][1], lat[h.node][2]};
      (axis == 0 ? k.x : axis == 1 ? k.y : k.z) = value;
      for (std::uint32_t w : mesh.hex(h.cell))
        if (Key{lat[w][0], lat[w][1], lat[w][2]} == k) return w;
      throw std::logic_error("MFEM writer: corner not found");
    };
    if (nh == 1) {
      const int a = halves[0];
      out.push_back({h.node, corner(a, anchor[a]), corner(a, anchor[a] + s)});
      continue;
    }
    // Face centre: two opposite edge midpoints, along either of the two in-face axes.
    for (int pick = 0; pick < 2; ++pick) {
      const int a = halves[pick == 0 ? 1 : 0];  // the axis whose two ends we take
      Key k1{lat[h.node][0], lat[h.node][1], lat[h.node][2]}, k2 = k1;
      (a == 0 ? k1.x : a == 1 ? k1.y : k1.z) = anchor[a];
      (a == 0 ? k2.x : a == 1 ? k2.y : k2.z) = anchor[a] + s;
      auto i1 = where.find(k1), i2 = where.find(k2);
      if (i1 != where.end() && i2 != where.end()) {
        out.push_back({h.node, i1->second, i2->second});
        break;
      }
    }
  }
  return out;
}

}  // namespace

void write_mfem(const std::string& path, const HexMesh& mesh, const WriteOptions& opts) {
  using detail::fmt_double;
  const std::size_t nn = mesh.num_nodes(), nc = mesh.num_cells();
  const auto parents = vertex_parents(mesh, path);
  const PositiveMaterialIds attribute(mesh);

  AtomicFile out(path, opts.fail_after_bytes);
  std::string s = "MFEM mesh v1.1\n\n# hulk-robust " HULK_VERSION " adaptive hex mesh, non-conforming (vertex_parents)\n";
  if (!opts.command_line.empty()) s += "# command: " + opts.command_line + "\n";
  s += "# element attribute = material id (attributes are >= 1: ids < 1 take the numbers after the largest)\n";
  for (const Material& m : mesh.materials())
    s += "# attribute " + std::to_string(attribute(m.id)) + " = material " + std::to_string(m.id) + " " + m.name + "\n";
  s += "# boundary attributes 1..6 = xmin xmax ymin ymax zmin zmax, 7 = faces against dropped cells\n";
  s += "\ndimension\n3\n\nelements\n" + std::to_string(nc) + "\n";
  out.write(s);
  for (std::size_t c = 0; c < nc; ++c) {
    s = std::to_string(attribute(mesh.material()[c])) + " 5";
    for (std::uint32_t v : mesh.hex(c)) s += " " + std::to_string(v);
    out.write(s + "\n");
  }
  const auto dropped = detail::dropped_faces(mesh);
  out.write("\nboundary\n" + std::to_string(mesh.boundary().size() + dropped.size()) + "\n");
  auto face = [&](const BoundaryFace& b, int attr) {
    const auto h = mesh.hex(b.cell);
    std::string t = std::to_string(attr) + " 3";
    for (int k = 0; k < 4; ++k) t += " " + std::to_string(h[kHexFace[b.face][k]]);
    out.write(t + "\n");
  };
  for (const BoundaryFace& b : mesh.boundary()) face(b, b.face + 1);
  for (const BoundaryFace& b : dropped) face(b, 7);
  out.write("\nvertex_parents\n" + std::to_string(parents.size()) + "\n");
  for (const Parents& p : parents)
    out.write(std::to_string(p.v) + " " + std::to_string(p.p1) + " " + std::to_string(p.p2) + "\n");
  out.write("\nvertices\n" + std::to_string(nn) + "\n3\n");
  for (const Vec3& p : mesh.nodes())
    out.write(fmt_double(p.x) + " " + fmt_double(p.y) + " " + fmt_double(p.z) + "\n");
  out.commit();
}

}  // namespace hulk::io
