// Many independent evaluation runs on one thread pool: what the report's suites and the
// sweeps of suites/ run on. Every run is a fresh simulation from the standing keyframe,
// so results are a pure function of the scenarios: the same with any thread count.
#pragma once

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cascade/eval/evaluation.h"

namespace cascade::eval {

/// Progress of a batch, reported after each run ends (one call at a time, from the
/// thread that ran it).
struct BatchProgress {
  int done = 0;          ///< Runs finished so far.
  int total = 0;         ///< Runs in the batch.
  double elapsed_s = 0;  ///< Wall time since the batch started.
  /// Wall time left, extrapolated from the simulated seconds done and left (runs differ
  /// in length); NaN until the first run ends.
  double eta_s = NAN;
  std::string label;  ///< The scenario name of the run that just ended.
};
using BatchProgressCallback = std::function<void(const BatchProgress&)>;

struct BatchOptions {
  int threads = 0;  ///< Worker threads; 0: one per hardware thread.
  /// Options of every run. The observer must be null: runs happen on pool threads.
  EvalOptions eval;
  /// Keep every run's time series; else only those of the runs listed in keep_samples_of
  /// (a sweep needs only summaries and steps, and 100 series of 20 s take 100 MB).
  bool keep_samples = false;
  std::vector<size_t> keep_samples_of;
  BatchProgressCallback progress;  ///< May be empty.
};

/// Runs every scenario, each a fresh simulation, on a pool of threads; (*results)[i]
/// belongs to scenarios[i]. Longer scenarios start first so the pool ends together. The
/// results do not depend on the thread count or on the order runs finish in. Fails with
/// the error of the first scenario (by index) that could not be set up.
/// At the leader of an MPI job (parallel::Cluster) the runs are spread over the ranks, each
/// on its own threads (the other ranks serve them with BatchServer), with the same results;
/// `progress` then reports the leader's share.
bool RunBatch(const robot::RobotAsset& robot, const policy::Policy& policy, const std::vector<Scenario>& scenarios,
              const BatchOptions& options, std::vector<EvalResult>* results, std::string* error);

/// What a rank other than the leader does with the leader's batches of runs (RunBatch):
/// runs its share and sends the results back. The robot is loaded once from the leader's
/// robot.toml path (a shared file system) and checked against the leader's.
class BatchServer {
 public:
  BatchServer();
  ~BatchServer();
  /// Serves `message` if it is a batch of runs (true), else leaves it (false). A rank
  /// that cannot serve ends the job (parallel::Cluster::Abort).
  bool Handle(const std::string& message);

 private:
  struct Loaded;
  std::unique_ptr<Loaded> loaded_;
};

}  // namespace cascade::eval
