// Linear octree over a background grid of root cells (p4est-like): leaves in one vector sorted
// by the Morton code of their anchors, geometry derived from integer lattice coordinates.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

#include "hulk/common/geometry.hpp"
#include "hulk/common/morton.hpp"

namespace hulk {

// Which neighbours the 2:1 level balance looks at. Vertex: face, edge and vertex neighbours
// (deal.II's limit_level_difference_at_vertices); Face: face neighbours only.
enum class Balance { Vertex, Face };

// A cell of the octree: anchor (lowest corner) on the finest lattice plus its level. A leaf of
// level l has edge 2^(L-l) lattice units and its anchor is a multiple of that.
struct Octant {
  std::uint32_t x = 0, y = 0, z = 0;
  std::uint8_t level = 0;
  friend bool operator==(const Octant&, const Octant&) = default;
};

// Morton order of lattice points (z most significant at every bit), computed without building
// the interleaved key (coordinates may need up to 32 bits each).
inline bool morton_less(std::uint32_t x1, std::uint32_t y1, std::uint32_t z1, std::uint32_t x2,
                        std::uint32_t y2, std::uint32_t z2) {
  auto msb_less = [](std::uint32_t a, std::uint32_t b) { return a < b && a < (a ^ b); };
  std::uint32_t ex = x1 ^ x2, ey = y1 ^ y2, ez = z1 ^ z2;
  if (msb_less(ez, ey) || msb_less(ez, ex)) return msb_less(ey, ex) ? x1 < x2 : y1 < y2;
  return z1 < z2;
}
// The interleaved Morton key of a lattice point whose coordinates fit in 21 bits (bit b of x, y,
// z at 3b, 3b+1, 3b+2): keys order points as morton_less does.
inline std::uint64_t morton_key21(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return spread3(x) | spread3(y) << 1 | spread3(z) << 2;
}
// Leaf order: Morton order of anchors, ancestors (coarser) first on equal anchors.
inline bool morton_less(const Octant& a, const Octant& b) {
  if (a.x == b.x && a.y == b.y && a.z == b.z) return a.level < b.level;
  return morton_less(a.x, a.y, a.z, b.x, b.y, b.z);
}

// Per-leaf adapt request.
enum AdaptFlag : std::int8_t { kCoarsen = -1, kKeep = 0, kRefine = 1 };

// Where a leaf of an adapted forest came from (index into the old forest).
enum class Origin : std::uint8_t {
  Same,       // equal to old leaf `old`
  Refined,    // a child of old leaf `old`
  Coarsened,  // merge of old leaves old..old+7 (a full sibling family, contiguous)
};
struct Provenance {
  std::uint32_t old = 0;
  Origin kind = Origin::Same;
};

struct AdaptOptions {
  Balance balance = Balance::Vertex;
  int max_level = -1;  // refine flags at this level are dropped; -1 = the lattice level
  unsigned threads = 1;  // for plan_adapt's ripple and merge tests (the plan does not depend on it)
};

class Forest {
 public:
  static constexpr int kMaxLattice = 30;
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);

  Forest() = default;
  // nx*ny*nz root cells of equal size over `box`, at level 0; `lattice_level` L is the finest
  // level any leaf may reach (nx << L etc. must fit in 32 bits). Throws ModelError on bad input.
  Forest(const Box3& box, int nx, int ny, int nz, int lattice_level);

  // --- leaves -----------------------------------------------------------------------------
  std::size_t size() const { return leaves_.size(); }
  const Octant& operator[](std::size_t n) const { return leaves_[n]; }
  const std::vector<Octant>& leaves() const { return leaves_; }
  int level(std::size_t n) const { return leaves_[n].level; }
  std::vector<std::size_t> count_per_level() const;  // index = level, size lattice_level()+1

  // --- grid and geometry ------------------------------------------------------------------
  const Box3& box() const { return box_; }
  int lattice_level() const { return L_; }
  std::array<int, 3> roots() const { return {n_[0], n_[1], n_[2]}; }
  // Lattice extent of the whole domain along an axis (n_axis << L).
  std::uint32_t lattice_extent(int axis) const { return N_[axis]; }
  // Edge of a level-l cell in lattice units.
  std::uint32_t edge(int level) const { return std::uint32_t(1) << (L_ - level); }
  // Coordinate of lattice index i along an axis: lo + i*h_L, exactly hi at the far end. The same
  // integer always gives the same double, so shared nodes agree bit for bit.
  double coord(int axis, std::uint64_t i) const {
    return i >= N_[axis] ? box_.hi[axis] : box_.lo[axis] + double(i) * h_[axis];
  }
  Vec3 lattice_point(std::uint64_t i, std::uint64_t j, std::uint64_t k) const {
    return {coord(0, i), coord(1, j), coord(2, k)};
  }
  Box3 cell_box(std::size_t n) const;
  // The box of leaf n's parent octant (its own box at level 0): it holds the leaf's siblings.
  Box3 parent_box(std::size_t n) const;
  // Centre = lattice point of level L+1 (lo + (2i+s) * h_L/2): deterministic, one rounding.
  Vec3 centre(std::size_t n) const;
  double volume(std::size_t n) const;
  // Spacing of the finest lattice per axis.
  Vec3 lattice_spacing() const { return {h_[0], h_[1], h_[2]}; }

  // --- search -----------------------------------------------------------------------------
  // Index of the leaf containing lattice point (x,y,z) (the half-open cell [a, a+s)); npos if the
  // point is outside the domain. `hint` (any index) makes nearby look-ups cheap (galloping).
  std::size_t find(std::uint32_t x, std::uint32_t y, std::uint32_t z, std::size_t hint = 0) const;
  // Face f: 0..5 = -x,+x,-y,+y,-z,+z. Calls fn(index) for each leaf across face f of leaf n: one
  // same-size or coarser leaf, or the finer leaves touching the face (in Morton order); none at
  // the domain boundary. If fn returns bool, returning false stops the enumeration.
  template <class F>
  void for_each_face_neighbor(std::size_t n, int face, F&& fn) const;
  std::vector<std::uint32_t> face_neighbors(std::size_t n, int face) const;
  // True when the leaf touches the domain boundary on face f.
  bool on_boundary(std::size_t n, int face) const;
  // Every pair of face-adjacent leaves exactly once, as fn(fine, face, other): `fine` is the
  // finer-or-equal leaf, `face` its face (for equal levels the + face), `other` the leaf across.
  // The contact area is `fine`'s face. Order: by fine, then face.
  template <class F>
  void for_each_face_connection(F&& fn) const;
  // Per leaf: 1 if any face neighbour has a different value. Parallel over index ranges with
  // std::thread (threads <= 1: serial); the result does not depend on `threads`.
  std::vector<std::uint8_t> face_neighbor_differs(std::span<const std::int32_t> value,
                                                  int threads = 1) const;

  // --- adaptation -------------------------------------------------------------------------
  // New forest from per-leaf flags (AdaptFlag). Refinement is closed under the balance rule by
  // ripple; a sibling family is merged only when all 8 are leaves flagged kCoarsen, none is
  // refined, and the merged cell keeps the balance. Precondition: this forest is balanced in
  // opts.balance (every forest made by the constructor, refine_all and adapt is). If `from` is
  // given it receives one Provenance per new leaf.
  Forest adapt(std::span<const std::int8_t> flags, const AdaptOptions& opts = {},
               std::vector<Provenance>* from = nullptr) const;
  // The same in two steps: plan (the balance ripple and the merge tests, giving the leaf count
  // before anything is built, for --max-cells), then build from that plan.
  struct AdaptPlan {
    std::vector<std::uint8_t> refine;  // per leaf of this forest
    std::vector<std::uint8_t> merge;   // 1 at the first leaf of a sibling family to merge
    std::size_t count = 0;             // leaves of the adapted forest
  };
  AdaptPlan plan_adapt(std::span<const std::int8_t> flags, const AdaptOptions& opts = {}) const;
  // Throws std::invalid_argument if `plan` was made for a forest of another size.
  Forest adapt(const AdaptPlan& plan, std::vector<Provenance>* from = nullptr) const;
  // Refine every leaf `times` times (initial refinement); ignores levels beyond the lattice.
  Forest refined_all(int times = 1, std::vector<Provenance>* from = nullptr) const;

  // --- checks -----------------------------------------------------------------------------
  bool is_balanced(Balance mode, unsigned threads = 1) const;
  // Throws std::logic_error naming the first violation: level/alignment/domain, strict Morton
  // order, overlaps, volume tiling (exact, in lattice units), balance in `mode`.
  void check_invariants(Balance mode) const;

 private:
  // Anchor of the same-size octant across face f of leaf o; false at the domain boundary.
  bool across(const Octant& o, int face, Octant& q) const;
  // keys_ for a lattice of at most 2^21 points per axis (else left empty): find() then compares
  // one integer per probe in a dense array.
  void index_keys();
  template <class F>
  bool descend(const Octant& q, int axis, int low_side, std::size_t hint, F& fn) const;

  Box3 box_{};
  int n_[3] = {0, 0, 0};
  std::uint32_t N_[3] = {0, 0, 0};
  double h_[3] = {0, 0, 0};
  int L_ = 0;
  std::vector<Octant> leaves_;
  std::vector<std::uint64_t> keys_;  // morton_key21 of each leaf's anchor, or empty
};

// ---- template implementations ------------------------------------------------------------

namespace detail {
template <class F>
inline bool call_continue(F& fn, std::size_t i) {
  if constexpr (std::is_same_v<std::invoke_result_t<F&, std::size_t>, bool>)
    return fn(i);
  else {
    fn(i);
    return true;
  }
}
}  // namespace detail

inline bool Forest::across(const Octant& o, int face, Octant& q) const {
  const int axis = face >> 1;
  const std::uint32_t s = edge(o.level);
  q = o;
  std::uint32_t* c = axis == 0 ? &q.x : (axis == 1 ? &q.y : &q.z);
  if (face & 1) {
    if (*c + s >= N_[axis]) return false;
    *c += s;
  } else {
    if (*c == 0) return false;
    *c -= s;
  }
  return true;
}

// q is a subdivided octant (not a leaf); emit its leaves touching the plane on `low_side`
// (0: q's low face along axis, 1: its high face).
template <class F>
bool Forest::descend(const Octant& q, int axis, int low_side, std::size_t hint, F& fn) const {
  const int cl = q.level + 1;
  const std::uint32_t h = edge(cl);
  for (int child = 0; child < 8; ++child) {
    if (((child >> axis) & 1) != low_side) continue;
    Octant c{q.x + ((child & 1) ? h : 0), q.y + ((child & 2) ? h : 0),
             q.z + ((child & 4) ? h : 0), std::uint8_t(cl)};
    std::size_t i = find(c.x, c.y, c.z, hint);
    hint = i;
    if (leaves_[i].level <= cl) {
      if (!detail::call_continue(fn, i)) return false;
    } else if (!descend(c, axis, low_side, i, fn)) {
      return false;
    }
  }
  return true;
}

template <class F>
void Forest::for_each_face_neighbor(std::size_t n, int face, F&& fn) const {
  const Octant& o = leaves_[n];
  Octant q;
  if (!across(o, face, q)) return;
  std::size_t i = find(q.x, q.y, q.z, n);
  if (leaves_[i].level <= o.level) {
    detail::call_continue(fn, i);
    return;
  }
  // Finer neighbours: the children of q on the side facing leaf n.
  descend(q, face >> 1, (face & 1) ? 0 : 1, i, fn);
}

template <class F>
void Forest::for_each_face_connection(F&& fn) const {
  for (std::size_t n = 0; n < leaves_.size(); ++n) {
    const Octant& o = leaves_[n];
    for (int f = 0; f < 6; ++f) {
      Octant q;
      if (!across(o, f, q)) continue;
      std::size_t i = find(q.x, q.y, q.z, n);
      const int li = leaves_[i].level;
      if (li < o.level || (li == o.level && (f & 1))) fn(n, f, i);
    }
  }
}

}  // namespace hulk
