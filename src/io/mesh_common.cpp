// Shared writer helpers (see mesh_common.hpp).
#include "mesh_common.hpp"

#include <algorithm>
#include <charconv>
#include <stdexcept>
#include <tuple>

namespace hulk::io::detail {

std::vector<HangingNode> hanging_nodes(const HexMesh& mesh) {
  const Forest& f = mesh.forest();
  const std::size_t nn = mesh.num_nodes();
  // How many kept cells use each node as a corner.
  std::vector<std::uint8_t> corner_of(nn, 0);
  for (std::uint32_t v : mesh.connectivity()) ++corner_of[v];
  std::vector<HangingNode> out;
  const auto& lat = mesh.node_lattice();
  std::size_t hint = 0;
  for (std::size_t v = 0; v < nn; ++v) {
    if (corner_of[v] == 8) continue;  // all eight octants around it use it as a corner
    // Distinct kept leaves around the point: a point of the closed box of a leaf that is not a
    // corner of it makes the node hanging (more containing cells than corner uses).
    std::uint32_t leaves[8];
    int n = 0;
    for (int s = 0; s < 8; ++s) {
      std::uint32_t q[3];
      bool inside = true;
      for (int a = 0; a < 3; ++a) {
        const std::uint32_t c = lat[v][a];
        if ((s >> a) & 1) {
          if (c == 0) inside = false;
          q[a] = c - 1;
        } else {
          if (c >= f.lattice_extent(a)) inside = false;
          q[a] = c;
        }
      }
      if (!inside) continue;
      const std::size_t leaf = f.find(q[0], q[1], q[2], hint);
      hint = leaf;
      if (mesh.leaf_cell()[leaf] == HexMesh::kNoCell) continue;
      if (std::find(leaves, leaves + n, std::uint32_t(leaf)) == leaves + n)
        leaves[n++] = std::uint32_t(leaf);
    }
    if (n <= corner_of[v]) continue;
    // Coarsest containing cell that does not have the node as a corner.
    std::uint32_t best = HexMesh::kNoCell;
    int best_level = 1 << 20;
    for (int i = 0; i < n; ++i) {
      const std::uint32_t c = mesh.leaf_cell()[leaves[i]];
      bool corner = false;
      for (std::uint32_t w : mesh.hex(c)) corner |= w == v;
      if (!corner && mesh.level()[c] < best_level) best = c, best_level = mesh.level()[c];
    }
    if (best != HexMesh::kNoCell) out.push_back({std::uint32_t(v), best});
  }
  return out;
}

std::size_t level_jumps(const HexMesh& mesh) {
  std::size_t n = 0;
  mesh.for_each_face_connection([&](const FaceConnection& c) {
    n += mesh.level()[c.low] != mesh.level()[c.high];
  });
  return n;
}

std::vector<InterfaceFace> material_interfaces(const HexMesh& mesh) {
  std::vector<InterfaceFace> out;
  const auto& mat = mesh.material();
  mesh.for_each_face_connection([&](const FaceConnection& c) {
    const std::int32_t ml = mat[c.low], mh = mat[c.high];
    if (ml == mh) return;
    if (ml < mh) out.push_back({ml, mh, c.low, std::uint8_t(2 * c.axis + 1)});
    else out.push_back({mh, ml, c.high, std::uint8_t(2 * c.axis)});
  });
  auto key = [](const InterfaceFace& x) { return std::tuple(x.material, x.other, x.cell, x.face); };
  std::sort(out.begin(), out.end(), [&](auto& a, auto& b) { return key(a) < key(b); });
  out.erase(std::unique(out.begin(), out.end(), [&](auto& a, auto& b) { return key(a) == key(b); }),
            out.end());
  return out;
}

std::vector<BoundaryFace> dropped_faces(const HexMesh& mesh) {
  std::vector<BoundaryFace> out;
  mesh.for_each_face_connection(
      [&](const FaceConnection& c) {
        if (c.low == FaceConnection::kNone) out.push_back({c.high, std::uint8_t(2 * c.axis)});
        else if (c.high == FaceConnection::kNone) out.push_back({c.low, std::uint8_t(2 * c.axis + 1)});
      },
      true);
  auto key = [](const BoundaryFace& x) { return std::pair(x.cell, x.face); };
  std::sort(out.begin(), out.end(), [&](auto& a, auto& b) { return key(a) < key(b); });
  out.erase(std::unique(out.begin(), out.end(), [&](auto& a, auto& b) { return key(a) == key(b); }),
            out.end());
  return out;
}

std::string fmt_double(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace hulk::io::detail
