// Reductions over the ranks with results that do not depend on the rank count: integers are
// summed exactly (128-bit), times take the slowest rank.
#pragma once
#include <mpi.h>

#include <cstdint>
#include <vector>

#include "hulk/p4est/p4est_mesher.hpp"

namespace hulk::p4est::detail {

using u128 = unsigned __int128;

std::vector<u128> sum_over_ranks(MPI_Comm comm, const std::vector<u128>& v);
std::uint64_t sum_over_ranks(MPI_Comm comm, std::uint64_t v);
void sum_over_ranks(MPI_Comm comm, std::uint64_t* v, int n);  // in place
std::vector<int> max_over_ranks(MPI_Comm comm, const std::vector<int>& v);
double max_over_ranks(MPI_Comm comm, double v);

// Every rank's leaves on rank 0 (empty elsewhere); `bytes` gets what this rank sent.
std::vector<LeafRecord> gather_to_root(MPI_Comm comm, const std::vector<LeafRecord>& local, std::uint64_t& bytes);

}  // namespace hulk::p4est::detail
