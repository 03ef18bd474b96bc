// for_box_pairs (the grid behind the self-intersection and overlap checks) against all pairs
// tested one by one: every meeting pair exactly once, none that does not meet, with and without
// groups, on one and two threads.
#include <catch2/catch.hpp>

#include <mutex>
#include <random>
#include <set>
#include <utility>

#include "../src/check/check_internal.hpp"

using namespace hulk;

namespace {

bool closed_meet(const Box3& a, const Box3& b) {
  for (int d = 0; d < 3; ++d)
    if (a.lo[d] > b.hi[d] || b.lo[d] > a.hi[d]) return false;
  return true;
}

using Pairs = std::multiset<std::pair<std::uint32_t, std::uint32_t>>;

Pairs brute(const std::vector<Box3>& boxes, const std::vector<std::uint8_t>& group) {
  Pairs out;
  for (std::uint32_t i = 0; i < boxes.size(); ++i)
    for (std::uint32_t j = i + 1; j < boxes.size(); ++j)
      if ((group.empty() || group[i] != group[j]) && closed_meet(boxes[i], boxes[j])) out.insert({i, j});
  return out;
}

Pairs grid(const std::vector<Box3>& boxes, const std::vector<std::uint8_t>& group, unsigned threads) {
  Pairs out;
  std::mutex m;
  detail::for_box_pairs(boxes, group, threads, [&](unsigned, std::uint32_t i, std::uint32_t j) {
    std::lock_guard<std::mutex> lock(m);
    out.insert({i, j});
  });
  return out;
}

Box3 box(Vec3 lo, Vec3 hi) {
  Box3 b;
  b.add(lo);
  b.add(hi);
  return b;
}

// Boxes on a coarse lattice so that many touch exactly (shared faces, edges and corners, which
// closed boxes count as meeting), some flat or a single point, and a few large ones across many
// cells.
std::vector<Box3> lattice_boxes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> at(0, 40), len(0, 3), big(5, 30);
  std::vector<Box3> out;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 lo{0.25 * at(rng), 0.25 * at(rng), 0.25 * at(rng)};
    const bool large = i % 97 == 0;
    Vec3 hi{lo.x + 0.25 * (large ? big(rng) : len(rng)), lo.y + 0.25 * (large ? big(rng) : len(rng)),
            lo.z + 0.25 * (large ? big(rng) : len(rng))};
    out.push_back(box(lo, hi));
  }
  return out;
}

}  // namespace

TEST_CASE("for_box_pairs reports every meeting pair once, and only those", "[check][boxes]") {
  for (unsigned seed : {1u, 2u, 3u}) {
    // Above 20,000 boxes the cells are split over the threads.
    for (std::size_t n : {std::size_t(300), std::size_t(2500), std::size_t(21000)}) {
      const std::vector<Box3> boxes = lattice_boxes(n, seed);
      if (n > 5000) {
        // Brute force is too slow at this size: compare one thread with two, and check that
        // every pair reported meets.
        const Pairs one = grid(boxes, {}, 1);
        CHECK(grid(boxes, {}, 2) == one);
        for (auto [i, j] : one) REQUIRE(closed_meet(boxes[i], boxes[j]));
        std::set<std::pair<std::uint32_t, std::uint32_t>> distinct(one.begin(), one.end());
        CHECK(distinct.size() == one.size());
        continue;
      }
      const Pairs want = brute(boxes, {});
      REQUIRE(!want.empty());
      CHECK(grid(boxes, {}, 1) == want);
      CHECK(grid(boxes, {}, 2) == want);
      // Two groups sorted by index (the overlap check's shape: only cross pairs are visited),
      // and three unsorted groups (the general path).
      std::vector<std::uint8_t> two(n), three(n);
      for (std::size_t i = 0; i < n; ++i) {
        two[i] = i < n / 3 ? 0 : 1;
        three[i] = static_cast<std::uint8_t>((i * 7) % 3);
      }
      CHECK(grid(boxes, two, 1) == brute(boxes, two));
      CHECK(grid(boxes, three, 2) == brute(boxes, three));
    }
  }
}

TEST_CASE("for_box_pairs with equal and far-apart boxes", "[check][boxes]") {
  // All boxes equal: every pair meets.
  std::vector<Box3> same(50, box({1, 1, 1}, {2, 2, 2}));
  CHECK(grid(same, {}, 1).size() == 50 * 49 / 2);
  // Points: only the coincident ones meet; a box far away stretches the grid.
  std::vector<Box3> pts = {box({0, 0, 0}, {0, 0, 0}), box({0, 0, 0}, {0, 0, 0}), box({1, 0, 0}, {1, 0, 0}),
                           box({1e6, 1e6, 1e6}, {1e6 + 1, 1e6 + 1, 1e6 + 1}), box({1e6 + 1, 0, 0}, {1e6 + 1, 0, 0})};
  CHECK(grid(pts, {}, 1) == brute(pts, {}));
  CHECK(grid(pts, {}, 1).size() == 1);
}
