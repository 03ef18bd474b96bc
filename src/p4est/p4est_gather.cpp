// Moving results between ranks: exact reductions, the gather of every leaf to rank 0 and the
// serial Forest rebuilt from them there.
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "hulk/common/error.hpp"
#include "p4est_reduce.hpp"

namespace hulk::p4est {

namespace detail {

std::vector<u128> sum_over_ranks(MPI_Comm comm, const std::vector<u128>& v) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  const std::size_t n = v.size();
  std::vector<std::uint64_t> mine(2 * n), all(2 * n * static_cast<std::size_t>(size));
  for (std::size_t i = 0; i < n; ++i) {
    mine[2 * i] = static_cast<std::uint64_t>(v[i]);
    mine[2 * i + 1] = static_cast<std::uint64_t>(v[i] >> 64);
  }
  MPI_Allgather(mine.data(), static_cast<int>(2 * n), MPI_UINT64_T, all.data(), static_cast<int>(2 * n),
                MPI_UINT64_T, comm);
  std::vector<u128> sum(n, 0);
  for (int r = 0; r < size; ++r)
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = 2 * (static_cast<std::size_t>(r) * n + i);
      sum[i] += (u128(all[k + 1]) << 64) | all[k];
    }
  return sum;
}

std::uint64_t sum_over_ranks(MPI_Comm comm, std::uint64_t v) {
  std::uint64_t s = 0;
  MPI_Allreduce(&v, &s, 1, MPI_UINT64_T, MPI_SUM, comm);
  return s;
}

void sum_over_ranks(MPI_Comm comm, std::uint64_t* v, int n) {
  MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_UINT64_T, MPI_SUM, comm);
}

std::vector<int> max_over_ranks(MPI_Comm comm, const std::vector<int>& v) {
  std::vector<int> m(v.size());
  MPI_Allreduce(v.data(), m.data(), static_cast<int>(v.size()), MPI_INT, MPI_MAX, comm);
  return m;
}

double max_over_ranks(MPI_Comm comm, double v) {
  double m = 0;
  MPI_Allreduce(&v, &m, 1, MPI_DOUBLE, MPI_MAX, comm);
  return m;
}

std::vector<LeafRecord> gather_to_root(MPI_Comm comm, const std::vector<LeafRecord>& local, std::uint64_t& bytes) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  // Counts in records (MPI's int counts limit a rank to 2^31 records, not bytes).
  MPI_Datatype rec;
  MPI_Type_contiguous(static_cast<int>(sizeof(LeafRecord)), MPI_BYTE, &rec);
  MPI_Type_commit(&rec);
  if (local.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw InputError("gather: one rank holds more than 2^31 leaves; write the .pvtu pieces instead");
  const int mine = static_cast<int>(local.size());
  std::vector<int> counts(static_cast<std::size_t>(size)), displs(static_cast<std::size_t>(size));
  MPI_Gather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  std::vector<LeafRecord> all;
  if (rank == 0) {
    std::size_t total = 0;
    for (int r = 0; r < size; ++r) {
      if (total > static_cast<std::size_t>(std::numeric_limits<int>::max()))
        throw InputError("gather: more than 2^31 leaves do not fit one process; write the .pvtu pieces instead");
      displs[static_cast<std::size_t>(r)] = static_cast<int>(total);
      total += static_cast<std::size_t>(counts[static_cast<std::size_t>(r)]);
    }
    all.resize(total);
  }
  MPI_Gatherv(local.data(), mine, rec, all.data(), counts.data(), displs.data(), rec, 0, comm);
  MPI_Type_free(&rec);
  bytes = rank == 0 ? 0 : local.size() * sizeof(LeafRecord);
  return all;
}

}  // namespace detail

Forest forest_from_leaves(const Box3& box, const std::array<int, 3>& roots, int lattice_level, Balance balance,
                          std::vector<LeafRecord>& leaves, std::vector<std::int32_t>& material) {
  auto anchor_less = [](const LeafRecord& a, const LeafRecord& b) {
    return morton_less(a.x, a.y, a.z, b.x, b.y, b.z);
  };
  std::sort(leaves.begin(), leaves.end(), anchor_less);
  // Refine the root grid where the target is finer until it matches: every step refines only
  // leaves the target splits, and the target is balanced, so the balance ripple adds nothing
  // the target lacks.
  Forest f(box, roots[0], roots[1], roots[2], lattice_level);
  AdaptOptions aopt;
  aopt.balance = balance;
  aopt.max_level = lattice_level;
  for (int pass = 0; pass <= lattice_level; ++pass) {
    std::vector<std::int8_t> flags(f.size(), kKeep);
    bool any = false;
    for (std::size_t n = 0; n < f.size(); ++n) {
      const Octant& o = f[n];
      LeafRecord key{o.x, o.y, o.z, 0, 0};
      auto it = std::lower_bound(leaves.begin(), leaves.end(), key, anchor_less);
      if (it == leaves.end() || it->x != o.x || it->y != o.y || it->z != o.z)
        throw std::logic_error("gathered leaves: no leaf at the anchor of a forest cell");
      if (it->level > o.level) {
        flags[n] = kRefine;
        any = true;
      }
    }
    if (!any) break;
    f = f.adapt(flags, aopt);
  }
  if (f.size() != leaves.size())
    throw std::logic_error("gathered leaves: " + std::to_string(leaves.size()) + " leaves, the rebuilt forest has " +
                           std::to_string(f.size()));
  material.resize(leaves.size());
  for (std::size_t n = 0; n < f.size(); ++n) {
    const Octant& o = f[n];
    const LeafRecord& r = leaves[n];
    if (r.x != o.x || r.y != o.y || r.z != o.z || r.level != o.level)
      throw std::logic_error("gathered leaves differ from the rebuilt forest at leaf " + std::to_string(n));
    material[n] = r.material;
  }
  return f;
}

}  // namespace hulk::p4est
