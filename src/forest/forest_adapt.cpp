// Forest adaptation: refinement closed by a balance ripple, safe coarsening, rebuild in one pass.
#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <string>

#include "hulk/common/parallel.hpp"
#include "hulk/forest/forest.hpp"

namespace hulk {

namespace {
// Same-size octant of leaf o shifted by (dx,dy,dz) cells; false if outside the domain.
bool shifted(const Octant& o, const int* d, std::int64_t s, const std::uint32_t* N,
             std::uint32_t* p) {
  const std::int64_t c[3] = {o.x, o.y, o.z};
  for (int a = 0; a < 3; ++a) {
    std::int64_t v = c[a] + d[a] * s;
    if (v < 0 || v >= std::int64_t(N[a])) return false;
    p[a] = std::uint32_t(v);
  }
  return true;
}

// Coarser neighbours of a leaf o (level >= 1) lie in the parent-level octants next to o's parent
// on o's side: 7 of them (vertex mode) or 3 (face mode), instead of 26 same-size look-ups.
// Calls fn(x, y, z) with the anchor of each such octant inside the domain.
template <class F>
void outward_parent_octants(const Octant& o, int L, Balance mode, const std::uint32_t* N, F&& fn) {
  const int sh = L - o.level;
  const std::int64_t S = std::int64_t(2) << sh;  // parent edge
  const std::int64_t c[3] = {o.x, o.y, o.z};
  std::int64_t base[3];
  int out[3];
  for (int a = 0; a < 3; ++a) {
    base[a] = c[a] & ~(S - 1);
    out[a] = ((c[a] >> sh) & 1) ? 1 : -1;
  }
  for (int m = 1; m < 8; ++m) {
    if (mode == Balance::Face && (m & (m - 1))) continue;  // one axis only
    std::int64_t p[3];
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      p[a] = base[a] + (((m >> a) & 1) ? out[a] * S : 0);
      if (p[a] < 0 || p[a] >= std::int64_t(N[a])) inside = false;
    }
    if (inside) fn(std::uint32_t(p[0]), std::uint32_t(p[1]), std::uint32_t(p[2]));
  }
}
}  // namespace


bool Forest::is_balanced(Balance mode, unsigned threads) const {
  std::atomic<bool> ok{true};
  auto range = [&](std::size_t b, std::size_t e) {
    for (std::size_t n = b; n < e && ok.load(std::memory_order_relaxed); ++n) {
      const Octant& o = leaves_[n];
      if (o.level < 2) continue;
      outward_parent_octants(o, L_, mode, N_, [&](std::uint32_t x, std::uint32_t y, std::uint32_t z) {
        if (leaves_[find(x, y, z, n)].level + 1 < o.level) ok = false;
      });
    }
  };
  parallel_for(leaves_.size(), threads, range, 65536);
  return ok;
}

Forest::AdaptPlan Forest::plan_adapt(std::span<const std::int8_t> flags, const AdaptOptions& opts) const {
  const std::size_t n = leaves_.size();
  if (flags.size() != n)
    throw std::invalid_argument("forest adapt: " + std::to_string(flags.size()) + " flags for " +
                                std::to_string(n) + " leaves");
  const int max_level = opts.max_level < 0 ? L_ : std::min(opts.max_level, L_);
  AdaptPlan p;
  p.refine.assign(n, 0);
  p.merge.assign(n, 0);

  // 1. Requested refinement, then the ripple: a refined leaf forces every strictly coarser
  // neighbour to refine (its children would otherwise be two levels finer). The refined set is
  // the closure of the flags under that rule, whatever the order it is found in, so it grows in
  // rounds: the leaves new in one round are scanned in parallel, each forced leaf claimed once
  // (an atomic mark) and scanned in the next round. With a balanced input every leaf refines at
  // most once.
  std::vector<std::uint32_t> frontier;
  for (std::size_t i = 0; i < n; ++i)
    if (flags[i] > 0 && leaves_[i].level < max_level) {
      p.refine[i] = 1;
      frontier.push_back(std::uint32_t(i));
    }
  std::size_t refined = frontier.size();
  const unsigned threads = std::max(1u, opts.threads);
  std::vector<std::uint32_t> next;
  while (!frontier.empty()) {
    constexpr std::size_t kChunk = 4096;
    const std::size_t chunks = (frontier.size() + kChunk - 1) / kChunk;
    std::vector<std::vector<std::uint32_t>> forced(chunks);  // per chunk: its new leaves, in order
    parallel_for(chunks, threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k)
        for (std::size_t j = k * kChunk; j < std::min(frontier.size(), (k + 1) * kChunk); ++j) {
          const std::size_t a = frontier[j];
          const Octant& o = leaves_[a];
          if (o.level == 0) continue;  // nothing is coarser than a root
          outward_parent_octants(o, L_, opts.balance, N_, [&](std::uint32_t x, std::uint32_t y, std::uint32_t z) {
            std::size_t c = find(x, y, z, a);
            if (leaves_[c].level >= o.level) return;
            std::atomic_ref<std::uint8_t> mark(p.refine[c]);
            if (mark.load(std::memory_order_relaxed) == 0 && mark.exchange(1, std::memory_order_relaxed) == 0)
              forced[k].push_back(std::uint32_t(c));
          });
        }
    }, 1);
    next.clear();
    for (const auto& v : forced) next.insert(next.end(), v.begin(), v.end());
    refined += next.size();
    frontier.swap(next);
  }

  // 2. Coarsening of full families flagged kCoarsen, none refined, whose merged cell stays
  // balanced against the (conservatively estimated) new levels around it. Each family is tested
  // where its first leaf is, on its own (p.refine is final), so ranges of leaves run in parallel.
  auto merges = [&](std::size_t i) {
    const Octant& f = leaves_[i];
    if (f.level == 0 || flags[i] >= 0 || i + 8 > n) return false;
    const int l = f.level;
    const std::uint32_t s = edge(l);
    if ((f.x / s) % 2 || (f.y / s) % 2 || (f.z / s) % 2) return false;  // not child 0
    const Octant& last = leaves_[i + 7];
    if (last.level != l || last.x != f.x + s || last.y != f.y + s || last.z != f.z + s) return false;
    for (std::size_t k = i; k < i + 8; ++k)
      if (flags[k] >= 0 || p.refine[k]) return false;
    for (int w = -1; w <= 2; ++w)
      for (int v = -1; v <= 2; ++v)
        for (int u = -1; u <= 2; ++u) {
          const int outside = (u < 0 || u > 1) + (v < 0 || v > 1) + (w < 0 || w > 1);
          if (outside == 0) continue;
          if (opts.balance == Balance::Face && outside != 1) continue;
          const int d[3] = {u, v, w};
          std::uint32_t q[3];
          if (!shifted(f, d, s, N_, q)) continue;
          std::size_t c = find(q[0], q[1], q[2], i);
          const int lc = leaves_[c].level;
          if (lc > l || (lc == l && p.refine[c])) return false;
        }
    return true;
  };
  std::atomic<std::size_t> merged{0};
  parallel_for(n, std::max(1u, opts.threads), [&](std::size_t b, std::size_t e) {
    std::size_t m = 0;
    for (std::size_t i = b; i < e; ++i)
      if (merges(i)) {
        p.merge[i] = 1;
        ++m;
      }
    merged += m;
  }, 65536);
  p.count = n + 7 * refined - 7 * merged.load();
  return p;
}


namespace {
void push_children(std::vector<Octant>& out, const Octant& o, std::uint32_t h) {
  const std::uint8_t l = o.level + 1;
  for (int c = 0; c < 8; ++c)
    out.push_back({o.x + ((c & 1) ? h : 0), o.y + ((c & 2) ? h : 0), o.z + ((c & 4) ? h : 0), l});
}
}  // namespace

Forest Forest::adapt(std::span<const std::int8_t> flags, const AdaptOptions& opts,
                     std::vector<Provenance>* from) const {
  return adapt(plan_adapt(flags, opts), from);
}

Forest Forest::adapt(const AdaptPlan& p, std::vector<Provenance>* from) const {
  if (p.refine.size() != leaves_.size() || p.merge.size() != leaves_.size())
    throw std::invalid_argument("forest adapt: plan for " + std::to_string(p.refine.size()) + " leaves, forest has " +
                                std::to_string(leaves_.size()));
  Forest out;
  out.box_ = box_;
  std::copy(n_, n_ + 3, out.n_);
  std::copy(N_, N_ + 3, out.N_);
  std::copy(h_, h_ + 3, out.h_);
  out.L_ = L_;
  out.leaves_.reserve(p.count);
  if (from) {
    from->clear();
    from->reserve(p.count);
  }
  const std::size_t n = leaves_.size();
  for (std::size_t i = 0; i < n;) {
    const Octant& o = leaves_[i];
    if (p.merge[i]) {
      out.leaves_.push_back({o.x, o.y, o.z, std::uint8_t(o.level - 1)});
      if (from) from->push_back({std::uint32_t(i), Origin::Coarsened});
      i += 8;
    } else if (p.refine[i]) {
      push_children(out.leaves_, o, edge(o.level + 1));
      if (from) from->insert(from->end(), 8, Provenance{std::uint32_t(i), Origin::Refined});
      ++i;
    } else {
      out.leaves_.push_back(o);
      if (from) from->push_back({std::uint32_t(i), Origin::Same});
      ++i;
    }
  }
  out.index_keys();
  return out;
}

Forest Forest::refined_all(int times, std::vector<Provenance>* from) const {
  Forest cur = *this;
  std::vector<std::uint32_t> origin(size());
  for (std::size_t i = 0; i < origin.size(); ++i) origin[i] = std::uint32_t(i);
  std::vector<Origin> kind(size(), Origin::Same);
  for (int t = 0; t < times; ++t) {
    std::vector<Octant> next;
    std::vector<std::uint32_t> norigin;
    std::vector<Origin> nkind;
    next.reserve(cur.size() * 8);
    for (std::size_t i = 0; i < cur.size(); ++i) {
      const Octant& o = cur.leaves_[i];
      if (o.level >= L_) {
        next.push_back(o);
        norigin.push_back(origin[i]);
        nkind.push_back(kind[i]);
        continue;
      }
      push_children(next, o, edge(o.level + 1));
      norigin.insert(norigin.end(), 8, origin[i]);
      nkind.insert(nkind.end(), 8, Origin::Refined);
    }
    cur.leaves_ = std::move(next);
    origin = std::move(norigin);
    kind = std::move(nkind);
  }
  if (from) {
    from->resize(cur.size());
    for (std::size_t i = 0; i < cur.size(); ++i) (*from)[i] = {origin[i], kind[i]};
  }
  cur.index_keys();
  return cur;
}

}  // namespace hulk
