// One thread pool for every parallel loop (the trainer's rollouts, the report's runs): a
// fixed set of threads that run numbered jobs. Jobs are handed out by index from an atomic
// counter and each writes its own result slot, so what is computed never depends on which
// thread ran which job, nor on how many threads there are; only the schedule does.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace cascade::parallel {

/// The threads to use for `jobs` jobs when `requested` were asked for (0: one per hardware
/// thread): never more than the jobs, at least one.
int ThreadsFor(int requested, size_t jobs);

class WorkerPool {
 public:
  /// Starts `threads` (>= 1) threads. `on_start(worker)`, when given, runs first on each
  /// thread (worker = 0..threads-1), for per-thread state that should be built, and its
  /// memory first touched, on the thread that uses it; the constructor returns after every
  /// on_start has.
  explicit WorkerPool(int threads, std::function<void(int worker)> on_start = {});
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return static_cast<int>(threads_.size()); }

  /// Calls work(job, worker) for every job in [0, jobs), spread over the threads, and
  /// returns when all have returned. Not reentrant: one Run at a time.
  void Run(size_t jobs, const std::function<void(size_t job, int worker)>& work);

 private:
  void Work(int worker, const std::function<void(int)>& on_start);

  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable start_;
  std::condition_variable done_;
  unsigned long generation_ = 0;  // One per Run; a thread works when it sees a new one.
  int busy_ = 0;
  int started_ = 0;
  bool shutdown_ = false;
  size_t jobs_ = 0;
  const std::function<void(size_t, int)>* work_ = nullptr;
  std::atomic<size_t> next_{0};
};

}  // namespace cascade::parallel
