// Cells as boxes (from a HexMesh or a file) and the recovery of a common integer lattice.
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "compare_internal.hpp"
#include "hulk/compare/compare.hpp"
#include "hulk/common/error.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/read_mesh.hpp"
#include "hulk/common/parallel.hpp"

namespace hulk {

CellBoxes cell_boxes(const HexMesh& mesh, std::string source) {
  CellBoxes c;
  c.source = std::move(source);
  c.box.resize(mesh.num_cells());
  c.material = mesh.material();
  c.material_array = "MaterialIDs";
  parallel_for(mesh.num_cells(), 2, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) c.box[i] = mesh.cell_box(i);
  });
  return c;
}

CellBoxes cell_boxes(const io::ReadMesh& m) {
  CellBoxes c;
  c.source = m.path;
  c.material = m.material;
  c.material_array = m.material_array;
  c.float32_points = m.float32_points;
  for (auto& [t, n] : m.skipped) c.skipped_cells += n;
  const std::size_t n = m.num_cells();
  c.box.resize(n);
  std::vector<std::size_t> bad(2, n);  // first non-box cell per worker half (n = none)
  parallel_for(n, 2, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const std::uint64_t* h = m.hex.data() + 8 * i;
      Box3 bx;
      for (int k = 0; k < 8; ++k) bx.add(m.points[h[k]]);
      // A box: every corner sits on the low or the high side of every axis, and the 8 corners
      // take all 8 combinations (so corner order does not matter, voxel or hexahedron alike).
      unsigned seen = 0;
      bool ok = bx.lo.x < bx.hi.x && bx.lo.y < bx.hi.y && bx.lo.z < bx.hi.z;
      for (int k = 0; k < 8 && ok; ++k) {
        const Vec3& p = m.points[h[k]];
        unsigned code = 0;
        for (int a = 0; a < 3; ++a) {
          const double tol = 1e-6 * (bx.hi[a] - bx.lo[a]);
          if (std::abs(p[a] - bx.lo[a]) <= tol) continue;
          if (std::abs(p[a] - bx.hi[a]) <= tol) code |= 1u << a;
          else ok = false;
        }
        seen |= 1u << code;
      }
      if (!ok || seen != 0xffu) {
        const std::size_t w = b == 0 ? 0 : 1;
        bad[w] = std::min(bad[w], i);
      }
      c.box[i] = bx;
    }
  });
  const std::size_t first = std::min(bad[0], bad[1]);
  if (first < n) {
    const std::uint64_t* h = m.hex.data() + 8 * first;
    std::string corners;
    for (int k = 0; k < 8; ++k) {
      const Vec3& p = m.points[h[k]];
      corners += (k ? " (" : "(") + std::to_string(p.x) + "," + std::to_string(p.y) + "," +
                 std::to_string(p.z) + ")";
    }
    throw InputError(m.path + ": hexahedron " + std::to_string(first) +
                     " is not a non-degenerate axis-aligned box (compare reads octree meshes): " + corners);
  }
  return c;
}

CellBoxes read_cell_boxes(const std::string& path, const std::string& material_array) {
  io::ReadMeshOptions o;
  o.material_array = material_array;
  return cell_boxes(io::read_mesh(path, o));
}

Vec3 Lattice::spacing() const {
  Vec3 s;
  for (int a = 0; a < 3; ++a) s[a] = (box.hi[a] - box.lo[a]) / static_cast<double>(n[a]);
  return s;
}

namespace {

// Distance of x from the nearest lattice plane lo + k / scale, in cells.
double lattice_offset(double x, double lo, double scale) {
  const double t = (x - lo) * scale;
  return std::abs(t - std::nearbyint(t));
}

double max_dev_sample(const std::vector<double>& xs, double lo, double scale) {
  double d = 0;
  for (double x : xs) d = std::max(d, lattice_offset(x, lo, scale));
  return d;
}

}  // namespace

Lattice find_lattice(const std::vector<const CellBoxes*>& sets, double tolerance) {
  Lattice L;
  bool f32 = false;
  std::size_t total = 0;
  for (const CellBoxes* s : sets) {
    f32 = f32 || s->float32_points;
    total += s->size();
    for (const Box3& b : s->box) L.box.add(b);
  }
  if (total == 0) {
    L.why_not = "no cells";
    return L;
  }
  for (int a = 0; a < 3; ++a) {
    const double lo = L.box.lo[a], ext = L.box.hi[a] - L.box.lo[a];
    double hmin = std::numeric_limits<double>::infinity();
    for (const CellBoxes* s : sets)
      for (const Box3& b : s->box) hmin = std::min(hmin, b.hi[a] - b.lo[a]);
    const double n0 = ext / hmin;
    if (!(n0 >= 0.5) || !(n0 < 2147483648.0)) {
      L.why_not = "the smallest cell is too small relative to the box for a 32-bit lattice";
      return L;
    }
    // The smallest size is itself rounded; try the interval counts its error allows and keep
    // the one that puts sampled corners closest to lattice points.
    const double mag = std::max(std::abs(L.box.lo[a]), std::abs(L.box.hi[a]));
    const double eps = f32 ? 0x1p-24 : 0x1p-53;
    const double rel = 4 * mag * eps / hmin;
    const std::int64_t k = static_cast<std::int64_t>(std::min(4096.0, std::ceil(n0 * rel) + 1));
    std::vector<double> xs;
    for (const CellBoxes* s : sets) {
      const std::size_t step = std::max<std::size_t>(1, s->size() / 2048);
      for (std::size_t i = 0; i < s->size(); i += step) {
        xs.push_back(s->box[i].lo[a]);
        xs.push_back(s->box[i].hi[a]);
      }
    }
    const std::int64_t c = std::max<std::int64_t>(1, std::llround(n0));
    std::int64_t best = c;
    double best_dev = max_dev_sample(xs, lo, static_cast<double>(c) / ext);
    for (std::int64_t d = 1; d <= k && best_dev > 1e-9; ++d)
      for (std::int64_t cand : {c - d, c + d}) {
        if (cand < 1 || cand >= (std::int64_t(1) << 31)) continue;
        const double dev = max_dev_sample(xs, lo, static_cast<double>(cand) / ext);
        if (dev < best_dev) best_dev = dev, best = cand;
      }
    L.n[a] = static_cast<std::uint64_t>(best);
  }
  // Full check of every corner.
  double dev = 0;
  std::mutex dev_mutex;
  for (const CellBoxes* s : sets)
    // A maximum is the same however the corners are split into ranges.
    parallel_for(s->size(), 2, [&](std::size_t b, std::size_t e) {
      double d = 0;
      for (std::size_t i = b; i < e; ++i)
        for (int a = 0; a < 3; ++a) {
          const double scale = static_cast<double>(L.n[a]) / (L.box.hi[a] - L.box.lo[a]);
          d = std::max({d, lattice_offset(s->box[i].lo[a], L.box.lo[a], scale),
                        lattice_offset(s->box[i].hi[a], L.box.lo[a], scale)});
        }
      std::lock_guard<std::mutex> lock(dev_mutex);
      dev = std::max(dev, d);
    });
  L.max_deviation = dev;
  if (!(dev <= tolerance)) {
    L.why_not = "corners deviate up to " + std::to_string(dev) +
                " of the smallest cell from the lattice it spans (tolerance " + std::to_string(tolerance) + ")";
    return L;
  }
  L.ok = true;
  return L;
}

namespace detail {

std::vector<LatticeCell> lattice_cells(const CellBoxes& s, const Lattice& L, unsigned threads) {
  std::vector<LatticeCell> out(s.size());
  double scale[3];
  for (int a = 0; a < 3; ++a) scale[a] = static_cast<double>(L.n[a]) / (L.box.hi[a] - L.box.lo[a]);
  parallel_for(s.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      LatticeCell& c = out[i];
      std::uint32_t lo[3], hi[3];
      for (int a = 0; a < 3; ++a) {
        lo[a] = static_cast<std::uint32_t>(std::llround((s.box[i].lo[a] - L.box.lo[a]) * scale[a]));
        hi[a] = static_cast<std::uint32_t>(std::llround((s.box[i].hi[a] - L.box.lo[a]) * scale[a]));
      }
      c.x = lo[0], c.y = lo[1], c.z = lo[2];
      c.sx = hi[0] - lo[0], c.sy = hi[1] - lo[1], c.sz = hi[2] - lo[2];
      c.material = s.material[i];
      c.index = static_cast<std::uint32_t>(i);
    }
  });
  return out;
}

}  // namespace detail

}  // namespace hulk
