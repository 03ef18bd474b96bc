// Exact welding by an open-addressing hash on the coordinates' bit patterns: the STL reader's
// hot loop and every other exact weld of the library.
#pragma once
#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

#include "hulk/common/geometry.hpp"

namespace hulk::detail {

// Open-addressing hash on the exact bit patterns of the coordinates (-0.0 folded into +0.0).
// A slot holds the point index and 32 bits of its hash, so most probes never touch the points.
class Welder {
 public:
  // `expected`: how many points the welded set will hold, when known, so that the table is
  // sized once instead of doubled and rehashed as it fills.
  explicit Welder(std::vector<Vec3>& points, std::size_t expected = 0) : points_(points) {
    reserve(std::max(points.size(), expected) + 1024);
  }
  void reserve(std::size_t n) {
    std::size_t cap = 1;
    while (cap < n * 2) cap <<= 1;
    if (cap <= slots_.size()) return;
    slots_.assign(cap, kEmpty);
    mask_ = cap - 1;
    for (std::uint32_t i = 0; i < points_.size(); ++i) {
      std::uint64_t h = hash(points_[i]);
      std::size_t at = h & mask_;
      while (slots_[at] != kEmpty) at = (at + 1) & mask_;
      slots_[at] = slot(i, h);
    }
  }
  static Vec3 canonical(Vec3 p) {
    for (int i = 0; i < 3; ++i)
      if (p[i] == 0.0) p[i] = 0.0;
    return p;
  }
  // Hashes a canonical point and prefetches its home slot.
  std::uint64_t prefetch(Vec3 p) const {
    std::uint64_t h = hash(p);
    __builtin_prefetch(slots_.data() + (h & mask_));
    return h;
  }
  std::uint32_t index_of(Vec3 p) {
    p = canonical(p);
    return index_of(p, hash(p));
  }
  // p canonical, h = hash(p).
  std::uint32_t index_of(Vec3 p, std::uint64_t h) {
    if ((points_.size() + 1) * 2 > slots_.size()) {
      reserve(points_.size() * 2 + 1024);
    }
    // Neighbouring triangles share corners: a small cache of recent points avoids most misses
    // in the big table.
    Recent& r = recent_[(h >> 20) & (kRecent - 1)];
    if (r.hash == h && points_[r.id] == p) return r.id;
    auto tag = static_cast<std::uint32_t>(h >> 32);
    std::size_t at = h & mask_;
    while (true) {
      std::uint64_t s = slots_[at];
      if (s == kEmpty) {
        auto id = static_cast<std::uint32_t>(points_.size());
        points_.push_back(p);
        slots_[at] = slot(id, h);
        r = {h, id};
        return id;
      }
      auto id = static_cast<std::uint32_t>(s);
      if (static_cast<std::uint32_t>(s >> 32) == tag && points_[id] == p) {
        r = {h, id};
        return id;
      }
      at = (at + 1) & mask_;
    }
  }

 private:
  static constexpr std::uint64_t kEmpty = ~0ull;
  static std::uint64_t slot(std::uint32_t id, std::uint64_t h) { return (h & 0xffffffff00000000ull) | id; }
  static std::uint64_t hash(Vec3 p) {
    std::uint64_t h = std::bit_cast<std::uint64_t>(p.x) * 0x9e3779b97f4a7c15ull;
    h ^= std::bit_cast<std::uint64_t>(p.y) * 0xc2b2ae3d27d4eb4full + (h >> 29);
    h ^= std::bit_cast<std::uint64_t>(p.z) * 0x165667b19e3779f9ull + (h >> 31);
    h ^= h >> 32;
    h *= 0xd6e8feb86659fd93ull;
    return h ^ (h >> 29);
  }
  struct Recent {
    std::uint64_t hash = 0;
    std::uint32_t id = 0;
  };
  static constexpr std::size_t kRecent = 4096;
  std::vector<Vec3>& points_;
  std::vector<Recent> recent_ = std::vector<Recent>(kRecent, Recent{~0ull, 0});
  std::vector<std::uint64_t> slots_;
  std::size_t mask_ = 0;
};

}  // namespace hulk::detail
