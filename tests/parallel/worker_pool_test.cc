#include "cascade/parallel/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>
#include <vector>

namespace cascade::parallel {
namespace {

TEST(ThreadsForTest, BoundedByTheJobsAndAtLeastOne) {
  EXPECT_EQ(ThreadsFor(4, 2), 2);
  EXPECT_EQ(ThreadsFor(1, 10), 1);
  EXPECT_EQ(ThreadsFor(3, 0), 1);
  EXPECT_GE(ThreadsFor(0, 100), 1);
  EXPECT_LE(ThreadsFor(0, 100), static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}

TEST(WorkerPoolTest, EveryJobRunsOnceAndResultsSitAtTheirIndex) {
  WorkerPool pool(3);
  ASSERT_EQ(pool.size(), 3);
  for (size_t n : {size_t{0}, size_t{1}, size_t{2}, size_t{7}, size_t{1000}}) {
    std::vector<int> runs(n, 0);
    std::vector<size_t> out(n, 0);
    pool.Run(n, [&](size_t job, int worker) {
      ASSERT_GE(worker, 0);
      ASSERT_LT(worker, 3);
      ++runs[job];
      out[job] = job * job;
    });
    for (size_t i = 0; i < n; ++i) {
      EXPECT_EQ(runs[i], 1) << "job " << i << " of " << n;
      EXPECT_EQ(out[i], i * i);
    }
  }
}

TEST(WorkerPoolTest, PerThreadStateIsBuiltOnItsOwnThreadBeforeTheFirstRun) {
  std::vector<std::thread::id> built(4);
  WorkerPool pool(4, [&](int worker) { built[static_cast<size_t>(worker)] = std::this_thread::get_id(); });
  const std::set<std::thread::id> distinct(built.begin(), built.end());
  EXPECT_EQ(distinct.size(), 4u);
  EXPECT_EQ(distinct.count(std::this_thread::get_id()), 0u);
  // A job runs on the thread that built its worker's state.
  std::vector<std::thread::id> seen(64);
  std::vector<int> by(64);
  pool.Run(64, [&](size_t job, int worker) {
    seen[job] = std::this_thread::get_id();
    by[job] = worker;
  });
  for (size_t i = 0; i < 64; ++i) EXPECT_EQ(seen[i], built[static_cast<size_t>(by[i])]);
}

TEST(WorkerPoolTest, ManyRunsBackToBackWaitForEveryJob) {
  WorkerPool pool(2);
  std::atomic<long> total{0};
  for (int r = 0; r < 200; ++r) {
    std::atomic<int> done{0};
    pool.Run(5, [&](size_t, int) {
      ++done;
      ++total;
    });
    ASSERT_EQ(done.load(), 5) << "run " << r << " returned before its jobs finished";
  }
  EXPECT_EQ(total.load(), 1000);
}

}  // namespace
}  // namespace cascade::parallel
