// Transition templates: a cell with hanging nodes is split into pyramids and tetrahedra around
// its centre; every face is split by a rule that looks only at the lattice nodes on that face.
#include <algorithm>
#include <bit>

#include "conforming_split.hpp"
#include "hulk/common/huge_pages.hpp"

namespace hulk::detail {

namespace {

using Point = LatticePoint;

std::uint32_t lookup(const NodeTable& t, const Point& p) { return t.find(p[0], p[1], p[2]); }
void prefetch(const NodeTable& t, const Point& p) { t.prefetch(p[0], p[1], p[2]); }

// Per face f: the hex corners at in-plane offsets (0,0), (1,0), (1,1), (0,1) along (u, v).
struct SquareCorners {
  int index[6][4]{};
  constexpr SquareCorners() {
    for (int f = 0; f < 6; ++f)
      for (int k = 0; k < 4; ++k) {
        const int a = f / 2, u = (a + 1) % 3, v = (a + 2) % 3;
        int d[3] = {0, 0, 0};
        d[a] = f & 1, d[u] = (k == 1 || k == 2), d[v] = (k >= 2);
        for (int c = 0; c < 8; ++c)
          if (kHexCorner[c][0] == d[0] && kHexCorner[c][1] == d[1] && kHexCorner[c][2] == d[2])
            index[f][k] = c;
      }
  }
};
constexpr SquareCorners kSquareCorner{};

class CellSplitter {
 public:
  CellSplitter(const ConformingInput& in, ConformingPart& part)
      : in_(in), mesh_(in.mesh), f_(in.mesh.forest()), part_(part),
        original_(std::uint32_t(in.mesh.num_nodes())), local_(256) {}

  void run(std::size_t begin, std::size_t end) {
    // Room for the usual outcome: about 16 elements of ~4.3 nodes per split cell.
    const std::size_t split = std::size_t(std::count(in_.transition.begin() + begin, in_.transition.begin() + end, 1));
    const std::size_t elements = end - begin + 16 * split;
    reserve_huge(part_.type, elements), reserve_huge(part_.source, elements);
    reserve_huge(part_.conn, 8 * (end - begin - split) + 72 * split);
    for (std::size_t c = begin; c < end; ++c) {
      if (in_.transition[c]) {
        split_cell(std::uint32_t(c));
        ++part_.transition_cells;
      } else {
        emit_hex(std::uint32_t(c));
      }
    }
  }

 private:
  // Output id of lattice point p whose corner-table entry is `id`: a hex-mesh node, or a new
  // node of this part (face centres, corners of dropped leaves) numbered on first use.
  std::uint32_t node(const Point& p, std::uint32_t id) {
    if (id < original_) return id;
    bool fresh;
    const std::uint32_t n = local_.get(p[0], p[1], p[2], std::uint32_t(part_.points.size()), fresh);
    if (fresh) {
      part_.points.push_back(p);
      part_.centre.push_back(0);
    }
    return original_ + n;
  }

  std::uint32_t begin_element(ElementType t) {
    part_.type.push_back(t);
    part_.source.push_back(cell_);
    return std::uint32_t(part_.type.size() - 1);
  }

  // Where the square of face f of the current cell whose lowest in-plane corner is `anchor`
  // lies: on the box, against a dropped leaf, against a leaf of a higher material, or none.
  struct Contact {
    enum Kind : std::uint8_t { Inside, Box, Dropped, Interface } kind = Inside;
    std::int32_t other = 0;
  };
  Contact contact(int f, const Point& anchor) {
    const std::size_t leaf = mesh_.cell_leaf()[cell_];
    if (f_.on_boundary(leaf, f)) return {Contact::Box};
    if (!((in_.contact[cell_] >> f) & 1)) return {};
    // The leaf across holds the whole square (the split refines both sides' faces).
    Point q = anchor;
    if (!(f & 1)) q[f / 2] -= 1;
    hint_ = f_.find(q[0], q[1], q[2], hint_);  // the last leaf across is close in Morton order
    const std::uint32_t oc = mesh_.leaf_cell()[hint_];
    if (oc == HexMesh::kNoCell) return {Contact::Dropped};
    const std::int32_t om = mesh_.material()[oc];
    return mesh_.material()[cell_] < om ? Contact{Contact::Interface, om} : Contact{};
  }
  void record_side(const Contact& k, std::uint32_t e, int side) {
    switch (k.kind) {
      case Contact::Box: part_.box[face_].push_back({e, std::uint8_t(side)}); return;
      case Contact::Dropped: part_.dropped.push_back({e, std::uint8_t(side)}); return;
      case Contact::Interface:
        part_.interfaces.push_back({mesh_.material()[cell_], k.other, e, std::uint8_t(side)});
        return;
      case Contact::Inside: return;
    }
  }

  void emit_hex(std::uint32_t c) {
    cell_ = c, hint_ = mesh_.cell_leaf()[c];
    const std::uint32_t e = begin_element(ElementType::Hex8);
    const auto hex = mesh_.hex(c);
    part_.conn.insert(part_.conn.end(), hex.begin(), hex.end());
    const Octant& o = f_[mesh_.cell_leaf()[c]];
    const std::uint32_t s = f_.edge(o.level);
    for (int f = 0; f < 6; ++f) {
      Point anchor{o.x, o.y, o.z};
      if (f & 1) anchor[f / 2] += s;
      face_ = f;
      record_side(contact(f, anchor), e, f);
    }
  }

  void split_cell(std::uint32_t c) {
    const Octant& o = f_[mesh_.cell_leaf()[c]];
    const std::uint32_t s = f_.edge(o.level), h = s / 2;
    cell_ = c, hint_ = mesh_.cell_leaf()[c];
    centre_ = original_ + std::uint32_t(part_.points.size());
    part_.points.push_back({o.x + h, o.y + h, o.z + h});
    part_.centre.push_back(1);
    const auto hex = mesh_.hex(c);
    for (int f = 0; f < 6; ++f) {
      const int a = f / 2;
      Point anchor{o.x, o.y, o.z};
      if (f & 1) anchor[a] += s;
      face_ = f, u_ = (a + 1) % 3, v_ = (a + 2) % 3;
      const auto& k = kSquareCorner.index[f];
      split_square(anchor, s, {hex[k[0]], hex[k[1]], hex[k[2]], hex[k[3]]});
    }
  }

  Point in_plane(const Point& anchor, std::uint32_t du, std::uint32_t dv) const {
    Point p = anchor;
    p[u_] += du, p[v_] += dv;
    return p;
  }

  // May segment p-q (or a square) of edge `len` hold a node strictly inside? Only if the leaves
  // at its ends (corners) are finer than `len`: such a node is a corner of a leaf inside an
  // octant of edge len across, which is then subdivided, down to its corners.
  bool finer(std::uint32_t id, std::uint32_t len) const { return id == NodeTable::kNone || in_.level[id] > level_of(len); }
  int level_of(std::uint32_t len) const { return f_.lattice_level() - std::countr_zero(len); }

  // Nodes strictly inside segment p-q (length len, table ids ip, iq), in order from p.
  void edge_nodes(const Point& p, const Point& q, std::uint32_t len, std::uint32_t ip, std::uint32_t iq) {
    if (len < 2 || !finer(ip, len) || !finer(iq, len)) return;
    Point m;
    for (int i = 0; i < 3; ++i) m[i] = (p[i] + q[i]) / 2;
    const std::uint32_t id = lookup(in_.corners, m);
    if (id == NodeTable::kNone) return;
    edge_nodes(p, m, len / 2, ip, id);
    cycle_.push_back(m), cycle_id_.push_back(id), square_corner_.push_back(0);
    edge_nodes(m, q, len / 2, id, iq);
  }

  // The face rule: a square whose centre is a node splits in four; otherwise it is one quad
  // (no nodes on its edges), two quads (midpoints of two opposite edges), three triangles from
  // the midpoint of one edge, or else a fan of triangles from its centre (a new node) to the
  // segments between its boundary nodes. `ids`: the square's corners' table ids.
  void split_square(const Point& anchor, std::uint32_t d, const std::array<std::uint32_t, 4>& ids) {
    const Point sq[4] = {anchor, in_plane(anchor, d, 0), in_plane(anchor, d, d), in_plane(anchor, 0, d)};
    if (d >= 2 && finer(ids[0], d) && finer(ids[1], d) && finer(ids[2], d) && finer(ids[3], d)) {
      const std::uint32_t h = d / 2;
      const Point mid = in_plane(anchor, h, h);
      Point half[4];  // edge midpoints, edge k from corner k to k+1
      for (int k = 0; k < 4; ++k)
        for (int i = 0; i < 3; ++i) half[k][i] = (sq[k][i] + sq[(k + 1) % 4][i]) / 2;
      // All five slots at once: the look-ups overlap instead of waiting for memory in turn.
      prefetch(in_.corners, mid);
      for (const Point& p : half) prefetch(in_.corners, p);
      const std::uint32_t centre = lookup(in_.corners, mid);
      if (centre != NodeTable::kNone) {
        // A centre node comes with the four midpoints (the finer leaves across have them).
        std::uint32_t m[4];
        for (int k = 0; k < 4; ++k) m[k] = lookup(in_.corners, half[k]);
        split_square(anchor, h, {ids[0], m[0], centre, m[3]});
        split_square(in_plane(anchor, h, 0), h, {m[0], ids[1], m[1], centre});
        split_square(in_plane(anchor, 0, h), h, {m[3], centre, m[2], ids[3]});
        split_square(mid, h, {centre, m[1], ids[2], m[2]});
        return;
      }
    }
    cycle_.clear(), cycle_id_.clear(), square_corner_.clear();
    for (int k = 0; k < 4; ++k) {
      cycle_.push_back(sq[k]), cycle_id_.push_back(ids[k]), square_corner_.push_back(1);
      edge_nodes(sq[k], sq[(k + 1) % 4], d, ids[k], ids[(k + 1) % 4]);
    }
    // Seen from the cell centre the +axis face's cycle runs clockwise: reverse it there.
    if (face_ & 1) {
      std::reverse(cycle_.begin() + 1, cycle_.end());
      std::reverse(cycle_id_.begin() + 1, cycle_id_.end());
      std::reverse(square_corner_.begin() + 1, square_corner_.end());
    }
    const Contact k = contact(face_, anchor);
    out_ids_.clear();
    for (std::size_t i = 0; i < cycle_.size(); ++i) out_ids_.push_back(node(cycle_[i], cycle_id_[i]));
    const std::size_t n = out_ids_.size();
    auto at = [&](std::size_t i) { return out_ids_[i % n]; };
    auto pyramid = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d2) {
      const std::uint32_t e = begin_element(ElementType::Pyramid5);
      part_.conn.insert(part_.conn.end(), {a, b, c, d2, centre_});
      record_side(k, e, kPyramidBase);
    };
    auto tet = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      const std::uint32_t e = begin_element(ElementType::Tet4);
      part_.conn.insert(part_.conn.end(), {a, b, c, centre_});
      record_side(k, e, kTetBase);
    };
    if (n == 4) return pyramid(at(0), at(1), at(2), at(3));
    std::size_t first = 0;  // the first edge node
    while (square_corner_[first]) ++first;
    if (n == 5) {  // one midpoint m: triangles (m, next, next+1) around the square
      for (std::size_t i = 1; i <= 3; ++i) tet(at(first), at(first + i), at(first + i + 1));
      return;
    }
    if (n == 6 && !square_corner_[(first + 3) % n]) {  // midpoints of two opposite edges
      pyramid(at(first), at(first + 1), at(first + 2), at(first + 3));
      pyramid(at(first + 3), at(first + 4), at(first + 5), at(first + 6));
      return;
    }
    const std::uint32_t mid = node(in_plane(anchor, d / 2, d / 2), NodeTable::kNone);
    for (std::size_t i = 0; i < n; ++i) tet(at(i), at(i + 1), mid);
  }

  const ConformingInput& in_;
  const HexMesh& mesh_;
  const Forest& f_;
  ConformingPart& part_;
  const std::uint32_t original_;
  NodeTable local_;  // this part's new nodes but the cell centres
  // Current cell and face.
  std::uint32_t cell_ = 0, centre_ = 0;
  std::size_t hint_ = 0;  // a leaf near the current cell, for Forest::find
  int face_ = 0, u_ = 1, v_ = 2;
  std::vector<Point> cycle_;
  std::vector<std::uint32_t> cycle_id_, out_ids_;
  std::vector<std::uint8_t> square_corner_;  // per cycle_ entry: a corner of the square
};

}  // namespace

void convert_cells(const ConformingInput& in, std::size_t begin, std::size_t end, ConformingPart& part) {
  CellSplitter(in, part).run(begin, end);
}

// A cell has hanging nodes iff a face centre or an edge midpoint is a corner of some leaf
// (a node at a quarter of an edge implies one at its middle: the leaves touching the edge
// there subdivide the octant beside it). Such a node needs finer leaves at the ends of its
// edge, or at the four corners of its face: only those points are looked up.
bool has_hanging_nodes(const ConformingInput& in, std::size_t c) {
  const Forest& f = in.mesh.forest();
  const Octant& o = f[in.mesh.cell_leaf()[c]];
  const std::uint32_t s = f.edge(o.level);
  if (s < 2) return false;
  const std::uint32_t h = s / 2;
  const auto hex = in.mesh.hex(c);
  unsigned fine = 0;  // bit dx + 2 dy + 4 dz: a leaf finer than c at that corner
  for (int k = 0; k < 8; ++k)
    if (in.level[hex[k]] > o.level) fine |= 1u << (kHexCorner[k][0] + 2 * kHexCorner[k][1] + 4 * kHexCorner[k][2]);
  if (!fine) return false;
  auto bit = [&](int dx, int dy, int dz) { return (fine >> (dx + 2 * dy + 4 * dz)) & 1; };
  Point pts[18];
  int n = 0;
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    auto corner = [&](int da, int du, int dv) {
      int d[3];
      d[a] = da, d[u] = du, d[v] = dv;
      return bit(d[0], d[1], d[2]);
    };
    for (int side = 0; side < 2; ++side)
      if (corner(side, 0, 0) && corner(side, 1, 0) && corner(side, 0, 1) && corner(side, 1, 1)) {
        Point p{o.x, o.y, o.z};
        p[a] += side * s, p[u] += h, p[v] += h;
        pts[n++] = p;  // face centre
      }
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        if (corner(0, i, j) && corner(1, i, j)) {
          Point p{o.x, o.y, o.z};
          p[a] += h, p[u] += i * s, p[v] += j * s;
          pts[n++] = p;  // midpoint of an edge along axis a
        }
  }
  for (int i = 0; i < n; ++i) prefetch(in.corners, pts[i]);
  for (int i = 0; i < n; ++i)
    if (lookup(in.corners, pts[i]) != NodeTable::kNone) return true;
  return false;
}

std::uint8_t contact_faces(const HexMesh& mesh, std::size_t c) {
  const Forest& f = mesh.forest();
  const std::int32_t m = mesh.material()[c];
  std::uint8_t bits = 0;
  for (int face = 0; face < 6; ++face)
    f.for_each_face_neighbor(mesh.cell_leaf()[c], face, [&](std::size_t i) {
      const std::uint32_t oc = mesh.leaf_cell()[i];
      if (oc != HexMesh::kNoCell && mesh.material()[oc] == m) return true;
      bits |= std::uint8_t(1u << face);
      return false;
    });
  return bits;
}

}  // namespace hulk::detail
