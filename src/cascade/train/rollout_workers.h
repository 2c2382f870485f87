// The training episodes of one update, run on this process's threads and, in an MPI job
// (`mpirun -n K cascade train`), on every rank's: the leader hands each rank a contiguous
// share of the episodes with the parameters they need and gathers the results by job
// index, so a run computes the same bits with any number of ranks and threads.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cascade/parallel/worker_pool.h"
#include "cascade/train/episode.h"

namespace cascade::train {

/// One episode to run: the policy parameters (dimension doubles, alive until Run returns),
/// the episode's seed, optionally its command instead of a drawn one, and its length
/// (0: the configured one).
struct RolloutJob {
  const double* params = nullptr;
  uint64_t seed = 0;
  std::optional<CommandOverride> command;
  int steps = 0;
  bool fall_only = false;
  double min_phase = 0;  ///< > 0: this episode's min_phase guard (EpisodeRunner::Run).
};

/// What an MPI job's leader exchanged with the other ranks (zeros in one process).
struct ClusterTraffic {
  long batches = 0;           ///< Batches of episodes handed out.
  double bytes_sent = 0;      ///< Jobs and their parameters broadcast.
  double bytes_gathered = 0;  ///< Results gathered from the other ranks.
  /// Wall time the leader waited, after its own share, for the others' results (s).
  double wait_seconds = 0;
};

/// One EpisodeRunner per thread of a parallel::WorkerPool (so one mjData and model copy per
/// thread: nothing mutable is shared, and each is built on the thread that uses it). Run()
/// stores each result at its job's index, so the results do not depend on which thread or
/// rank ran which job, nor on how many there are.
class RolloutWorkers {
 public:
  /// Lifetime: `world` and `pool` are referenced and must outlive the workers. In an MPI
  /// job the leader's workers also set up the serving ranks' (EpisodeServer) from the run
  /// `folder` (its robot.toml and pool.json) and `config_text` (its config.toml).
  RolloutWorkers(const sim::World& world, const rollout::StatePool& pool, const policy::Policy& structure,
                 const EpisodeConfig& config, int threads, const std::string& folder = "",
                 const std::string& config_text = "");
  ~RolloutWorkers();

  /// The job list of the next Run(); the caller fills it.
  std::vector<RolloutJob>& jobs() { return jobs_; }
  /// Whether the next Run()s time their episodes (EpisodeRunner::set_timing); timed
  /// episodes all run in this process.
  void set_timing(bool on, StateRecorder* recorder);
  /// Results of the last Run(), one per job, in job order.
  const std::vector<EpisodeResult>& results() const { return results_; }
  /// Everything exchanged with the other ranks so far.
  const ClusterTraffic& traffic() const { return traffic_; }

  /// Runs every job (this process's share on its threads, in an MPI job the other ranks'
  /// on theirs) and waits for all of them.
  void Run();
  /// Runs jobs [begin, end) here; results_[begin..end) get their results.
  void RunRange(size_t begin, size_t end);

 private:
  const EpisodeConfig config_;
  const size_t dimension_;
  bool timing_ = false;
  std::vector<std::unique_ptr<EpisodeRunner>> runners_;
  std::vector<RolloutJob> jobs_;
  std::vector<EpisodeResult> results_;
  ClusterTraffic traffic_;
  parallel::WorkerPool pool_;  // Last: its threads stop before the runners go.
};

/// What a rank other than the leader does with the leader's training messages: sets up
/// from the run folder (its robot.toml and pool.json, on a shared file system), then runs
/// its share of every batch of episodes. Writes nothing.
class EpisodeServer {
 public:
  EpisodeServer();
  ~EpisodeServer();
  /// Serves `message` if it is a training set-up or a batch of episodes (true), else leaves
  /// it (false). A rank that cannot serve ends the job (parallel::Cluster::Abort).
  bool Handle(const std::string& message);

 private:
  struct Served;
  std::unique_ptr<Served> served_;
};

}  // namespace cascade::train
