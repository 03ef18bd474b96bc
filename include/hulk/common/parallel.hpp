// The one thread pool of the library: index-range and task parallelism on std::thread. Callers
// write results by index, so the output does not depend on the thread count or on scheduling.
// A worker's exception is caught and rethrown in the calling thread once all workers joined;
// when several fail, the one for the lowest index wins, so the error is deterministic too.
#pragma once
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace hulk {

// 0 means "all hardware threads".
inline unsigned resolve_threads(unsigned requested) {
  if (requested) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

// Runs work(k) for k in [0, workers): k = 0 in the calling thread, the others on threads started
// for it (one start fewer than workers), all joined before it returns or throws.
template <class W>
void run_workers(unsigned workers, W&& work) {
  if (workers <= 1) {
    work(0u);
    return;
  }
  std::vector<std::thread> pool;
  struct JoinAll {  // also when a start or the caller's own work throws: no joinable thread dies
    std::vector<std::thread>& pool;
    ~JoinAll() {
      for (auto& th : pool)
        if (th.joinable()) th.join();
    }
  } join_all{pool};
  pool.reserve(workers - 1);
  for (unsigned k = 1; k < workers; ++k) pool.emplace_back([&work, k] { work(k); });
  work(0u);
}

// Calls fn(i) for every i in [0, n) on at most `threads` workers, each taking the next index
// when done: for a few tasks of uneven cost (solids, parts, sort halves).
template <class F>
void parallel_tasks(std::size_t n, unsigned threads, F&& fn) {
  const unsigned t = static_cast<unsigned>(std::min<std::size_t>(std::max(1u, threads), n));
  std::vector<std::exception_ptr> errors(n);
  auto run = [&](std::size_t i) {
    try {
      fn(i);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  };
  std::atomic<std::size_t> next{0};
  run_workers(t, [&](unsigned) {
    for (std::size_t i; (i = next++) < n;) run(i);
  });
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// Calls fn(begin, end) on disjoint ranges covering [0, n), on at most `threads` workers
// (threads <= 1 or n < 2 * min_chunk: one call in this thread). The ranges are fixed chunks of at
// least `min_chunk` indices, about 16 per worker, handed out as workers become free: the cost per
// index can be uneven (cut cells lie where the surface is), and a fixed range per worker would
// then leave a core idle (on dike-0.2M the halves were balanced: no measurable change there).
// fn must not depend on which ranges it gets beyond per-call caches.
template <class F>
void parallel_for(std::size_t n, unsigned threads, F&& fn, std::size_t min_chunk = 4096) {
  unsigned t = std::max(1u, threads);
  min_chunk = std::max<std::size_t>(1, min_chunk);
  if (t == 1 || n < 2 * min_chunk) {
    if (n) fn(std::size_t(0), n);
    return;
  }
  t = static_cast<unsigned>(std::min<std::size_t>(t, n / min_chunk));
  const std::size_t chunk = std::max(min_chunk, n / (16 * static_cast<std::size_t>(t)));
  parallel_tasks((n + chunk - 1) / chunk, t, [&](std::size_t i) { fn(i * chunk, std::min(n, (i + 1) * chunk)); });
}

// Sorts v with two threads: the halves apart, then merged. std::inplace_merge is stable, so with
// `stable` (stable_sort halves) the result is std::stable_sort's; without, std::sort's order
// for a strict total order. Small inputs and one thread: in this thread.
template <class T, class Less>
void parallel_sort(std::vector<T>& v, unsigned threads, Less less, bool stable = false) {
  if (std::is_sorted(v.begin(), v.end(), less)) return;
  auto sort = [&](auto b, auto e) { stable ? std::stable_sort(b, e, less) : std::sort(b, e, less); };
  if (threads < 2 || v.size() < 100000) {
    sort(v.begin(), v.end());
    return;
  }
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  parallel_tasks(2, 2, [&](std::size_t half) { half ? sort(mid, v.end()) : sort(v.begin(), mid); });
  std::inplace_merge(v.begin(), mid, v.end(), less);
}

// Calls fn(i, release) for every i in [0, n), in index order, on at most `threads` workers;
// release(job) queues follow-up work that workers take once no fn(i) is left to start (in
// release order): a two-stage pipeline whose second stage fills the cores the first would leave
// idle at its end (loading solids, then building their parts' trees). Errors: fn(i)'s are
// rethrown lowest i first, then a job's, the first released by the lowest i; the other tasks
// and jobs still run (a job can skip its work by looking at its own flags). release(job, true)
// queues a late job, taken only when no other job is queued: short jobs released late fill
// the cores at the end while the last long ones run. A job may take a bool: true when it
// starts with no task left to start, none running and no job queued, so the other workers are
// about to idle and it may use their cores itself.
template <class F>
void parallel_pipeline(std::size_t n, unsigned threads, F&& fn) {
  using Job = std::function<void(bool)>;
  std::mutex mu;
  std::condition_variable wake;
  struct Queued {
    std::size_t task, rank;  // released by fn(task), as its rank-th job
    Job job;
  };
  std::deque<Queued> jobs, late_jobs;
  std::vector<std::exception_ptr> errors(n);
  std::size_t failed_task = n, failed_rank = 0;  // the first failed job in release order
  std::exception_ptr job_error;
  std::size_t next = 0, running = 0;
  auto worker = [&] {
    std::unique_lock<std::mutex> lock(mu);
    for (;;) {
      if (next < n) {
        const std::size_t i = next++;
        ++running;
        lock.unlock();
        std::vector<std::pair<Job, bool>> released;
        try {
          fn(i, [&](auto job, bool late = false) {
            if constexpr (std::is_invocable_v<decltype(job)&, bool>)
              released.emplace_back(Job(std::move(job)), late);
            else
              released.emplace_back([j = std::move(job)](bool) mutable { j(); }, late);
          });
        } catch (...) {
          errors[i] = std::current_exception();
        }
        lock.lock();
        --running;
        for (std::size_t r = 0; r < released.size(); ++r)
          (released[r].second ? late_jobs : jobs).push_back({i, r, std::move(released[r].first)});
        wake.notify_all();
      } else if (!jobs.empty() || !late_jobs.empty()) {
        std::deque<Queued>& from = jobs.empty() ? late_jobs : jobs;
        Queued q = std::move(from.front());
        from.pop_front();
        const bool last = jobs.empty() && late_jobs.empty() && running == 0;  // next == n here
        lock.unlock();
        std::exception_ptr error;
        try {
          q.job(last);
        } catch (...) {
          error = std::current_exception();
        }
        lock.lock();
        if (error && (q.task < failed_task || (q.task == failed_task && q.rank < failed_rank))) {
          failed_task = q.task;
          failed_rank = q.rank;
          job_error = error;
        }
      } else if (running > 0) {
        wake.wait(lock);  // a running task may still release jobs
      } else {
        return;
      }
    }
  };
  const unsigned t = static_cast<unsigned>(std::min<std::size_t>(std::max(1u, threads), n));
  run_workers(t, [&](unsigned) { worker(); });
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  if (job_error) std::rethrow_exception(job_error);
}

}  // namespace hulk
