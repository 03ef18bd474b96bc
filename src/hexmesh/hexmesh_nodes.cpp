// The hex mesh's nodes: corners deduplicated on exact lattice coordinates and numbered by first
// use (cells in leaf order, corners in VTK order), with the boundary faces found on the way.
//
// In parallel, the leaves are cut into one contiguous range per thread. Each range numbers its
// corners by first use in a table of its own; a node of range t that an earlier range also has
// takes the number it got there (the earliest such range), and the others are numbered after all
// of the earlier ranges' own, in their order of first use. That is the serial numbering exactly:
// a node's first use lies in the earliest range holding it. Only look-ups are shared (the tables
// are read-only by then), so the result does not depend on the thread count.
#include <algorithm>
#include <memory>

#include "hulk/common/parallel.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "node_table.hpp"

namespace hulk {

namespace {

// Below this many leaves per range the serial numbering is as fast.
constexpr std::size_t kMinLeavesPerRange = 1 << 16;

struct Range {
  std::size_t begin = 0, end = 0;  // leaves
  std::unique_ptr<detail::NodeTable> table;
  std::vector<std::array<std::uint32_t, 3>> lattice;  // its nodes in local first-use order
  std::vector<std::uint32_t> number;                  // their numbers in the mesh
  std::vector<BoundaryFace> boundary;
};

// The corners of the kept leaves [r.begin, r.end): local numbers into conn (8 per cell from
// r.cell_begin), the nodes' lattice points in r.lattice, the boundary faces in r.boundary.
void number_range(const Forest& f, const std::vector<std::uint32_t>& leaf_cell, Range& r,
                  std::vector<std::uint32_t>& conn) {
  constexpr std::uint32_t kNoCell = HexMesh::kNoCell;
  const std::size_t cells_here = [&] {
    std::size_t c = 0;
    for (std::size_t i = r.begin; i < r.end; ++i) c += leaf_cell[i] != kNoCell;
    return c;
  }();
  const std::size_t expected = cells_here + cells_here / 4 + 64;
  r.table = std::make_unique<detail::NodeTable>(expected);
  detail::NodeTable& table = *r.table;
  r.lattice.reserve(expected);
  // The table is far bigger than the caches: prefetch the slots of a leaf a few steps ahead.
  constexpr std::size_t kAhead = 6;
  auto prefetch_leaf = [&](std::size_t i) {
    const Octant& o = f[i];
    const std::uint32_t s = f.edge(o.level);
    for (int k = 0; k < 8; ++k)
      table.prefetch(o.x + kHexCorner[k][0] * s, o.y + kHexCorner[k][1] * s, o.z + kHexCorner[k][2] * s);
  };
  for (std::size_t i = r.begin; i < std::min(r.end, r.begin + kAhead); ++i) prefetch_leaf(i);
  for (std::size_t i = r.begin; i < r.end; ++i) {
    if (i + kAhead < r.end) prefetch_leaf(i + kAhead);
    const std::uint32_t c = leaf_cell[i];
    if (c == kNoCell) continue;
    const Octant& o = f[i];
    const std::uint32_t s = f.edge(o.level);
    for (int k = 0; k < 8; ++k) {
      const std::uint32_t x = o.x + kHexCorner[k][0] * s, y = o.y + kHexCorner[k][1] * s, z = o.z + kHexCorner[k][2] * s;
      bool fresh;
      const std::uint32_t id = table.get(x, y, z, std::uint32_t(r.lattice.size()), fresh);
      if (fresh) r.lattice.push_back({x, y, z});
      conn[8 * std::size_t(c) + k] = id;
    }
    for (int face = 0; face < 6; ++face)
      if (f.on_boundary(i, face)) r.boundary.push_back({c, std::uint8_t(face)});
  }
}

}  // namespace

void HexMesh::number_nodes(unsigned threads) {
  const Forest& f = forest_;
  const std::size_t n = f.size();
  conn_.resize(8 * material_.size());
  const std::size_t count =
      std::max<std::size_t>(1, std::min<std::size_t>(std::max(1u, threads), n / kMinLeavesPerRange));
  std::vector<Range> ranges(count);
  for (std::size_t t = 0; t < count; ++t) {
    ranges[t].begin = n * t / count;
    ranges[t].end = n * (t + 1) / count;
  }
  parallel_tasks(count, threads, [&](std::size_t t) { number_range(f, leaf_cell_, ranges[t], conn_); });

  // Each range's nodes: the number from the earliest earlier range holding it, or a new one.
  constexpr std::uint32_t kOwn = 0xffffffffu;
  std::vector<std::vector<std::uint32_t>> from(count);  // earlier range per node, kOwn if none
  // The look-ups in pieces of a range each: range 0 has none to make, so one task per range
  // left a core idle while the last range looked its nodes up (two threads, utm-1M's 2M cells:
  // the write 0.65 -> 0.60 s).
  constexpr std::size_t kPiece = 1 << 15;
  std::vector<std::array<std::size_t, 3>> pieces;  // range, first node, end
  for (std::size_t t = 0; t < count; ++t) {
    Range& r = ranges[t];
    from[t].assign(r.lattice.size(), kOwn);
    r.number.resize(r.lattice.size());
    if (t == 0) continue;
    for (std::size_t j = 0; j < r.lattice.size(); j += kPiece)
      pieces.push_back({t, j, std::min(r.lattice.size(), j + kPiece)});
  }
  parallel_tasks(pieces.size(), threads, [&](std::size_t piece) {
    const auto [t, j0, j1] = pieces[piece];
    Range& r = ranges[t];
    constexpr std::size_t kAhead = 8;  // the tables are far bigger than the caches
    for (std::size_t j = j0; j < j1; ++j) {
      if (j + kAhead < j1) {
        const auto& q = r.lattice[j + kAhead];
        for (std::size_t s = 0; s < t; ++s) ranges[s].table->prefetch(q[0], q[1], q[2]);
      }
      const auto& p = r.lattice[j];
      for (std::size_t s = 0; s < t; ++s) {
        const std::uint32_t id = ranges[s].table->find(p[0], p[1], p[2]);
        if (id != detail::NodeTable::kNone) {
          from[t][j] = std::uint32_t(s);
          r.number[j] = id;  // local to range s for now
          break;
        }
      }
    }
  });
  std::uint32_t next = 0;
  for (std::size_t t = 0; t < count; ++t) {
    Range& r = ranges[t];
    for (std::size_t j = 0; j < r.lattice.size(); ++j)
      if (from[t][j] == kOwn) r.number[j] = next++;
  }
  // A node's earliest range numbered it as its own: look its number up there.
  parallel_tasks(count, threads, [&](std::size_t t) {
    Range& r = ranges[t];
    for (std::size_t j = 0; j < r.lattice.size(); ++j)
      if (from[t][j] != kOwn) r.number[j] = ranges[from[t][j]].number[r.number[j]];
  });
  for (Range& r : ranges) r.table.reset();

  nodes_.resize(next);
  node_lattice_.resize(next);
  parallel_tasks(count, threads, [&](std::size_t t) {
    const Range& r = ranges[t];
    for (std::size_t j = 0; j < r.lattice.size(); ++j) {
      if (from[t][j] != kOwn) continue;
      const auto& p = r.lattice[j];
      nodes_[r.number[j]] = f.lattice_point(p[0], p[1], p[2]);
      node_lattice_[r.number[j]] = p;
    }
    if (t == 0) return;  // the first range's numbers are its own, in order
    for (std::size_t i = r.begin; i < r.end; ++i) {
      const std::uint32_t c = leaf_cell_[i];
      if (c == kNoCell) continue;
      for (int k = 0; k < 8; ++k) conn_[8 * std::size_t(c) + k] = r.number[conn_[8 * std::size_t(c) + k]];
    }
  });
  std::size_t faces = 0;
  for (const Range& r : ranges) faces += r.boundary.size();
  boundary_.clear();
  boundary_.reserve(faces);
  for (const Range& r : ranges) boundary_.insert(boundary_.end(), r.boundary.begin(), r.boundary.end());
}

}  // namespace hulk
