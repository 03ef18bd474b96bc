// Eclipse GRDECL writer for structured grids (see grdecl.hpp).
#include "hulk/io/grdecl.hpp"

#include <cctype>

#include "hulk/common/error.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/material_numbering.hpp"
#include "mesh_common.hpp"

namespace hulk::io {

namespace {

// Values, a few per line, in Eclipse's free format; the caller appends " /".
class Values {
 public:
  explicit Values(AtomicFile& f) : f_(f) {}
  void add(const std::string& v) {
    line_ += (n_ ? " " : "") + v;
    if (++n_ == 6) flush();
  }
  void flush() {
    if (n_) f_.write(line_ + "\n");
    line_.clear();
    n_ = 0;
  }

 private:
  AtomicFile& f_;
  std::string line_;
  int n_ = 0;
};

}  // namespace

void write_grdecl(const std::string& path, const HexMesh& mesh, const WriteOptions& opts) {
  const std::string& kw = opts.grdecl_keyword;
  bool ok = !kw.empty() && kw.size() <= 8 && std::isupper(static_cast<unsigned char>(kw[0]));
  for (char c : kw) ok &= std::isupper(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_';
  if (!ok || kw == "SPECGRID" || kw == "COORD" || kw == "ZCORN" || kw == "ACTNUM")
    throw InputError("GRDECL material keyword '" + kw + "' must be 1-8 characters [A-Z0-9_] starting with a letter");
  const Forest& f = mesh.forest();
  const std::size_t nc = mesh.num_cells();
  if (nc == 0 || nc != f.size())
    throw ModelError("GRDECL output '" + path + "' needs every cell of the grid (none dropped)");
  const int level = mesh.level()[0];
  for (std::size_t c = 0; c < nc; ++c)
    if (mesh.level()[c] != level)
      throw ModelError("GRDECL output '" + path + "' needs a plain structured grid (all cells at one "
                       "level, e.g. --strategy uniform with 0 cycles); this mesh has levels " +
                       std::to_string(level) + " and " + std::to_string(int(mesh.level()[c])));
  const std::uint32_t s = f.edge(level);
  std::size_t n[3];
  for (int a = 0; a < 3; ++a) n[a] = f.lattice_extent(a) / s;
  // Cell at (i, j, k) with k counted upward from the bottom.
  std::vector<std::uint32_t> at(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    const Octant& o = f[mesh.cell_leaf()[c]];
    at[(std::size_t(o.z / s) * n[1] + o.y / s) * n[0] + o.x / s] = std::uint32_t(c);
  }
  using detail::fmt_double;
  auto X = [&](std::size_t i) { return f.coord(0, std::uint64_t(i) * s); };
  auto Y = [&](std::size_t j) { return f.coord(1, std::uint64_t(j) * s); };
  auto depth = [&](std::size_t kup) { return -f.coord(2, std::uint64_t(kup) * s); };  // 0 = bottom

  AtomicFile out(path, opts.fail_after_bytes);
  out.write("-- hulk-robust " HULK_VERSION " structured grid, depth = -z, layer 1 on top\n");
  if (!opts.command_line.empty()) out.write("-- command: " + opts.command_line + "\n");
  // Region numbers (SATNUM, FIPNUM, ...) are >= 1: ids < 1 take the numbers after the largest.
  const PositiveMaterialIds region(mesh);
  out.write("-- " + kw + " = material id\n");
  for (const Material& m : mesh.materials())
    out.write("-- " + kw + " " + std::to_string(region(m.id)) + " = material " + std::to_string(m.id) +
              " " + m.name + "\n");
  out.write("SPECGRID\n" + std::to_string(n[0]) + " " + std::to_string(n[1]) + " " +
            std::to_string(n[2]) + " 1 F /\n\nCOORD\n");
  for (std::size_t j = 0; j <= n[1]; ++j)
    for (std::size_t i = 0; i <= n[0]; ++i)
      out.write(fmt_double(X(i)) + " " + fmt_double(Y(j)) + " " + fmt_double(depth(n[2])) + " " +
                fmt_double(X(i)) + " " + fmt_double(Y(j)) + " " + fmt_double(depth(0)) + "\n");
  out.write("/\n\nZCORN\n");
  Values v(out);
  for (std::size_t k = 0; k < n[2]; ++k) {
    const std::size_t kup = n[2] - 1 - k;  // layer k from the top
    for (int face = 0; face < 2; ++face) {  // top then bottom of the layer
      // A layer face is flat: one repeat count (Eclipse's N*value) covers its 4*nx*ny corners.
      v.add(std::to_string(4 * n[0] * n[1]) + "*" + fmt_double(depth(face == 0 ? kup + 1 : kup)));
    }
  }
  v.flush();
  out.write("/\n\nACTNUM\n" + std::to_string(nc) + "*1\n/\n\n" + kw + "\n");
  for (std::size_t k = 0; k < n[2]; ++k)
    for (std::size_t j = 0; j < n[1]; ++j)
      for (std::size_t i = 0; i < n[0]; ++i)
        v.add(std::to_string(region(mesh.material()[at[((n[2] - 1 - k) * n[1] + j) * n[0] + i]])));
  v.flush();
  out.write("/\n");
  out.commit();
}

}  // namespace hulk::io
