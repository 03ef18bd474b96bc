// The deterministic sample of the report's distance figures, shared by the serial mesher and
// the p4est backend so both pick the same cells and state the same estimate. Cells whose distance
// is known (unchanged since the last cycle) are one stratum, exact; the others are searched all
// when they are at most the sample size, otherwise those whose hash of (anchor, level, cycle) is
// below a threshold: a Bernoulli sample of rate sample/cells that does not depend on threads,
// ranks or traversal order, and fresh every cycle (the cycle is hashed) so it is independent of
// which cells the previous cycles happened to know.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "hulk/forest/forest.hpp"
#include "hulk/mesh/mesher.hpp"

namespace hulk::mesh_detail {

inline std::uint64_t mix64(std::uint64_t z) {  // splitmix64's finaliser
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

inline std::uint64_t cell_hash(const Octant& o, int cycle) {
  std::uint64_t h = mix64(0x9e3779b97f4a7c15ull ^ (std::uint64_t(o.level) << 32) ^ std::uint64_t(std::uint32_t(cycle)));
  h = mix64(h ^ o.x);
  h = mix64(h ^ o.y);
  return mix64(h ^ o.z);
}

// Hash threshold for `sample` of `candidates` cells; UINT64_MAX + all = every cell (exact).
struct SampleRule {
  bool all = true;
  std::uint64_t threshold = 0;
  bool takes(const Octant& o, int cycle) const { return all || cell_hash(o, cycle) < threshold; }
};

// One cell in kSampleFraction of the candidates is sampled when that is more than `sample`: the
// search then costs a bounded share of a cycle whose other phases grow with the cells, and the
// interval narrows on big meshes.
inline constexpr std::size_t kSampleFraction = 64;

// Expected sample size for `candidates` cells to search; == candidates: all of them (exact).
inline std::size_t sample_size(std::size_t candidates, std::size_t sample) {
  if (sample == 0 || candidates <= sample) return candidates;
  return std::min(candidates, std::max(sample, candidates / kSampleFraction));
}

// sample == 0: exact (every candidate searched).
inline SampleRule sample_rule(std::size_t candidates, std::size_t sample) {
  SampleRule r;
  const std::size_t n = sample_size(candidates, sample);
  if (n == candidates) return r;
  r.all = false;
  r.threshold = static_cast<std::uint64_t>((static_cast<unsigned __int128>(n) << 64) / candidates);
  return r;
}

// Sums over the interface cells (reduced over ranks by the p4est backend).
struct DistanceSums {
  std::uint64_t cells = 0;       // interface cells
  std::uint64_t kept = 0;        // known exactly from the previous cycle
  std::uint64_t searched = 0;    // searched this cycle (the sample, or all the others)
  double kept_sum = 0, searched_sum = 0, searched_sq = 0, max = 0;
};

struct DistanceEstimate {
  double mean = 0, max = 0;
  bool exact = true;
  double ci95 = 0;  // half-width of the 95% confidence interval of the mean; 0 when exact
};

// Stratified estimate: the kept cells exactly plus (cells - kept) times the sample's mean, with
// the normal 95% half-width of that term (finite-population corrected).
inline DistanceEstimate estimate(const DistanceSums& s, bool sampled) {
  DistanceEstimate e;
  e.max = s.max;
  if (s.cells == 0) return e;
  const double N = double(s.cells), Nb = double(s.cells - s.kept), n = double(s.searched);
  if (!sampled) {
    e.mean = (s.kept_sum + s.searched_sum) / N;
    return e;
  }
  e.exact = false;
  if (s.searched < 2) {  // too few cells fell in the sample to state a spread
    e.mean = (s.kept_sum + Nb * (s.searched ? s.searched_sum : 0.0)) / N;
    e.ci95 = std::numeric_limits<double>::infinity();
    return e;
  }
  const double m = s.searched_sum / n;
  e.mean = (s.kept_sum + Nb * m) / N;
  const double var = n > 1 ? std::max(0.0, (s.searched_sq - n * m * m) / (n - 1)) : 0;
  e.ci95 = 1.96 * (Nb / N) * std::sqrt(var / n * std::max(0.0, 1 - n / Nb));
  return e;
}

// The cycle's distance figures into its report (serial and MPI alike).
inline void store_distances(CycleReport& rep, const DistanceEstimate& e, std::uint64_t kept, std::uint64_t searched) {
  rep.mean_interface_distance = e.mean;
  rep.max_interface_distance = e.max;
  rep.distance_exact = e.exact;
  rep.distance_ci95 = e.ci95;
  rep.distances_kept = kept;
  rep.distances_searched = searched;
}

}  // namespace hulk::mesh_detail
