#include "hulk/mesh/accuracy.hpp"

#include <algorithm>
#include <array>
#include <memory>

#include "hulk/common/error.hpp"
#include "hulk/common/parallel.hpp"

namespace hulk {

namespace {

// The samples whose true material is not `material`, per true material (in order of first
// appearance); `other` (starting at `material`) becomes the most frequent one, ties to the
// smaller id. Returns how many samples disagree.
std::uint16_t tally_wrong(const std::vector<std::int32_t>& truth, std::int32_t material,
                          std::vector<std::pair<std::int32_t, std::uint16_t>>& tally, std::int32_t& other) {
  tally.clear();
  for (std::int32_t t : truth) {
    if (t == material) continue;
    auto it = std::find_if(tally.begin(), tally.end(), [&](const auto& p) { return p.first == t; });
    if (it == tally.end()) tally.emplace_back(t, 1);
    else ++it->second;
  }
  std::uint16_t total = 0, best = 0;
  for (const auto& [t, c] : tally) {
    total = static_cast<std::uint16_t>(total + c);
    if (c > best || (c == best && t < other)) {
      best = c;
      other = t;
    }
  }
  return total;
}

// The s^3 sample lattice of one leaf, classified exactly. A part whose surface misses the box
// answers once for the whole box; for a part whose surface meets it, a lattice of more than 4^3
// samples is split in octants recursively and a sub-lattice whose (closed, tight) bounding box
// the surface misses is connected and surface-free, so one query answers all of its samples.
// The samples of sub-lattices of at most 4^3 the surface reaches go down the part's tree
// together (BspTree::sides): there, one descent is cheaper than more box tests (4^3: a fifth less
// estimate time on utm-1M than octant tests down to single samples). Same answers as one query
// per sample and part.
//
// The leaves of one parent share a region (the parent's box): the parts near it, each part's
// triangles whose boxes meet it, where its BSP queries may start (BspTree::entry), and, for a
// part no triangle of which comes near, the one side of the whole region. A leaf's box tests
// then look at a handful of triangles instead of the part's AABB tree (which still answers
// where more than kMaxCandidates come near: coarse leaves of a finely triangulated surface).
class Sampler {
 public:
  Sampler(const Model& model, int s) : model_(model), s_(s), per_cell_(static_cast<std::size_t>(s) * s * s) {
    for (const Solid& solid : model.solids())
      for (const SolidPart& part : solid.parts) parts_.push_back({&part, solid.material});
    state_.resize(parts_.size());
    candidates_.resize(parts_.size());
    many_.resize(parts_.size());
    region_side_.resize(parts_.size());
    entry_.resize(parts_.size());
    pts_.resize(per_cell_);
    seen_.resize(per_cell_);
  }

  // False (and `truth` untouched) when no surface meets the closed box. `region` is a closed box
  // holding `box`; calls with the same region reuse its look-ups.
  bool classify(const Box3& box, const Box3& region, std::vector<std::int32_t>& truth) {
    enter(region);
    // Only the parts whose boxes meet this one (ids ascending, in solid order): the others are
    // outside at every sample (a model of 10,000 solids).
    near_.clear();
    bool cut = false;
    for (std::uint32_t i : region_near_) {
      const SolidPart& part = *parts_[i].part;
      if (!part.bbox().meets(box)) continue;
      near_.push_back(i);
      const bool meets = many_[i] ? part.surface().meets(box)
                                  : !candidates_[i].empty() && part.surface().meets(box, candidates_[i]);
      state_[i] = meets ? kCut : kUnknown;
      cut = cut || meets;
    }
    if (!cut) return false;
    const Vec3 size = box.extent();
    for (int i = 0; i < 3; ++i)
      for (int a = 0; a < s_; ++a) coord_[i][a] = box.lo[i] + (a + 0.5) * size[i] / s_;
    std::size_t k = 0;
    for (int c = 0; c < s_; ++c)
      for (int b = 0; b < s_; ++b)
        for (int a = 0; a < s_; ++a) pts_[k++] = {coord_[0][a], coord_[1][b], coord_[2][c]};
    // Each sample takes the first part in solid order that holds it: a part is asked only about
    // the samples no earlier part holds.
    truth.assign(per_cell_, model_.background());
    claimed_.assign(per_cell_, 0);
    left_ = per_cell_;
    for (std::uint32_t i : near_) {
      if (left_ == 0) break;
      const std::int32_t m = parts_[i].material;
      if (state_[i] == kUnknown) {  // surface-free box: one side for all of it
        if (side(i, pts_[0]) == kIn) {
          for (std::size_t k2 = 0; k2 < per_cell_; ++k2)
            if (!claimed_[k2]) claim(k2, m, truth);
        }
        continue;
      }
      // Where the part's queries inside the leaf start, and (for octant tests) its triangles
      // near the leaf.
      const SolidPart& part = *parts_[i].part;
      cell_entry_ = part.bsp().entry(box, region_entry(i));
      if (s_ > kBatchEdge) {
        if (many_[i]) {
          cell_many_ = !part.surface().candidates(box, cell_candidates_, kMaxCandidates);
        } else {
          cell_many_ = false;
          cell_candidates_.clear();
          for (const SurfaceIndex::Candidate& c : candidates_[i])
            if (c.box.meets(box)) cell_candidates_.push_back(c);
        }
      }
      split(i, m, {0, 0, 0}, {s_, s_, s_}, truth);
    }
    return true;
  }

  std::size_t per_cell() const { return per_cell_; }

  // One refinement predicted from the samples: each child takes the most frequent true material
  // of the samples it holds (children split each axis at s / 2; for odd s the middle layer goes
  // to the lower child). Returns the samples then still wrong; `delta` gets each material's
  // volume change, in samples.
  std::uint16_t lookahead(const std::vector<std::int32_t>& truth, std::int32_t own,
                          std::vector<std::pair<std::int32_t, std::int32_t>>& delta) const {
    std::uint16_t minority = 0;
    const int half = (s_ + 1) / 2;
    delta.clear();
    auto add = [&](std::int32_t m, std::int32_t v) {
      auto it = std::find_if(delta.begin(), delta.end(), [&](const auto& p) { return p.first == m; });
      if (it == delta.end()) delta.emplace_back(m, v);
      else it->second += v;
    };
    add(own, -static_cast<std::int32_t>(per_cell_));
    for (int oc = 0; oc < 8; ++oc) {
      std::array<int, 3> lo, hi;
      for (int d = 0; d < 3; ++d) {
        const bool upper = (oc >> d) & 1;
        lo[d] = upper ? half : 0;
        hi[d] = upper ? s_ : half;
      }
      std::array<std::pair<std::int32_t, std::uint16_t>, 8> seen{};
      int kinds = 0, best = -1;
      std::uint16_t count = 0;
      for (int c = lo[2]; c < hi[2]; ++c)
        for (int b = lo[1]; b < hi[1]; ++b)
          for (int a = lo[0]; a < hi[0]; ++a) {
            const std::int32_t t = truth[index(a, b, c)];
            ++count;
            int k = 0;
            while (k < kinds && seen[k].first != t) ++k;
            if (k == kinds) {
              if (kinds == 8) continue;  // more than 8 materials in one child: counted as minority
              seen[kinds++] = {t, 0};
            }
            ++seen[k].second;
            if (best < 0 || seen[k].second > seen[best].second) best = k;  // first to lead wins ties
          }
      if (best < 0) continue;  // an empty child (s = 1)
      minority = static_cast<std::uint16_t>(minority + count - seen[best].second);
      add(seen[best].first, count);
    }
    delta.erase(std::remove_if(delta.begin(), delta.end(), [](const auto& p) { return p.second == 0; }), delta.end());
    return minority;
  }

 private:
  enum : std::uint8_t { kOut, kIn, kCut, kUnknown };
  struct Part {
    const SolidPart* part;
    std::int32_t material;
  };

  std::size_t index(int a, int b, int c) const { return (static_cast<std::size_t>(c) * s_ + b) * s_ + a; }

  // A new region: its parts, their candidate triangles; sides and entries on demand.
  void enter(const Box3& region) {
    if (has_region_ && region == region_) return;
    has_region_ = true;
    region_ = region;
    model_.parts_meeting(region, region_near_);
    for (std::uint32_t i : region_near_) {
      many_[i] = !parts_[i].part->surface().candidates(region, candidates_[i], kMaxCandidates);
      region_side_[i] = kUnknown;
      entry_[i] = kNoEntry;
    }
  }

  BspTree::NodeId region_entry(std::uint32_t i) {
    if (entry_[i] == kNoEntry) entry_[i] = parts_[i].part->bsp().entry(region_);
    return entry_[i];
  }

  // kIn or kOut for a point of the region in a box part i's surface misses. With no triangle
  // near the region, the region is surface-free and answers once for all its leaves.
  std::uint8_t side(std::uint32_t i, Vec3 p) {
    const BspTree& bsp = parts_[i].part->bsp();
    if (many_[i] || !candidates_[i].empty()) return bsp.side(p, region_entry(i)) == Side::Outside ? kOut : kIn;
    if (region_side_[i] == kUnknown) region_side_[i] = bsp.side(p, region_entry(i)) == Side::Outside ? kOut : kIn;
    return region_side_[i];
  }

  // Sample k (unclaimed) is in the part being asked, of material m: no later part is asked about it.
  void claim(std::size_t k, std::int32_t m, std::vector<std::int32_t>& truth) {
    truth[k] = m;
    claimed_[k] = 1;
    --left_;
  }

  // Sub-lattice [lo, hi) of a leaf part i's surface meets: its samples no earlier part claimed
  // that this part holds get material m.
  void split(std::size_t i, std::int32_t m, std::array<int, 3> lo, std::array<int, 3> hi,
             std::vector<std::int32_t>& truth) {
    const SolidPart& part = *parts_[i].part;
    if (hi[0] - lo[0] <= kBatchEdge && hi[1] - lo[1] <= kBatchEdge && hi[2] - lo[2] <= kBatchEdge) {
      batch_index_.clear();
      for (int c = lo[2]; c < hi[2]; ++c)
        for (int b = lo[1]; b < hi[1]; ++b)
          for (int a = lo[0]; a < hi[0]; ++a) {
            const std::size_t k = index(a, b, c);
            if (!claimed_[k]) batch_index_.push_back(static_cast<std::uint32_t>(k));
          }
      if (batch_index_.empty()) return;
      part.bsp().sides(pts_, batch_index_, cell_entry_, seen_);
      for (std::uint32_t k : batch_index_)
        if (seen_[k] & 1) claim(k, m, truth);  // an in leaf reached: inside or on the boundary
      return;
    }
    const Box3 tight{{coord_[0][lo[0]], coord_[1][lo[1]], coord_[2][lo[2]]},
                     {coord_[0][hi[0] - 1], coord_[1][hi[1] - 1], coord_[2][hi[2] - 1]}};
    if (!(cell_many_ ? part.surface().meets(tight) : part.surface().meets(tight, cell_candidates_))) {
      bool in = false, asked = false;
      for (int c = lo[2]; c < hi[2]; ++c)
        for (int b = lo[1]; b < hi[1]; ++b)
          for (int a = lo[0]; a < hi[0]; ++a) {
            const std::size_t k = index(a, b, c);
            if (claimed_[k]) continue;
            if (!asked) {
              in = part.bsp().side(pts_[index(lo[0], lo[1], lo[2])], cell_entry_) != Side::Outside;
              asked = true;
            }
            if (!in) return;
            claim(k, m, truth);
          }
      return;
    }
    std::array<int, 3> mid;
    for (int d = 0; d < 3; ++d) mid[d] = hi[d] - lo[d] > 1 ? (lo[d] + hi[d]) / 2 : hi[d];
    for (int oc = 0; oc < 8; ++oc) {
      std::array<int, 3> l, h;
      bool empty = false;
      for (int d = 0; d < 3; ++d) {
        const bool upper = (oc >> d) & 1;
        l[d] = upper ? mid[d] : lo[d];
        h[d] = upper ? hi[d] : mid[d];
        empty = empty || l[d] >= h[d];
      }
      if (!empty) split(i, m, l, h, truth);
    }
  }

  const Model& model_;
  int s_;
  std::size_t per_cell_;
  std::vector<Part> parts_;
  std::vector<std::uint8_t> state_;
  static constexpr BspTree::NodeId kNoEntry = 0xFFFFFFFDu;  // below the leaf links, never a node
  static constexpr int kBatchEdge = 4;  // sub-lattices up to this edge go down the tree together

  std::vector<std::uint32_t> near_;    // ids of the parts near the current box
  std::vector<std::uint8_t> claimed_;  // per sample of the current leaf: a part holds it
  std::size_t left_ = 0;               // samples no part has claimed yet
  bool has_region_ = false;
  Box3 region_;
  std::vector<std::uint32_t> region_near_;  // ids of the parts whose boxes meet the region
  // Per part, for the region: its candidate triangles, or (many_) more than kMaxCandidates of
  // them, when the leaves ask the part's AABB tree instead (coarse leaves of a fine surface).
  static constexpr std::size_t kMaxCandidates = 128;
  std::vector<std::vector<SurfaceIndex::Candidate>> candidates_;
  std::vector<std::uint8_t> many_;
  std::vector<std::uint8_t> region_side_;  // per part: kIn/kOut of a surface-free region, or kUnknown
  std::vector<BspTree::NodeId> entry_;     // per part: BspTree::entry(region), or kNoEntry
  std::vector<SurfaceIndex::Candidate> cell_candidates_;  // the part being split: near the leaf (s > 4)
  bool cell_many_ = false;  // ...or too many of them: the tree answers
  BspTree::NodeId cell_entry_ = 0;
  std::vector<Vec3> pts_;
  std::vector<std::uint32_t> batch_index_;  // the unclaimed samples of a sub-lattice
  std::vector<std::uint8_t> seen_;          // per sample: BspTree::sides' leaf bits
  std::array<std::array<double, 16>, 3> coord_{};
};

// One leaf's samples and lookahead: the estimate's per-leaf step, shared with LeafSampler.
void sample_one(Sampler& sampler, const Box3& box, const Box3& region, std::int32_t material,
                std::vector<std::int32_t>& truth, LeafSamples& out) {
  out.cut = false;
  out.disagree = out.after_refine = 0;
  out.other = material;
  out.wrong.clear();
  out.refine_delta.clear();
  if (!sampler.classify(box, region, truth)) return;
  out.cut = true;
  out.disagree = tally_wrong(truth, material, out.wrong, out.other);
  if (out.disagree) out.after_refine = sampler.lookahead(truth, material, out.refine_delta);
}

}  // namespace

struct LeafSampler::Impl {
  Sampler sampler;
  std::vector<std::int32_t> truth;
};

LeafSampler::LeafSampler(const Model& model, int s) {
  if (s < 1 || s > 16) throw ModelError("misassigned-volume samples per axis must be in 1..16");
  impl_ = std::make_unique<Impl>(Impl{Sampler(model, s), {}});
}
LeafSampler::~LeafSampler() = default;

void LeafSampler::sample(const Box3& box, std::int32_t material, LeafSamples& out) {
  sample_one(impl_->sampler, box, box, material, impl_->truth, out);
}

AccuracyEstimate estimate_misassigned(const Forest& f, const std::vector<std::int32_t>& mat, const Model& model,
                                      int s, unsigned threads, const AccuracyEstimate* previous,
                                      const std::vector<Provenance>* from) {
  if (s < 1 || s > 16) throw ModelError("misassigned-volume samples per axis must be in 1..16");
  AccuracyEstimate est;
  est.samples_per_axis = s;
  const std::size_t n_leaves = f.size();
  est.cut.assign(n_leaves, 0);
  est.disagree.assign(n_leaves, 0);
  est.after_refine.assign(n_leaves, 0);
  est.other.assign(mat.begin(), mat.end());
  const std::size_t per_cell = static_cast<std::size_t>(s) * s * s;

  const bool reuse = previous && from && previous->samples_per_axis == s && from->size() == n_leaves;
  // The tallies: counts per leaf first (in the lists' begin arrays, shifted by one), items per
  // block of consecutive leaves, then laid out in leaf order: the lists are the same whatever the
  // block size (which follows the thread count).
  using Wrong = std::pair<std::int32_t, std::uint16_t>;
  using Delta = std::pair<std::int32_t, std::int32_t>;
  est.wrong.begin.assign(n_leaves + 1, 0);
  est.refine_delta.begin.assign(n_leaves + 1, 0);
  const unsigned workers = std::max(1u, threads);
  const std::size_t block = std::max<std::size_t>(64, n_leaves / (16 * static_cast<std::size_t>(workers)));
  const std::size_t n_blocks = (n_leaves + block - 1) / block;
  std::vector<std::vector<Wrong>> block_wrong(n_blocks);
  std::vector<std::vector<Delta>> block_delta(n_blocks);
  std::vector<std::uint8_t> reused(n_leaves, 0);
  parallel_tasks(n_blocks, workers, [&](std::size_t k) {
    const std::size_t b = k * block, e = std::min(n_leaves, b + block);
    Sampler sampler(model, s);
    std::vector<std::int32_t> truth(per_cell);
    LeafSamples leaf;
    std::vector<Wrong>& wrong = block_wrong[k];
    std::vector<Delta>& delta = block_delta[k];
    auto keep = [&](std::size_t n, std::span<const Wrong> w, std::span<const Delta> d) {
      wrong.insert(wrong.end(), w.begin(), w.end());
      delta.insert(delta.end(), d.begin(), d.end());
      est.wrong.begin[n + 1] = static_cast<std::uint32_t>(w.size());
      est.refine_delta.begin[n + 1] = static_cast<std::uint32_t>(d.size());
    };
    for (std::size_t n = b; n < e; ++n) {
      if (reuse) {
        const Provenance& p = (*from)[n];
        if (p.kind == Origin::Same) {
          const std::size_t o = p.old;
          est.cut[n] = previous->cut[o];
          est.disagree[n] = previous->disagree[o];
          est.after_refine[n] = previous->after_refine[o];
          est.other[n] = previous->other[o];
          keep(n, previous->wrong[o], previous->refine_delta[o]);
          reused[n] = 1;
          continue;
        }
        if (known_uncut(p, previous->cut)) continue;
      }
      sample_one(sampler, f.cell_box(n), f.parent_box(n), mat[n], truth, leaf);
      if (!leaf.cut) continue;
      est.cut[n] = 1;
      est.disagree[n] = leaf.disagree;
      est.other[n] = leaf.other;
      est.after_refine[n] = leaf.after_refine;
      keep(n, leaf.wrong, leaf.refine_delta);
    }
  });
  auto lay_out = [&](auto& lists, auto& blocks) {
    std::size_t total = 0;
    for (const auto& items : blocks) total += items.size();
    if (total > 0xFFFFFFFFu) throw ModelError("misassigned-volume estimate: more than 2^32 sample tallies");
    for (std::size_t n = 0; n < n_leaves; ++n) lists.begin[n + 1] += lists.begin[n];
    lists.items.resize(total);
    parallel_tasks(n_blocks, workers, [&](std::size_t k) {
      std::copy(blocks[k].begin(), blocks[k].end(), lists.items.begin() + lists.begin[k * block]);
      blocks[k] = {};
    });
  };
  lay_out(est.wrong, block_wrong);
  lay_out(est.refine_delta, block_delta);
  const auto& wrong = est.wrong;

  // Exact integer sums: a sample of a level-l leaf weighs edge(l)^3 units of (h_L / s)^3.
  std::map<int, unsigned __int128> in_units, out_units;
  unsigned __int128 total_units = 0;
  unsigned __int128* in_last = nullptr;  // consecutive leaves mostly share a material
  std::int32_t last_material = 0;
  for (std::size_t n = 0; n < n_leaves; ++n) {
    est.cut_cells += est.cut[n];
    est.reused += reused[n];
    if (wrong[n].empty()) continue;
    unsigned __int128 e = f.edge(f.level(n));
    unsigned __int128 w = e * e * e;
    if (!in_last || mat[n] != last_material) {
      in_last = &in_units[mat[n]];
      last_material = mat[n];
    }
    for (const auto& [t, c] : wrong[n]) {
      *in_last += w * c;
      out_units[t] += w * c;
      total_units += w * c;
    }
  }
  est.samples = est.cut_cells * per_cell;  // taken now or in an earlier cycle
  Vec3 h = f.lattice_spacing();
  const double unit = h.x * h.y * h.z / static_cast<double>(per_cell);
  auto volume = [&](unsigned __int128 u) { return static_cast<double>(static_cast<long double>(u) * unit); };
  for (const auto& [m, u] : in_units) est.per_material[m].wrongly_in = volume(u);
  for (const auto& [m, u] : out_units) est.per_material[m].wrongly_out = volume(u);
  est.misassigned = volume(total_units);
  return est;
}

}  // namespace hulk
