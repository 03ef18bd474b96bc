// The adapt of one cycle on the p8est forest, and its leaf count on a copy (for the cell budget):
// the same leaves as Forest::plan_adapt + adapt give the serial mesher.
#include <p8est_bits.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>

#include "hulk/mesh/criteria.hpp"
#include "p4est_internal.hpp"
#include "p4est_reduce.hpp"

namespace hulk::p4est::detail {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

std::uint64_t adapt_forest(p8est_t* p, Balance balance, bool any_coarsen, std::uint64_t& bytes, AdaptTimes& times) {
  Context& c = context(p);
  c.queries = c.refined = c.merged = 0;
  auto ta = Clock::now();
  // p4est's refine + balance give the serial plan's refinement: the coarsest balanced forest
  // that refines the flagged leaves is unique, and the serial ripple builds exactly that one.
  p8est_refine_ext(p, 0, c.max_level, refine_flagged, nullptr, replace_refined);
  auto tb = Clock::now();
  p8est_balance_ext(p, balance == Balance::Face ? P8EST_CONNECT_FACE : P8EST_CONNECT_FULL, nullptr, replace_refined);
  times.balance = since(tb);
  std::uint64_t ghosts = 0;
  if (any_coarsen) {
    ghosts = mark_unsafe_merges(p, balance, bytes);
    p8est_coarsen_ext(p, 0, 0, coarsen_flagged, nullptr, replace_coarsened);
  }
  times.refine = since(ta) - times.balance;
  return ghosts;
}

std::uint64_t count_adapted(p8est_t* p, Balance balance, bool any_coarsen, std::uint64_t& bytes) {
  Context& c = context(p);
  std::unique_ptr<p8est_t, void (*)(p8est_t*)> trial(p8est_copy(p, 1), p8est_destroy);
  trial->user_pointer = &c;
  const Context saved = c;
  c.classify = false;
  AdaptTimes t;
  adapt_forest(trial.get(), balance, any_coarsen, bytes, t);
  c = saved;
  return static_cast<std::uint64_t>(trial->global_num_quadrants);
}

}  // namespace hulk::p4est::detail
