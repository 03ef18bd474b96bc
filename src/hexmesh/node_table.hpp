// Lattice point -> node index table shared by the hex mesh and its conforming conversion.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hulk/common/huge_pages.hpp"

namespace hulk::detail {

// Open-addressing map from lattice point to node index. Numbering is by first insertion, so
// the hash function never influences the output.
class NodeTable {
 public:
  explicit NodeTable(std::size_t expected) {
    std::size_t cap = 1024;
    while (cap < 2 * expected) cap <<= 1;
    allocate(cap);
    mask_ = cap - 1;
  }
  // Index of the node at (x,y,z); `fresh` says whether it was just created with index `next`.
  std::uint32_t get(std::uint32_t x, std::uint32_t y, std::uint32_t z, std::uint32_t next,
                    bool& fresh) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    std::size_t h = hash(x, y, z) & mask_;
    while (true) {
      Slot& s = slots_[h];
      if (s.value == kEmpty) {
        s = {x, y, z, next};
        ++size_;
        fresh = true;
        return next;
      }
      if (s.x == x && s.y == y && s.z == z) {
        fresh = false;
        return s.value;
      }
      h = (h + 1) & mask_;
    }
  }

  // Index of the node at (x,y,z), or kNone when there is none.
  std::uint32_t find(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    std::size_t h = hash(x, y, z) & mask_;
    while (true) {
      const Slot& s = slots_[h];
      if (s.value == kEmpty) return kNone;
      if (s.x == x && s.y == y && s.z == z) return s.value;
      h = (h + 1) & mask_;
    }
  }
  static constexpr std::uint32_t kNone = 0xffffffffu;

  void prefetch(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    __builtin_prefetch(&slots_[hash(x, y, z) & mask_]);
  }

 private:
  static constexpr std::uint32_t kEmpty = 0xffffffffu;
  struct Slot {
    std::uint32_t x = 0, y = 0, z = 0, value = kEmpty;
  };
  static std::size_t hash(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    std::uint64_t k = x * 0x9E3779B97F4A7C15ull ^ (y + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full ^
                      (z + 0x165667B19E3779F9ull) * 0x85EBCA77C2B2AE63ull;
    k ^= k >> 31;
    k *= 0xD6E8FEB86659FD93ull;
    return std::size_t(k ^ (k >> 32));
  }
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_ = {};
    allocate(old.size() * 2);
    mask_ = slots_.size() - 1;
    for (const Slot& s : old) {
      if (s.value == kEmpty) continue;
      std::size_t h = hash(s.x, s.y, s.z) & mask_;
      while (slots_[h].value != kEmpty) h = (h + 1) & mask_;
      slots_[h] = s;
    }
  }
  void allocate(std::size_t cap) {
    reserve_huge(slots_, cap);  // look-ups land anywhere in the table
    slots_.assign(cap, Slot{});
  }
  std::vector<Slot> slots_;
  std::size_t mask_ = 0, size_ = 0;
};


}  // namespace hulk::detail
