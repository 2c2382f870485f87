#include "cascade/eval/batch.h"

#include <algorithm>
#include <chrono>
#include <mutex>
#include <numeric>

#include "cascade/parallel/worker_pool.h"

namespace cascade::eval {

bool RunBatch(const robot::RobotAsset& robot, const policy::Policy& policy, const std::vector<Scenario>& scenarios,
              const BatchOptions& options, std::vector<EvalResult>* results, std::string* error) {
  const size_t n = scenarios.size();
  std::vector<EvalResult> out(n);
  if (n == 0) {
    *results = std::move(out);
    return true;
  }
  // Longest first, ties by index: the last runs to start are short, so threads finish
  // together. Only the schedule depends on this; every result goes to its own slot.
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return scenarios[a].duration > scenarios[b].duration; });
  double total_seconds = 0;
  for (const Scenario& s : scenarios) total_seconds += s.duration;

  EvalOptions eval = options.eval;
  eval.observers.clear();
  std::vector<std::string> errors(n);
  std::vector<char> failed(n, 0);
  std::mutex mutex;  // Guards the progress counters and the callback.
  int done = 0;
  double simulated = 0, scheduled_done = 0;
  const auto start = std::chrono::steady_clock::now();

  parallel::WorkerPool pool(parallel::ThreadsFor(options.threads, n));
  pool.Run(n, [&](size_t k, int /*worker*/) {
    {
      const size_t i = order[k];
      EvalResult r;
      if (!RunScenario(robot, policy, scenarios[i], eval, &r, &errors[i])) {
        failed[i] = 1;
      } else if (!options.keep_samples && std::find(options.keep_samples_of.begin(), options.keep_samples_of.end(),
                                                    i) == options.keep_samples_of.end()) {
        r.samples = {};
      }
      const double survived = failed[i] ? 0.0 : r.summary.time_survived_s;
      out[i] = std::move(r);
      const std::lock_guard<std::mutex> lock(mutex);
      ++done;
      simulated += survived;
      scheduled_done += scenarios[i].duration;
      if (options.progress) {
        BatchProgress p;
        p.done = done;
        p.total = static_cast<int>(n);
        p.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        // Runs that fell early were cheap: the rate is of seconds actually simulated, the
        // work left is every remaining second scheduled (a pessimistic estimate).
        p.eta_s = simulated > 0 ? (total_seconds - scheduled_done) * p.elapsed_s / simulated : NAN;
        if (done == p.total) p.eta_s = 0;
        p.label = scenarios[i].name;
        options.progress(p);
      }
    }
  });

  for (size_t i = 0; i < n; ++i) {
    if (failed[i]) {
      *error = errors[i];
      return false;
    }
  }
  *results = std::move(out);
  return true;
}

}  // namespace cascade::eval
