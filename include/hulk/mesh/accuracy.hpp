// The misassigned-volume estimate: in every leaf whose closed box meets a surface (exact box
// test), the materials of a fixed s x s x s sub-lattice of points (sub-cell midpoints) are
// classified exactly and compared with the leaf's material. A leaf whose box meets no surface
// lies on one side of every solid, so its material is exact over the whole box and it adds
// nothing. The estimate is the midpoint rule for the volume where the mesh's material differs
// from the true one: as s grows it converges to that volume, and its error is at most the volume
// of the sub-cells the surfaces cross (O(surface area x cell size / s)).
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "hulk/forest/forest.hpp"
#include "hulk/model/model.hpp"

namespace hulk {

struct MisassignedVolume {
  double wrongly_in = 0;   // volume meshed as this material whose true material is another
  double wrongly_out = 0;  // volume of this material meshed as another
};

// A short list per leaf, in one array: leaf n's items are items[begin[n], begin[n + 1]). The
// estimate's tallies as one vector per leaf were two heap blocks per cut leaf, 48 bytes per leaf
// besides, and a serial free of each block when the estimate went.
template <class T>
struct LeafLists {
  std::vector<std::uint32_t> begin;  // leaves + 1 (empty: no leaves)
  std::vector<T> items;
  std::size_t size() const { return begin.empty() ? 0 : begin.size() - 1; }
  std::span<const T> operator[](std::size_t n) const {
    return {items.data() + begin[n], items.data() + begin[n + 1]};
  }
  bool operator==(const LeafLists&) const = default;
};

struct AccuracyEstimate {
  int samples_per_axis = 0;
  std::map<int, MisassignedVolume> per_material;
  double misassigned = 0;          // total misassigned volume (each wrong sample counted once)
  std::size_t cut_cells = 0;       // leaves whose box meets a surface
  std::size_t samples = 0;         // points classified
  // Per leaf: box meets a surface; sub-samples whose true material differs from the leaf's; the
  // most frequent such true material (the leaf's own when none differs).
  std::vector<std::uint8_t> cut;
  std::vector<std::uint16_t> disagree;
  std::vector<std::int32_t> other;
  // Per leaf: the samples that would still disagree after one refinement if each child took the
  // most frequent true material of the samples it holds (a lookahead for where refining pays).
  std::vector<std::uint16_t> after_refine;
  // ...and each material's volume change then, in samples of the leaf (leaves that disagree).
  LeafLists<std::pair<std::int32_t, std::int32_t>> refine_delta;
  // Per leaf: (true material, samples) for each material its samples found other than its own.
  LeafLists<std::pair<std::int32_t, std::uint16_t>> wrong;
  std::size_t reused = 0;  // leaves whose samples were taken over from the previous cycle
};

// One leaf's samples, exactly as estimate_misassigned takes them (same sampler, same answers):
// whether a surface meets its box; if so the sub-samples whose true material differs, the most
// frequent such material (the leaf's own when none differs; the smaller id on ties), the count
// per true material (in order of first appearance) and, when some differ, the lookahead of one
// refinement (after_refine, refine_delta as in AccuracyEstimate).
struct LeafSamples {
  bool cut = false;
  std::uint16_t disagree = 0;
  std::int32_t other = 0;
  std::uint16_t after_refine = 0;
  std::vector<std::pair<std::int32_t, std::uint16_t>> wrong;
  std::vector<std::pair<std::int32_t, std::int32_t>> refine_delta;
};

// Samples one leaf at a time (the distributed mesher's per-leaf estimate). Not thread-safe: one
// per thread.
class LeafSampler {
 public:
  LeafSampler(const Model& model, int samples_per_axis);
  ~LeafSampler();
  LeafSampler(const LeafSampler&) = delete;
  LeafSampler& operator=(const LeafSampler&) = delete;
  void sample(const Box3& box, std::int32_t material, LeafSamples& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Whether a leaf of an adapted forest lies inside old leaves no surface met (`old_cut`: an
// estimate's `cut` of the forest before the adapt): the old leaf itself, its parent (a child),
// or all 8 of a merged family. Closed boxes inside uncut ones are uncut: such a leaf lies on one
// side of every solid, so it keeps the old material and adds nothing to the estimate.
inline bool known_uncut(const Provenance& p, const std::vector<std::uint8_t>& old_cut) {
  const std::size_t olds = p.kind == Origin::Coarsened ? 8 : 1;
  for (std::size_t k = 0; k < olds; ++k)
    if (old_cut[p.old + k]) return false;
  return true;
}

// samples_per_axis in 1..16. Deterministic: sums are exact integers (sample weights in units of
// the finest lattice cell / s^3), whatever the thread count. With the previous cycle's estimate
// (same s) and the adapt's provenance, leaves that the adapt kept as they were reuse their
// samples (same box, same material, same answers), and known-uncut leaves are not sampled.
AccuracyEstimate estimate_misassigned(const Forest& forest, const std::vector<std::int32_t>& material,
                                      const Model& model, int samples_per_axis, unsigned threads,
                                      const AccuracyEstimate* previous = nullptr,
                                      const std::vector<Provenance>* from = nullptr);

}  // namespace hulk
