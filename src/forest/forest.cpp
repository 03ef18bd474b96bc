// Forest basics: construction, geometry, point location, checks.
#include "hulk/forest/forest.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "hulk/common/error.hpp"

namespace hulk {

Forest::Forest(const Box3& box, int nx, int ny, int nz, int lattice_level) : box_(box) {
  if (box.empty() || !(box.volume() > 0))
    throw ModelError("forest: the domain box is empty or flat");
  if (nx < 1 || ny < 1 || nz < 1) throw ModelError("forest: the root grid needs >= 1 cell per axis");
  if (lattice_level < 0 || lattice_level > kMaxLattice)
    throw ModelError("forest: lattice level " + std::to_string(lattice_level) + " outside 0.." +
                     std::to_string(kMaxLattice));
  L_ = lattice_level;
  const int n[3] = {nx, ny, nz};
  for (int a = 0; a < 3; ++a) {
    std::uint64_t ext = std::uint64_t(n[a]) << L_;
    if (ext >= (std::uint64_t(1) << 32))
      throw ModelError("forest: root grid " + std::to_string(n[a]) + " with lattice level " +
                       std::to_string(L_) + " exceeds 32-bit lattice coordinates");
    n_[a] = n[a];
    N_[a] = std::uint32_t(ext);
    h_[a] = (box.hi[a] - box.lo[a]) / double(ext);
  }
  const std::uint64_t count = std::uint64_t(nx) * ny * nz;
  if (count >= 0xffffffffu) throw ModelError("forest: too many root cells");
  leaves_.reserve(count);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        leaves_.push_back({std::uint32_t(i) << L_, std::uint32_t(j) << L_, std::uint32_t(k) << L_, 0});
  std::sort(leaves_.begin(), leaves_.end(),
            [](const Octant& a, const Octant& b) { return morton_less(a, b); });
  index_keys();
}

void Forest::index_keys() {
  keys_.clear();
  constexpr std::uint32_t kLimit = std::uint32_t(1) << 21;
  if (N_[0] > kLimit || N_[1] > kLimit || N_[2] > kLimit) return;
  keys_.resize(leaves_.size());
  for (std::size_t i = 0; i < leaves_.size(); ++i) {
    const Octant& o = leaves_[i];
    keys_[i] = morton_key21(o.x, o.y, o.z);
  }
}

std::vector<std::size_t> Forest::count_per_level() const {
  std::vector<std::size_t> c(L_ + 1, 0);
  for (const Octant& o : leaves_) ++c[o.level];
  return c;
}

namespace {
Box3 octant_box(const Forest& f, std::uint32_t x, std::uint32_t y, std::uint32_t z, int level) {
  const std::uint64_t s = f.edge(level);
  Box3 b;
  b.lo = {f.coord(0, x), f.coord(1, y), f.coord(2, z)};
  b.hi = {f.coord(0, x + s), f.coord(1, y + s), f.coord(2, z + s)};
  return b;
}
}  // namespace

Box3 Forest::cell_box(std::size_t n) const {
  const Octant& o = leaves_[n];
  return octant_box(*this, o.x, o.y, o.z, o.level);
}

Box3 Forest::parent_box(std::size_t n) const {
  const Octant& o = leaves_[n];
  if (o.level == 0) return cell_box(n);
  const std::uint32_t mask = ~(edge(o.level - 1) - 1);
  return octant_box(*this, o.x & mask, o.y & mask, o.z & mask, o.level - 1);
}

Vec3 Forest::centre(std::size_t n) const {
  const Octant& o = leaves_[n];
  const std::uint64_t s = edge(o.level);
  const std::uint64_t c[3] = {2 * std::uint64_t(o.x) + s, 2 * std::uint64_t(o.y) + s,
                              2 * std::uint64_t(o.z) + s};
  Vec3 p;
  for (int a = 0; a < 3; ++a) p[a] = box_.lo[a] + double(c[a]) * (0.5 * h_[a]);
  return p;
}

double Forest::volume(std::size_t n) const {
  Box3 b = cell_box(n);
  return b.volume();
}

bool Forest::on_boundary(std::size_t n, int face) const {
  Octant q;
  return !across(leaves_[n], face, q);
}

namespace {
// The last index i in [0, n) with le(i), for a predicate true on a prefix that holds le(0):
// galloping from `hint`, then bisection, so nearby look-ups are cheap.
template <class Le>
std::size_t gallop(std::size_t n, std::size_t hint, Le&& le) {
  // Gallop from the hint to a bracket [lo, hi) with le(lo) and !le(hi) (hi == n allowed).
  std::size_t lo, hi;
  if (le(hint)) {
    lo = hint;
    std::size_t step = 1;
    while (true) {
      std::size_t probe = lo + step;
      if (probe >= n) {
        hi = n;
        break;
      }
      if (!le(probe)) {
        hi = probe;
        break;
      }
      lo = probe;
      step <<= 1;
    }
  } else {
    hi = hint;
    std::size_t step = 1;
    while (true) {
      if (hi <= step) {
        lo = 0;  // leaf 0 has the smallest anchor, so le(0) holds
        break;
      }
      std::size_t probe = hi - step;
      if (le(probe)) {
        lo = probe;
        break;
      }
      hi = probe;
      step <<= 1;
    }
  }
  while (hi - lo > 1) {
    std::size_t mid = lo + (hi - lo) / 2;
    if (le(mid))
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}
}  // namespace

std::size_t Forest::find(std::uint32_t x, std::uint32_t y, std::uint32_t z, std::size_t hint) const {
  if (x >= N_[0] || y >= N_[1] || z >= N_[2] || leaves_.empty()) return npos;
  const std::size_t n = leaves_.size();
  if (hint >= n) hint = 0;
  if (!keys_.empty()) {
    const std::uint64_t k = morton_key21(x, y, z);
    return gallop(n, hint, [&](std::size_t i) { return keys_[i] <= k; });
  }
  // le(i): anchor of leaf i is at or before the point in Morton order.
  return gallop(n, hint, [&](std::size_t i) {
    const Octant& o = leaves_[i];
    return !morton_less(x, y, z, o.x, o.y, o.z);
  });
}


std::vector<std::uint32_t> Forest::face_neighbors(std::size_t n, int face) const {
  std::vector<std::uint32_t> out;
  for_each_face_neighbor(n, face, [&](std::size_t i) { out.push_back(std::uint32_t(i)); });
  return out;
}

void Forest::check_invariants(Balance mode) const {
  auto fail = [](const std::string& what, std::size_t n) {
    throw std::logic_error("forest invariant: " + what + " at leaf " + std::to_string(n));
  };
  if (leaves_.empty()) throw std::logic_error("forest invariant: no leaves");
  unsigned __int128 total = 0;
  for (std::size_t n = 0; n < leaves_.size(); ++n) {
    const Octant& o = leaves_[n];
    if (o.level > L_) fail("level beyond the lattice", n);
    const std::uint64_t s = edge(o.level);
    if (o.x % s || o.y % s || o.z % s) fail("anchor not aligned to its level", n);
    if (o.x + s > N_[0] || o.y + s > N_[1] || o.z + s > N_[2]) fail("leaf outside the domain", n);
    total += (unsigned __int128)(s * s) * s;
    if (n > 0) {
      const Octant& p = leaves_[n - 1];
      if (!morton_less(p, o)) fail("not strictly in Morton order", n);
      const std::uint64_t ps = edge(p.level);
      // In Morton order an overlap can only be o inside its predecessor p.
      if (o.x >= p.x && o.x < p.x + ps && o.y >= p.y && o.y < p.y + ps && o.z >= p.z &&
          o.z < p.z + ps)
        fail("overlaps the previous leaf", n);
    }
  }
  const unsigned __int128 want = (unsigned __int128)N_[0] * N_[1] * N_[2];
  if (total != want) throw std::logic_error("forest invariant: leaf volumes do not sum to the box");
  if (!is_balanced(mode))
    throw std::logic_error(std::string("forest invariant: not 2:1 balanced (") +
                           (mode == Balance::Vertex ? "vertex" : "face") + " mode)");
}

}  // namespace hulk
