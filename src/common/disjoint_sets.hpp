// Union-find over indices 0..n-1 with path halving. The smaller index stays the root, so the
// first element in input order represents its set (deterministic labels).
#pragma once
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace hulk {

struct DisjointSets {
  std::vector<std::uint32_t> p;
  explicit DisjointSets(std::size_t n) : p(n) { std::iota(p.begin(), p.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) p[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace hulk
