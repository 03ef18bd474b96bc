// Conforming conversion: transition cells split into pyramids and tetrahedra around their centre;
// every face is split by a rule that looks only at the lattice nodes on that face.
#include "hulk/hexmesh/conforming.hpp"

#include <algorithm>
#include <chrono>
#include <tuple>

#include "hulk/common/parallel.hpp"
#include "node_table.hpp"

namespace hulk {

std::string ConformingMesh::material_name(std::int32_t id) const {
  return hulk::material_name(materials_, id);
}

__int128 orient_lattice(const std::array<std::uint32_t, 3>& a, const std::array<std::uint32_t, 3>& b,
                        const std::array<std::uint32_t, 3>& c, const std::array<std::uint32_t, 3>& d) {
  __int128 u[3], v[3], w[3];
  for (int i = 0; i < 3; ++i) {
    u[i] = std::int64_t(b[i]) - std::int64_t(a[i]);
    v[i] = std::int64_t(c[i]) - std::int64_t(a[i]);
    w[i] = std::int64_t(d[i]) - std::int64_t(a[i]);
  }
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
         u[2] * (v[0] * w[1] - v[1] * w[0]);
}

using Point = std::array<std::uint32_t, 3>;

class ConformingBuilder {
 public:
  ConformingBuilder(const HexMesh& mesh, ConformingMesh& out)
      : mesh_(mesh), f_(mesh.forest()), out_(out), corners_(mesh.num_nodes() + 64), added_(1024) {}

  void run(unsigned threads) {
    index_corners();
    const std::size_t nc = mesh_.num_cells();
    std::vector<std::uint8_t> transition(nc);
    parallel_for(nc, threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t c = b; c < e; ++c) transition[c] = has_hanging_nodes(c);
    });
    mark_contact_faces();
    out_.nodes_ = mesh_.nodes();
    out_.node_lattice_ = mesh_.node_lattice();
    out_.original_nodes_ = mesh_.num_nodes();
    out_.materials_ = mesh_.materials();
    out_.box_ = f_.box();
    for (int a = 0; a < 3; ++a) out_.extent_[a] = f_.lattice_extent(a);
    // Room for the usual outcome (about 22 elements of ~4.3 nodes per split cell).
    const std::size_t split = std::size_t(std::count(transition.begin(), transition.end(), 1));
    const std::size_t elements = nc - split + 22 * split;
    out_.conn_.reserve(8 * (nc - split) + 95 * split);
    out_.type_.reserve(elements), out_.material_.reserve(elements), out_.level_.reserve(elements);
    out_.source_.reserve(elements), out_.offset_.reserve(elements + 1);
    for (std::size_t c = 0; c < nc; ++c) {
      if (transition[c]) {
        split_cell(std::uint32_t(c));
        ++out_.stats_.transition_cells;
      } else {
        emit_hex(std::uint32_t(c));
      }
    }
    auto key = [](const InterfaceSide& s) { return std::tuple(s.material, s.other, s.element, s.side); };
    std::sort(out_.interfaces_.begin(), out_.interfaces_.end(),
              [&](const InterfaceSide& x, const InterfaceSide& y) { return key(x) < key(y); });
    out_.stats_.added_nodes = out_.nodes_.size() - out_.original_nodes_;
    for (ElementType t : out_.type_) ++out_.stats_.count[int(t)];
    measure_quality();
  }

 private:
  // Every corner of every leaf, dropped ones included, so that the face rule sees the same
  // nodes from both sides even next to dropped cells. Kept corners are the hex mesh's nodes.
  void index_corners() {
    const auto& lat = mesh_.node_lattice();
    bool fresh;
    for (std::size_t v = 0; v < lat.size(); ++v) corners_.get(lat[v][0], lat[v][1], lat[v][2], std::uint32_t(v), fresh);
    std::uint32_t next = std::uint32_t(lat.size());
    for (std::size_t n = 0; n < f_.size(); ++n) {
      if (mesh_.leaf_cell()[n] != HexMesh::kNoCell) continue;
      const Octant& o = f_[n];
      const std::uint32_t s = f_.edge(o.level);
      for (const auto& k : kHexCorner) {
        corners_.get(o.x + k[0] * s, o.y + k[1] * s, o.z + k[2] * s, next, fresh);
        next += fresh;
      }
    }
  }

  bool is_corner(const Point& p) const { return corners_.find(p[0], p[1], p[2]) != detail::NodeTable::kNone; }

  // Output node of a lattice point: a hex-mesh node, or a new one (centres, and corners of
  // dropped leaves that a kept cell's split uses) numbered on first use.
  std::uint32_t node(const Point& p) {
    const std::uint32_t id = corners_.find(p[0], p[1], p[2]);
    if (id < out_.original_nodes_) return id;
    bool fresh;
    const std::uint32_t n = added_.get(p[0], p[1], p[2], std::uint32_t(out_.nodes_.size()), fresh);
    if (fresh) {
      out_.nodes_.push_back(f_.lattice_point(p[0], p[1], p[2]));
      out_.node_lattice_.push_back(p);
    }
    return n;
  }

  Point corner(const Octant& o, std::uint32_t s, int dx, int dy, int dz) const {
    return {o.x + dx * s, o.y + dy * s, o.z + dz * s};
  }

  // A cell has hanging nodes iff a face centre or an edge midpoint is a corner of some leaf
  // (a node at a quarter of an edge implies one at its middle: the leaves touching the edge
  // there subdivide the octant beside it).
  bool has_hanging_nodes(std::size_t c) const {
    const Octant& o = f_[mesh_.cell_leaf()[c]];
    const std::uint32_t s = f_.edge(o.level);
    if (s < 2) return false;
    const std::uint32_t h = s / 2;
    for (int a = 0; a < 3; ++a) {
      const int u = (a + 1) % 3, v = (a + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        Point p{o.x, o.y, o.z};
        p[a] += side * s, p[u] += h, p[v] += h;
        if (is_corner(p)) return true;  // face centre
      }
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
          Point p{o.x, o.y, o.z};
          p[a] += h, p[u] += i * s, p[v] += j * s;
          if (is_corner(p)) return true;  // midpoint of an edge along axis a
        }
    }
    return false;
  }

  // Per cell, bit f set when some leaf across face f has another material or is dropped.
  void mark_contact_faces() {
    contact_.assign(mesh_.num_cells(), 0);
    const auto& mat = mesh_.material();
    mesh_.for_each_face_connection(
        [&](const FaceConnection& fc) {
          const bool differs = fc.low == FaceConnection::kNone || fc.high == FaceConnection::kNone ||
                               mat[fc.low] != mat[fc.high];
          if (!differs) return;
          if (fc.low != FaceConnection::kNone) contact_[fc.low] |= std::uint8_t(1u << (2 * fc.axis + 1));
          if (fc.high != FaceConnection::kNone) contact_[fc.high] |= std::uint8_t(1u << (2 * fc.axis));
        },
        true);
  }

  std::uint32_t begin_element(ElementType t, std::uint32_t c) {
    out_.type_.push_back(t);
    out_.material_.push_back(mesh_.material()[c]);
    out_.level_.push_back(mesh_.level()[c]);
    out_.source_.push_back(c);
    return std::uint32_t(out_.type_.size() - 1);
  }
  void end_element() { out_.offset_.push_back(out_.conn_.size()); }

  // Where the square of face f of cell c whose lowest in-plane corner is `anchor` lies: on the
  // box, against a dropped leaf, against a leaf of a higher material, or none of these.
  struct Contact {
    enum Kind : std::uint8_t { Inside, Box, Dropped, Interface } kind = Inside;
    std::int32_t other = 0;
  };
  Contact contact(std::uint32_t c, int f, const Point& anchor) const {
    const std::size_t leaf = mesh_.cell_leaf()[c];
    if (f_.on_boundary(leaf, f)) return {Contact::Box};
    if (!((contact_[c] >> f) & 1)) return {};
    // The leaf across holds the whole square (the split refines both sides' faces).
    Point q = anchor;
    if (!(f & 1)) q[f / 2] -= 1;
    const std::uint32_t oc = mesh_.leaf_cell()[f_.find(q[0], q[1], q[2], leaf)];
    if (oc == HexMesh::kNoCell) return {Contact::Dropped};
    const std::int32_t om = mesh_.material()[oc];
    return mesh_.material()[c] < om ? Contact{Contact::Interface, om} : Contact{};
  }
  void record_side(const Contact& k, std::uint32_t c, int f, std::uint32_t e, int side) {
    switch (k.kind) {
      case Contact::Box: out_.box_sides_[f].push_back({e, std::uint8_t(side)}); return;
      case Contact::Dropped: out_.dropped_.push_back({e, std::uint8_t(side)}); return;
      case Contact::Interface:
        out_.interfaces_.push_back({mesh_.material()[c], k.other, e, std::uint8_t(side)});
        return;
      case Contact::Inside: return;
    }
  }

  void emit_hex(std::uint32_t c) {
    const std::uint32_t e = begin_element(ElementType::Hex8, c);
    for (std::uint32_t v : mesh_.hex(c)) out_.conn_.push_back(v);
    end_element();
    const Octant& o = f_[mesh_.cell_leaf()[c]];
    const std::uint32_t s = f_.edge(o.level);
    for (int f = 0; f < 6; ++f) {
      Point anchor{o.x, o.y, o.z};
      if (f & 1) anchor[f / 2] += s;
      record_side(contact(c, f, anchor), c, f, e, f);
    }
  }

  void split_cell(std::uint32_t c) {
    const Octant& o = f_[mesh_.cell_leaf()[c]];
    const std::uint32_t s = f_.edge(o.level);
    cell_ = c;
    centre_ = node(corner(o, s / 2, 1, 1, 1));
    for (int f = 0; f < 6; ++f) {
      const int a = f / 2, u = (a + 1) % 3, v = (a + 2) % 3;
      Point anchor{o.x, o.y, o.z};
      if (f & 1) anchor[a] += s;
      face_ = f, axis_ = a, u_ = u, v_ = v;
      split_square(anchor, s);
    }
  }

  // Lattice point of the current face plane at in-plane offsets (du, dv) from `anchor`.
  Point in_plane(const Point& anchor, std::uint32_t du, std::uint32_t dv) const {
    Point p = anchor;
    p[u_] += du, p[v_] += dv;
    return p;
  }

  // Nodes strictly inside segment p-q (length len), in order from p.
  void edge_nodes(const Point& p, const Point& q, std::uint32_t len, std::vector<Point>& out) const {
    if (len < 2) return;
    Point m;
    for (int i = 0; i < 3; ++i) m[i] = (p[i] + q[i]) / 2;
    if (!is_corner(m)) return;
    edge_nodes(p, m, len / 2, out);
    out.push_back(m);
    edge_nodes(m, q, len / 2, out);
  }

  // The face rule: a square whose centre is a node splits in four; otherwise it is one quad
  // (no nodes on its edges), two quads (midpoints of two opposite edges), three triangles from
  // the midpoint of one edge, or else a fan of triangles from its centre (a new node) to the
  // segments between its boundary nodes.
  void split_square(const Point& anchor, std::uint32_t d) {
    if (d >= 2 && is_corner(in_plane(anchor, d / 2, d / 2))) {
      const std::uint32_t h = d / 2;
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) split_square(in_plane(anchor, i * h, j * h), h);
      return;
    }
    // Boundary counter-clockwise seen from +axis (u x v = axis).
    const Point sq[4] = {anchor, in_plane(anchor, d, 0), in_plane(anchor, d, d), in_plane(anchor, 0, d)};
    cycle_.clear();
    square_corner_.clear();
    for (int k = 0; k < 4; ++k) {
      cycle_.push_back(sq[k]);
      square_corner_.push_back(1);
      edge_nodes(sq[k], sq[(k + 1) % 4], d, cycle_);
      square_corner_.resize(cycle_.size(), 0);
    }
    // Seen from the cell centre the +axis face's cycle runs clockwise: reverse it there.
    if (face_ & 1) {
      std::reverse(cycle_.begin() + 1, cycle_.end());
      std::reverse(square_corner_.begin() + 1, square_corner_.end());
    }
    const Contact k = contact(cell_, face_, anchor);
    ids_.clear();
    for (const Point& p : cycle_) ids_.push_back(node(p));
    const std::size_t n = ids_.size();
    auto at = [&](std::size_t i) { return ids_[i % n]; };
    auto pyramid = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d2) {
      const std::uint32_t e = begin_element(ElementType::Pyramid5, cell_);
      out_.conn_.insert(out_.conn_.end(), {a, b, c, d2, centre_});
      end_element();
      record_side(k, cell_, face_, e, kPyramidBase);
    };
    auto tet = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      const std::uint32_t e = begin_element(ElementType::Tet4, cell_);
      out_.conn_.insert(out_.conn_.end(), {a, b, c, centre_});
      end_element();
      record_side(k, cell_, face_, e, kTetBase);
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
    const std::uint32_t mid = node(in_plane(anchor, d / 2, d / 2));
    for (std::size_t i = 0; i < n; ++i) tet(at(i), at(i + 1), mid);
  }

  // Scaled Jacobian range of the new elements only: the hexes are boxes (1).
  void measure_quality() {
    double lo = 1, hi = 1;
    bool any = false;
    std::vector<Vec3> pts;
    for (std::size_t e = 0; e < out_.num_cells(); ++e) {
      if (out_.type(e) == ElementType::Hex8) continue;
      pts.clear();
      for (std::uint32_t v : out_.element(e)) pts.push_back(out_.nodes()[v]);
      const double q = scaled_jacobian(out_.type(e), pts);
      if (!any) lo = hi = q, any = true;
      lo = std::min(lo, q), hi = std::max(hi, q);
    }
    out_.stats_.min_scaled_jacobian = lo, out_.stats_.max_scaled_jacobian = hi;
  }

  const HexMesh& mesh_;
  const Forest& f_;
  ConformingMesh& out_;
  detail::NodeTable corners_, added_;
  std::vector<std::uint8_t> contact_;
  // Current cell and face of split_cell.
  std::uint32_t cell_ = 0, centre_ = 0;
  int face_ = 0, axis_ = 0, u_ = 1, v_ = 2;
  std::vector<Point> cycle_;
  std::vector<std::uint8_t> square_corner_;  // per cycle_ entry: a corner of the square
  std::vector<std::uint32_t> ids_;
};

ConformingMesh make_conforming(const HexMesh& mesh, unsigned threads) {
  const auto t0 = std::chrono::steady_clock::now();
  ConformingMesh out;
  ConformingBuilder(mesh, out).run(threads);
  out.stats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace hulk
