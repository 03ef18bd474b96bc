// deal.II hierarchy writer: coarse grid + leaves (see dealii.hpp).
#include "hulk/io/dealii.hpp"

#include "hulk/common/error.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "mesh_common.hpp"

namespace hulk::io {

void write_dealii(const std::string& path, const HexMesh& mesh, const WriteOptions& opts) {
  using detail::fmt_double;
  const Forest& f = mesh.forest();
  if (mesh.num_cells() != f.size())
    throw ModelError("deal.II output '" + path + "' needs every leaf (deal.II cannot remove refined "
                     "cells): do not use --drop-background, drop cells by material id instead");
  for (const Material& m : mesh.materials())
    if (m.id < 0)
      throw ModelError("deal.II output '" + path + "': material '" + m.name + "' has id " +
                       std::to_string(m.id) + "; deal.II material ids are unsigned");
  const Box3& box = f.box();
  const auto roots = f.roots();
  AtomicFile out(path, opts.fail_after_bytes);
  std::string s = "# hulk-robust " HULK_VERSION " deal.II hierarchy: coarse grid + octree leaves\n";
  if (!opts.command_line.empty()) s += "# command: " + opts.command_line + "\n";
  s += "# coarse grid: GridGenerator::subdivided_hyper_rectangle(tria, {NX, NY, NZ}, lo, hi)\n"
       "# leaf LEVEL I J K: box lo + (I..I+1) * (hi - lo) / (NX * 2^LEVEL), likewise J, K\n"
       "hulk-dealii 1\nbox";
  for (int a = 0; a < 3; ++a) s += " " + fmt_double(box.lo[a]);
  for (int a = 0; a < 3; ++a) s += " " + fmt_double(box.hi[a]);
  s += "\nroots " + std::to_string(roots[0]) + " " + std::to_string(roots[1]) + " " +
       std::to_string(roots[2]) + "\nbalance " +
       (f.is_balanced(Balance::Vertex) ? "vertex" : "face") + "\nmaterials " +
       std::to_string(mesh.materials().size()) + "\n";
  for (const Material& m : mesh.materials()) s += std::to_string(m.id) + " " + m.name + "\n";
  s += "leaves " + std::to_string(mesh.num_cells()) + "\n";
  out.write(s);
  const int L = f.lattice_level();
  for (std::size_t c = 0; c < mesh.num_cells(); ++c) {
    const Octant& o = f[mesh.cell_leaf()[c]];
    const int shift = L - o.level;
    s = std::to_string(int(o.level)) + " " + std::to_string(o.x >> shift) + " " +
        std::to_string(o.y >> shift) + " " + std::to_string(o.z >> shift) + " " +
        std::to_string(mesh.material()[c]) + "\n";
    out.write(s);
  }
  out.commit();
}

}  // namespace hulk::io
