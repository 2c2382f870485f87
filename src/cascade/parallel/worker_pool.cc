#include "cascade/parallel/worker_pool.h"

#include <algorithm>

namespace cascade::parallel {

int ThreadsFor(int requested, size_t jobs) {
  const int hardware = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int wanted = requested > 0 ? requested : hardware;
  return static_cast<int>(std::max<size_t>(1, std::min(static_cast<size_t>(wanted), jobs)));
}

WorkerPool::WorkerPool(int threads, std::function<void(int worker)> on_start) {
  threads = std::max(1, threads);
  threads_.reserve(static_cast<size_t>(threads));
  for (int t = 0; t < threads; ++t) threads_.emplace_back([this, t, &on_start] { Work(t, on_start); });
  // on_start is a reference into this frame: wait until every thread has run it.
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return started_ == threads; });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    shutdown_ = true;
  }
  start_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::Run(size_t jobs, const std::function<void(size_t job, int worker)>& work) {
  if (jobs == 0) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    jobs_ = jobs;
    work_ = &work;
    next_.store(0);
    busy_ = size();
    ++generation_;
  }
  start_.notify_all();
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return busy_ == 0; });
  work_ = nullptr;
}

void WorkerPool::Work(int worker, const std::function<void(int)>& on_start) {
  if (on_start) on_start(worker);
  std::unique_lock<std::mutex> lock(mutex_);
  ++started_;
  done_.notify_all();
  unsigned long seen = 0;
  for (;;) {
    start_.wait(lock, [&] { return shutdown_ || generation_ != seen; });
    if (shutdown_) return;
    seen = generation_;
    const std::function<void(size_t, int)>& work = *work_;
    const size_t n = jobs_;
    lock.unlock();
    for (size_t i = next_.fetch_add(1); i < n; i = next_.fetch_add(1)) work(i, worker);
    lock.lock();
    if (--busy_ == 0) done_.notify_all();
  }
}

}  // namespace cascade::parallel
