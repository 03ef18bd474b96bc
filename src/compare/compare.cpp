// Matching two cell sets: Morton-interval merge on a dyadic lattice (full covering analysis),
// else sorted exact keys (equal cells only).
#include <bit>
#include <chrono>

#include "compare_internal.hpp"
#include "hulk/compare/compare.hpp"

namespace hulk {

using namespace detail;

namespace {

struct MCell {
  u128 key = 0;  // Morton code of the low corner; the cell is [key, key + edge^3) on the curve
  std::uint32_t edge = 0;
  std::int32_t material = 0;
  std::uint32_t index = 0;
};

u128 cube(std::uint32_t e) { return u128(e) * e * e; }

class Diffs {
 public:
  Diffs(CompareResult& r, const CellBoxes& a, const CellBoxes& b, std::size_t max_examples)
      : r_(r), a_(a), b_(b), max_(max_examples) {}
  void example(const char* kind, const Box3& box, std::int32_t ma, std::int32_t mb, std::uint64_t ea,
               std::uint64_t eb) {
    r_.difference_box.add(box);
    // Capped per kind, so a flood of size differences does not hide a material change.
    if (per_kind_[kind]++ >= max_) return;
    Difference d;
    d.kind = kind;
    d.box = box;
    d.a_material = ma, d.b_material = mb, d.a_edge = ea, d.b_edge = eb;
    r_.examples.push_back(d);
  }
  const Box3& abox(std::uint32_t i) const { return a_.box[i]; }
  Box3& difference_box() { return r_.difference_box; }
  const Box3& bbox(std::uint32_t i) const { return b_.box[i]; }

 private:
  CompareResult& r_;
  const CellBoxes& a_;
  const CellBoxes& b_;
  std::size_t max_;
  std::map<std::string, std::size_t> per_kind_;
};

// Morton cells of a dyadic lattice set; false when some cell is not an aligned power-of-two cube.
bool morton_cells(const std::vector<LatticeCell>& in, std::vector<MCell>& out) {
  out.resize(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    const LatticeCell& c = in[i];
    const std::uint32_t s = c.sx;
    if (s != c.sy || s != c.sz || !std::has_single_bit(s) || (c.x | c.y | c.z) & (s - 1)) return false;
    out[i] = {morton(c.x, c.y, c.z), s, c.material, c.index};
  }
  return true;
}

// Cells of one mesh must be disjoint intervals once sorted.
bool disjoint(const std::vector<MCell>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i - 1].key + cube(v[i - 1].edge) > v[i].key) return false;
  return true;
}

void merge_morton(const std::vector<MCell>& A, const std::vector<MCell>& B, double unit,
                  CompareResult& r, Diffs& d) {
  u128 changed = 0, size_vol = 0, a_not = 0, b_not = 0;
  u128 a_ref = 0, a_coa = 0, a_unc = 0, b_ref = 0, b_coa = 0, b_unc = 0;
  std::map<std::pair<std::int32_t, std::int32_t>, u128> pairs;
  std::size_t i = 0, j = 0;
  u128 cov_a = 0, cov_b = 0;  // part of the current coarse cell covered by finer cells so far
  auto finish_a = [&](const MCell& c) {
    const u128 v = cube(c.edge);
    if (cov_a == 0) {
      ++r.a_uncovered.cells, a_unc += v, a_not += v;
      d.example("only_a", d.abox(c.index), c.material, 0, c.edge, 0);
    } else {
      ++r.a_refined_in_b.cells, a_ref += v, a_not += v - cov_a;
      if (cov_a < v) d.difference_box().add(d.abox(c.index));
    }
    cov_a = 0;
  };
  auto finish_b = [&](const MCell& c) {
    const u128 v = cube(c.edge);
    if (cov_b == 0) {
      ++r.b_uncovered.cells, b_unc += v, b_not += v;
      d.example("only_b", d.bbox(c.index), 0, c.material, 0, c.edge);
    } else {
      ++r.b_refined_in_a.cells, b_ref += v, b_not += v - cov_b;
      if (cov_b < v) d.difference_box().add(d.bbox(c.index));
    }
    cov_b = 0;
  };
  auto level_diff = [&](std::uint32_t coarse, std::uint32_t fine) {
    r.max_level_difference = std::max(r.max_level_difference, std::countr_zero(coarse) - std::countr_zero(fine));
  };
  while (i < A.size() && j < B.size()) {
    const MCell& a = A[i];
    const MCell& b = B[j];
    const u128 a1 = a.key + cube(a.edge), b1 = b.key + cube(b.edge);
    if (a1 <= b.key) {
      finish_a(a), ++i;
    } else if (b1 <= a.key) {
      finish_b(b), ++j;
    } else if (a.key == b.key && a.edge == b.edge) {
      ++r.matched;
      if (a.material != b.material) {
        ++r.material_changed.cells;
        changed += cube(a.edge);
        pairs[{a.material, b.material}] += cube(a.edge);
        d.example("material", d.abox(a.index), a.material, b.material, a.edge, b.edge);
      }
      ++i, ++j;
    } else {
      // Dyadic intervals that overlap are nested: the finer cell lies inside the coarser.
      const bool a_coarse = a.edge > b.edge;
      const MCell& coarse = a_coarse ? a : b;
      const MCell& fine = a_coarse ? b : a;
      auto box_of = [&](bool in_a, const MCell& c) { return in_a ? d.abox(c.index) : d.bbox(c.index); };
      u128& cov = a_coarse ? cov_a : cov_b;
      const u128 v = cube(fine.edge);
      if (cov == 0) d.example("size", box_of(a_coarse, coarse), a.material, b.material, a.edge, b.edge);
      cov += v;
      size_vol += v;
      const Box3 fine_box = box_of(!a_coarse, fine);
      r.size_box.add(fine_box);
      level_diff(coarse.edge, fine.edge);
      ++(a_coarse ? r.b_coarsened_in_a : r.a_coarsened_in_b).cells;
      (a_coarse ? b_coa : a_coa) += v;
      if (a.material != b.material) {
        pairs[{a.material, b.material}] += v;
        d.example("material", fine_box, a.material, b.material, a.edge, b.edge);
      }
      ++(a_coarse ? j : i);
    }
  }
  for (; i < A.size(); ++i) finish_a(A[i]);
  for (; j < B.size(); ++j) finish_b(B[j]);
  auto vol = [&](u128 v) { return static_cast<double>(v) * unit; };
  r.material_changed.volume = vol(changed);
  r.size_volume = vol(size_vol);
  r.a_volume_not_in_b = vol(a_not), r.b_volume_not_in_a = vol(b_not);
  r.a_refined_in_b.volume = vol(a_ref), r.a_coarsened_in_b.volume = vol(a_coa), r.a_uncovered.volume = vol(a_unc);
  r.b_refined_in_a.volume = vol(b_ref), r.b_coarsened_in_a.volume = vol(b_coa), r.b_uncovered.volume = vol(b_unc);
  r.only_a.cells = r.a_refined_in_b.cells + r.a_coarsened_in_b.cells + r.a_uncovered.cells;
  r.only_a.volume = vol(a_ref + a_coa + a_unc);
  r.only_b.cells = r.b_refined_in_a.cells + r.b_coarsened_in_a.cells + r.b_uncovered.cells;
  r.only_b.volume = vol(b_ref + b_coa + b_unc);
  for (auto& [k, v] : pairs) r.material_pairs[k] = vol(v);
  r.difference_box.add(r.size_box);
}

// Totally ordered bits of a double (-0 folded onto +0).
std::uint64_t ordered(double x) {
  const std::uint64_t u = std::bit_cast<std::uint64_t>(x + 0.0);
  return (u >> 63) ? ~u : u | (std::uint64_t(1) << 63);
}

struct GCell {
  std::array<std::uint64_t, 6> k;
  std::int32_t material;
  std::uint32_t index;
};

std::vector<GCell> exact_cells(const CellBoxes& s, const std::vector<LatticeCell>* lat) {
  std::vector<GCell> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    GCell& g = out[i];
    if (lat) {
      const LatticeCell& c = (*lat)[i];
      g.k = {c.x, c.y, c.z, c.sx, c.sy, c.sz};
    } else {
      const Box3& b = s.box[i];
      g.k = {ordered(b.lo.x), ordered(b.lo.y), ordered(b.lo.z), ordered(b.hi.x), ordered(b.hi.y), ordered(b.hi.z)};
    }
    g.material = s.material[i];
    g.index = static_cast<std::uint32_t>(i);
  }
  return out;
}

void merge_exact(std::vector<GCell>& A, std::vector<GCell>& B, const CellBoxes& a, const CellBoxes& b,
                 unsigned threads, CompareResult& r, Diffs& d) {
  auto less = [](const GCell& x, const GCell& y) { return x.k < y.k; };
  parallel_sort(A, threads, less);
  parallel_sort(B, threads, less);
  std::size_t i = 0, j = 0;
  while (i < A.size() || j < B.size()) {
    if (j == B.size() || (i < A.size() && A[i].k < B[j].k)) {
      const Box3& bx = a.box[A[i].index];
      ++r.only_a.cells, r.only_a.volume += bx.volume();
      d.example("only_a", bx, A[i].material, 0, 0, 0);
      ++i;
    } else if (i == A.size() || B[j].k < A[i].k) {
      const Box3& bx = b.box[B[j].index];
      ++r.only_b.cells, r.only_b.volume += bx.volume();
      d.example("only_b", bx, 0, B[j].material, 0, 0);
      ++j;
    } else {
      ++r.matched;
      if (A[i].material != B[j].material) {
        const Box3& bx = a.box[A[i].index];
        ++r.material_changed.cells, r.material_changed.volume += bx.volume();
        r.material_pairs[{A[i].material, B[j].material}] += bx.volume();
        d.example("material", bx, A[i].material, B[j].material, 0, 0);
      }
      ++i, ++j;
    }
  }
}

}  // namespace

CompareResult compare_cells(const CellBoxes& a, const CellBoxes& b, const CompareOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  CompareResult r;
  r.cells_a = a.size(), r.cells_b = b.size();
  r.tolerance = opts.tolerance;
  Diffs d(r, a, b, opts.examples);
  const unsigned threads = std::max(1u, opts.threads);
  if (!opts.exact) r.lattice = find_lattice({&a, &b}, opts.tolerance);
  bool done = false;
  if (r.lattice.ok) {
    r.mode = r.lattice.max_deviation <= 1e-6 ? "lattice" : "lattice-tolerant";
    std::vector<LatticeCell> la = lattice_cells(a, r.lattice, threads);
    std::vector<LatticeCell> lb = lattice_cells(b, r.lattice, threads);
    std::vector<MCell> ma, mb;
    if (morton_cells(la, ma) && morton_cells(lb, mb)) {
      auto less = [](const MCell& x, const MCell& y) { return x.key < y.key; };
      parallel_sort(ma, threads, less);
      parallel_sort(mb, threads, less);
      if (disjoint(ma) && disjoint(mb)) {
        const Vec3 h = r.lattice.spacing();
        merge_morton(ma, mb, h.x * h.y * h.z, r, d);
        r.coverage = "full";
        done = true;
      } else {
        r.note = "a mesh has overlapping cells; only equal cells are matched";
      }
    } else {
      r.note = "cells are not power-of-two cubes on the lattice; only equal cells are matched";
    }
    if (!done) {
      ma.clear(), ma.shrink_to_fit(), mb.clear(), mb.shrink_to_fit();
      std::vector<GCell> ga = exact_cells(a, &la), gb = exact_cells(b, &lb);
      merge_exact(ga, gb, a, b, threads, r, d);
      r.coverage = "identical-cells-only";
      done = true;
    }
  } else {
    r.mode = "exact";
    r.note = opts.exact ? "exact corner matching requested" : "no common lattice: " + r.lattice.why_not;
    std::vector<GCell> ga = exact_cells(a, nullptr), gb = exact_cells(b, nullptr);
    merge_exact(ga, gb, a, b, threads, r, d);
    r.coverage = "identical-cells-only";
  }
  for (auto& [k, v] : r.material_pairs) r.material_volume += v;
  r.identical = r.matched == a.size() && r.matched == b.size() && r.material_changed.cells == 0;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace hulk
