// All intersecting pairs of axis-aligned boxes, by a uniform grid (CSR cell lists). Faster than
// CGAL's box_intersection_d on the near-uniform triangle sizes of meshed surfaces, and splits
// into independent cell ranges for threads.
#include <array>
#include <cmath>
#include <algorithm>

#include "check_internal.hpp"
#include "hulk/common/parallel.hpp"

namespace hulk::detail {
namespace {

bool meet(const Box3& a, const Box3& b) {
  return a.lo.x <= b.hi.x && b.lo.x <= a.hi.x && a.lo.y <= b.hi.y && b.lo.y <= a.hi.y &&
         a.lo.z <= b.hi.z && b.lo.z <= a.hi.z;
}

struct Grid {
  Vec3 origin;
  double inv_h = 1;
  std::int64_t dim[3] = {1, 1, 1};
  // Monotone in x (floating-point subtraction, multiplication and floor all are), so two boxes
  // that meet share the cell of the low corner of their intersection.
  std::int64_t cell(double x, int d) const {
    double c = std::floor((x - origin[d]) * inv_h);
    if (!(c >= 0)) return 0;
    return std::min<std::int64_t>(static_cast<std::int64_t>(std::min(c, 4e18)), dim[d] - 1);
  }
  std::size_t index(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return static_cast<std::size_t>((k * dim[1] + j) * dim[0] + i);
  }
};

}  // namespace

void for_box_pairs(const std::vector<Box3>& boxes, const std::vector<std::uint8_t>& group,
                   unsigned threads, const std::function<void(unsigned, std::uint32_t, std::uint32_t)>& f) {
  const std::size_t n = boxes.size();
  if (n < 2) return;
  Box3 all;
  std::vector<double> sizes(n);
  for (std::size_t i = 0; i < n; ++i) {
    all.add(boxes[i]);
    sizes[i] = boxes[i].max_extent();
  }
  std::nth_element(sizes.begin(), sizes.begin() + n / 2, sizes.end());
  double h = sizes[n / 2];
  const double ext = all.max_extent();
  if (!(h > 0)) h = ext > 0 ? ext / std::cbrt(double(n)) : 1.0;

  Grid g;
  g.origin = all.lo;
  std::vector<std::uint64_t> count;
  std::uint64_t inserted = 0;
  for (int attempt = 0;; ++attempt) {
    // Cells: at most ~2n of them, and at most ~8 insertions per box on average.
    for (;;) {
      double cells = 1;
      for (int d = 0; d < 3; ++d) cells *= std::floor(all.extent()[d] / h) + 1;
      if (cells <= 2.0 * double(n) + 8) break;
      h *= 1.25;
    }
    g.inv_h = 1.0 / h;
    for (int d = 0; d < 3; ++d) g.dim[d] = static_cast<std::int64_t>(std::floor(all.extent()[d] / h)) + 1;
    inserted = 0;
    for (const Box3& b : boxes) {
      std::uint64_t c = 1;
      for (int d = 0; d < 3; ++d) c *= static_cast<std::uint64_t>(g.cell(b.hi[d], d) - g.cell(b.lo[d], d) + 1);
      inserted += c;
    }
    if (inserted <= 8 * n || attempt > 40) break;
    h *= 1.5;
  }
  const std::size_t ncells = static_cast<std::size_t>(g.dim[0] * g.dim[1] * g.dim[2]);
  std::vector<std::uint32_t> start(ncells + 1, 0), items(inserted);
  // Each box's lowest cell (each axis has at most 2n + 8 cells: fits 32 bits). cell() is
  // monotone, so the cell of the low corner of two boxes' intersection is the per-axis maximum
  // of their lowest cells: integer comparisons instead of three floors per candidate pair.
  std::vector<std::array<std::uint32_t, 3>> lo_cell(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) lo_cell[i][d] = static_cast<std::uint32_t>(g.cell(boxes[i].lo[d], d));
  auto each_cell = [&](std::size_t b, auto&& fn) {
    const Box3& x = boxes[b];
    for (std::int64_t k = lo_cell[b][2], k1 = g.cell(x.hi.z, 2); k <= k1; ++k)
      for (std::int64_t j = lo_cell[b][1], j1 = g.cell(x.hi.y, 1); j <= j1; ++j)
        for (std::int64_t i = lo_cell[b][0], i1 = g.cell(x.hi.x, 0); i <= i1; ++i) fn(g.index(i, j, k));
  };
  for (std::size_t i = 0; i < n; ++i) each_cell(i, [&](std::size_t c) { ++start[c + 1]; });
  for (std::size_t c = 0; c < ncells; ++c) start[c + 1] += start[c];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      each_cell(i, [&](std::size_t c) { items[fill[c]++] = static_cast<std::uint32_t>(i); });
  }

  // A cell lists its boxes in index order, so with groups sorted by index (as the overlap check
  // gives them) the second group is a suffix of every cell: only the cross pairs are visited.
  const bool two_sorted = !group.empty() && std::is_sorted(group.begin(), group.end()) &&
                          group.front() != group.back() && group.front() + 1 == group.back();
  struct Span {
    double lo, hi;  // the box's x extent
    std::uint32_t box;
  };
  auto run = [&](unsigned t, std::size_t c0, std::size_t c1) {
    std::vector<Span> sweep;
    for (std::size_t c = c0; c < c1; ++c) {
      const auto ci = static_cast<std::uint32_t>(c % static_cast<std::size_t>(g.dim[0]));
      const auto cj = static_cast<std::uint32_t>((c / static_cast<std::size_t>(g.dim[0])) % static_cast<std::size_t>(g.dim[1]));
      const auto ck = static_cast<std::uint32_t>(c / static_cast<std::size_t>(g.dim[0] * g.dim[1]));
      auto visit = [&](std::uint32_t a, std::uint32_t b) {
        // Report each pair once: in the cell of the low corner of the intersection.
        const auto &la = lo_cell[a], &lb = lo_cell[b];
        if (std::max(la[0], lb[0]) != ci || std::max(la[1], lb[1]) != cj || std::max(la[2], lb[2]) != ck) return;
        if (!meet(boxes[a], boxes[b])) return;
        f(t, std::min(a, b), std::max(a, b));
      };
      if (two_sorted) {
        const std::uint32_t split = static_cast<std::uint32_t>(
            std::partition_point(items.begin() + start[c], items.begin() + start[c + 1],
                                 [&](std::uint32_t i) { return group[i] == group.front(); }) -
            items.begin());
        for (std::uint32_t x = start[c]; x < split; ++x)
          for (std::uint32_t y = split; y < start[c + 1]; ++y) visit(items[x], items[y]);
        continue;
      }
      if (group.empty() && start[c + 1] - start[c] > 4) {
        // Sweep along x: only boxes whose x extents overlap are paired (a surface's triangles
        // crowd into the cells it crosses, 20-45 per occupied cell at 1M triangles).
        sweep.clear();
        for (std::uint32_t x = start[c]; x < start[c + 1]; ++x)
          sweep.push_back({boxes[items[x]].lo.x, boxes[items[x]].hi.x, items[x]});
        std::sort(sweep.begin(), sweep.end(), [](const Span& a, const Span& b) { return a.lo < b.lo || (a.lo == b.lo && a.box < b.box); });
        for (std::size_t x = 0; x < sweep.size(); ++x)
          for (std::size_t y = x + 1; y < sweep.size() && sweep[y].lo <= sweep[x].hi; ++y) visit(sweep[x].box, sweep[y].box);
        continue;
      }
      for (std::uint32_t x = start[c]; x < start[c + 1]; ++x)
        for (std::uint32_t y = x + 1; y < start[c + 1]; ++y) {
          const std::uint32_t a = items[x], b = items[y];
          if (!group.empty() && group[a] == group[b]) continue;
          visit(a, b);
        }
    }
  };
  threads = std::max(1u, threads);
  if (threads == 1 || n < 20000) {
    run(0, 0, ncells);
    return;
  }
  // Split cells so that each thread gets about the same sum of squared cell sizes.
  std::vector<double> work(ncells + 1, 0);
  for (std::size_t c = 0; c < ncells; ++c) {
    double k = start[c + 1] - start[c];
    work[c + 1] = work[c] + k * k + 1;
  }
  std::vector<std::size_t> bounds{0};
  for (unsigned t = 0; t < threads; ++t) {
    std::size_t c1 = t + 1 == threads ? ncells
                                      : static_cast<std::size_t>(std::lower_bound(work.begin(), work.end(), work[ncells] * (t + 1) / threads) - work.begin());
    bounds.push_back(std::max(bounds.back(), std::min(c1, ncells)));
  }
  parallel_tasks(threads, threads, [&](std::size_t t) { run(unsigned(t), bounds[t], bounds[t + 1]); });
}

}  // namespace hulk::detail
