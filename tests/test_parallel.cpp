// The thread pool's contract: every index exactly once, in ranges handed out to free workers,
// and the error of the lowest failing index whatever the thread count.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "hulk/common/parallel.hpp"

using hulk::parallel_for;

TEST_CASE("run_workers runs every worker once, worker 0 in the caller, and joins before a throw leaves",
          "[parallel]") {
  const std::thread::id caller = std::this_thread::get_id();
  for (unsigned workers : {1u, 2u, 3u, 8u}) {
    std::vector<std::thread::id> ran_on(workers);
    std::vector<int> runs(workers, 0);
    hulk::run_workers(workers, [&](unsigned k) {
      ran_on[k] = std::this_thread::get_id();
      ++runs[k];  // one writer per k
    });
    INFO(workers << " workers");
    CHECK(std::all_of(runs.begin(), runs.end(), [](int r) { return r == 1; }));
    CHECK(ran_on[0] == caller);
    for (unsigned k = 1; k < workers; ++k) CHECK(ran_on[k] != caller);
    CHECK(std::set<std::thread::id>(ran_on.begin(), ran_on.end()).size() == workers);
  }
  // The caller's own work throws while the others still run: they finish before the error leaves.
  std::atomic<int> finished{0};
  CHECK_THROWS_WITH(hulk::run_workers(4, [&](unsigned k) {
                      if (k == 0) throw std::runtime_error("worker 0 failed");
                      std::this_thread::sleep_for(std::chrono::milliseconds(50));
                      ++finished;
                    }),
                    "worker 0 failed");
  CHECK(finished == 3);
}

TEST_CASE("parallel_for covers every index once, in disjoint ranges", "[parallel]") {
  for (std::size_t n : {0u, 1u, 100u, 4095u, 8192u, 100000u, 1234567u})
    for (unsigned t : {1u, 2u, 3u, 8u}) {
      std::vector<std::atomic<int>> hits(n);
      std::mutex m;
      std::vector<std::pair<std::size_t, std::size_t>> ranges;
      parallel_for(n, t, [&](std::size_t b, std::size_t e) {
        REQUIRE(b < e);
        for (std::size_t i = b; i < e; ++i) ++hits[i];
        std::lock_guard<std::mutex> g(m);
        ranges.emplace_back(b, e);
      }, 1024);
      for (std::size_t i = 0; i < n; ++i) REQUIRE(hits[i] == 1);
      std::sort(ranges.begin(), ranges.end());
      for (std::size_t k = 1; k < ranges.size(); ++k) REQUIRE(ranges[k - 1].second == ranges[k].first);
      if (n >= 16 * 1024 * t && t > 1) CHECK(ranges.size() > t);  // more ranges than workers: balance
      if (t == 1 || n < 2 * 1024) CHECK(ranges.size() <= 1);
      for (auto [b, e] : ranges)
        if (e != n) CHECK(e - b >= 1024);
    }
}

TEST_CASE("parallel_for keeps both workers busy when the cost is all in one half", "[parallel]") {
  // Before: two fixed halves, so the half holding the expensive indices ran on one worker while
  // the other idled. Now the second worker takes chunks of the expensive half too.
  const std::size_t n = 64 * 1024;
  std::mutex m;
  std::set<std::thread::id> expensive_by;
  parallel_for(n, 2, [&](std::size_t b, std::size_t e) {
    if (b < n / 2) return;  // cheap half
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::lock_guard<std::mutex> g(m);
    expensive_by.insert(std::this_thread::get_id());
    (void)e;
  }, 256);
  CHECK(expensive_by.size() == 2);
}

TEST_CASE("parallel_for rethrows the error of the lowest failing index", "[parallel]") {
  for (unsigned t : {1u, 2u, 4u}) {
    std::string what;
    try {
      parallel_for(50000, t, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i)
          if (i == 7777 || i == 31000 || i == 49999) throw std::runtime_error("index " + std::to_string(i));
      }, 512);
    } catch (const std::runtime_error& err) {
      what = err.what();
    }
    CHECK(what == "index 7777");
  }
}

TEST_CASE("parallel_pipeline runs every task and every released job once, jobs after the tasks",
          "[parallel]") {
  for (unsigned t : {1u, 2u, 3u, 8u})
    for (std::size_t n : {0u, 1u, 5u, 40u}) {
      std::vector<std::atomic<int>> task_runs(n), job_runs(3 * n);
      std::atomic<std::size_t> tasks_started{0};
      std::atomic<bool> job_before_last_task{false};
      hulk::parallel_pipeline(n, t, [&](std::size_t i, const auto& release) {
        ++tasks_started;
        ++task_runs[i];
        // Task i releases i % 4 jobs (0 to 3).
        // A job starts once every task is handed out; the other t - 1 workers may each hold one
        // they have not entered yet (a count taken in fn lags the hand-out: a CI run saw it).
        for (std::size_t r = 0; r < i % 4; ++r)
          release([&, i, r] {
            if (tasks_started + (t - 1) < n) job_before_last_task = true;
            ++job_runs[3 * i + r];
          });
      });
      for (std::size_t i = 0; i < n; ++i) {
        CHECK(task_runs[i] == 1);
        for (std::size_t r = 0; r < 3; ++r) CHECK(job_runs[3 * i + r] == (r < i % 4 ? 1 : 0));
      }
      CHECK_FALSE(job_before_last_task);  // no job starts while a task is left to start
    }
}

TEST_CASE("parallel_pipeline keeps the other core busy with released jobs", "[parallel]") {
  // Task 0 is slow; task 1 releases jobs at once: with two workers they run while task 0 does.
  std::atomic<bool> task0_done{false};
  std::atomic<int> jobs_during_task0{0};
  hulk::parallel_pipeline(2, 2, [&](std::size_t i, const auto& release) {
    if (i == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      task0_done = true;
      return;
    }
    for (int r = 0; r < 4; ++r)
      release([&] {
        if (!task0_done) ++jobs_during_task0;
      });
  });
  CHECK(jobs_during_task0 == 4);
}

TEST_CASE("parallel_pipeline takes a late job only when no other job is queued", "[parallel]") {
  // One worker runs every task first, then the jobs: all the plain ones before any late one,
  // each kind in release order.
  std::vector<std::string> order;
  hulk::parallel_pipeline(4, 1, [&](std::size_t i, const auto& release) {
    release([&order, i] { order.push_back("job" + std::to_string(i)); });
    release([&order, i] { order.push_back("late" + std::to_string(i)); }, true);
  });
  CHECK(order == std::vector<std::string>{"job0", "job1", "job2", "job3", "late0", "late1", "late2", "late3"});
  // With several workers, no late job starts while a plain one waits in the queue. Task 0
  // releases every job at once, so when a late job starts every plain job has been taken; at
  // most t - 1 of them by workers that have not yet entered them.
  for (unsigned t : {2u, 3u, 8u}) {
    std::atomic<int> plain_started{0}, late_runs{0};
    std::atomic<bool> late_too_early{false};
    constexpr int jobs = 40;
    hulk::parallel_pipeline(6, t, [&](std::size_t i, const auto& release) {
      if (i != 0) return;
      for (int r = 0; r < jobs; ++r) {
        release([&] {
          ++plain_started;
          std::this_thread::sleep_for(std::chrono::microseconds(200));
        });
        release(
            [&] {
              if (plain_started + static_cast<int>(t - 1) < jobs) late_too_early = true;
              ++late_runs;
            },
            true);
      }
    });
    CHECK(plain_started == jobs);
    CHECK(late_runs == jobs);
    CHECK_FALSE(late_too_early);
  }
}

TEST_CASE("parallel_pipeline tells exactly one job, the last to start, that the others are idle", "[parallel]") {
  for (unsigned t : {1u, 2u, 3u})
    for (std::size_t n : {1u, 6u, 30u}) {
      std::mutex mu;
      std::vector<bool> told;  // per job, in start order: its flag
      hulk::parallel_pipeline(n, t, [&](std::size_t i, const auto& release) {
        for (std::size_t r = 0; r < 1 + i % 3; ++r)
          release(
              [&](bool last) {
                {
                  std::lock_guard<std::mutex> lock(mu);
                  told.push_back(last);
                }
                std::this_thread::sleep_for(std::chrono::microseconds(100));
              },
              r == 1);
      });
      REQUIRE_FALSE(told.empty());
      CHECK(std::count(told.begin(), told.end(), true) == 1);
      CHECK(told.back());  // no job starts after the one told it is last
    }
}

TEST_CASE("parallel_pipeline rethrows the lowest failing task, then the first failing job", "[parallel]") {
  for (unsigned t : {1u, 2u, 4u}) {
    std::atomic<int> ran{0};
    try {
      hulk::parallel_pipeline(10, t, [&](std::size_t i, const auto& release) {
        ++ran;
        release([i] {
          if (i >= 2) throw std::runtime_error("job " + std::to_string(i));
        });
        if (i == 7 || i == 5) throw std::runtime_error("task " + std::to_string(i));
      });
      FAIL("no error");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()) == "task 5");
    }
    CHECK(ran == 10);  // the other tasks still ran
    try {
      hulk::parallel_pipeline(10, t, [&](std::size_t i, const auto& release) {
        for (int r = 0; r < 2; ++r)
          release([i, r] {
            if (i >= 3) throw std::runtime_error("job " + std::to_string(i) + "." + std::to_string(r));
          });
      });
      FAIL("no error");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()) == "job 3.0");
    }
  }
}

TEST_CASE("parallel_sort: stable mode is std::stable_sort's order, ties included; plain mode sorts") {
  std::mt19937 rng(8);
  std::vector<std::pair<int, int>> v(250001);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = {static_cast<int>(rng() % 1000), static_cast<int>(i)};
  auto by_key = [](const std::pair<int, int>& a, const std::pair<int, int>& b) { return a.first < b.first; };
  auto want = v;
  std::stable_sort(want.begin(), want.end(), by_key);
  for (unsigned threads : {1u, 2u, 3u}) {
    auto got = v;
    hulk::parallel_sort(got, threads, by_key, true);
    REQUIRE(got == want);  // equal keys keep their input order
    auto plain = v;
    hulk::parallel_sort(plain, threads, std::less<>());
    REQUIRE(std::is_sorted(plain.begin(), plain.end()));
    REQUIRE(std::is_permutation(plain.begin(), plain.end(), v.begin()));
  }
}
