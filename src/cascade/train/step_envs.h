// The paper's step-level MDP as N environments stepped together on a thread pool: one
// action = one walking step's Bezier coefficients (the motion policy's outputs), the
// observation = the features G the policy would see, the reward = (13) summed over the
// step's simulation steps, termination = (27). Each environment is a training episode
// (EpisodeRunner::BeginSteps): the same start states, commands and Table 5 randomization
// as the trainer's, drawn from its seed, so a policy's own actions give the trainer's
// episode return bit for bit. Deterministic per seed whatever the thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cascade/parallel/worker_pool.h"
#include "cascade/rollout/pool.h"
#include "cascade/sim/simulation.h"
#include "cascade/train/episode.h"

namespace cascade::train {

struct StepEnvOptions {
  int count = 1;                    ///< N environments.
  int threads = 0;                  ///< 0: one per hardware thread (never more than N).
  EpisodeConfig episode;            ///< steps 0: the robot's default episode length.
  rollout::PoolOptions pool;        ///< The start states (built once, on construction).
  std::string terrain = "flat";     ///< As `--terrain`: flat, slope:DEG[:HEADING], rough:AMP:WAVE[:SEED].
  std::vector<EpisodePush> pushes;  ///< On the base, in every episode (start order).
};

/// The trainer's defaults for the robot: its episode length, command ranges and pool.
StepEnvOptions DefaultStepEnvOptions(const robot::RobotDescription& description);

class StepEnvs {
 public:
  /// Builds the world, the pool of start states and N episode runners. Null with the
  /// one-line error on a bad robot section, terrain or option.
  static std::unique_ptr<StepEnvs> Create(const robot::RobotAsset& robot, const StepEnvOptions& options,
                                          std::string* error);
  ~StepEnvs();

  int count() const { return static_cast<int>(runners_.size()); }
  int observation_size() const { return observation_size_; }
  int action_size() const { return action_size_; }
  /// Each action's range: the policy's output ranges (the joints' coefficient ranges).
  const std::vector<double>& action_low() const { return low_; }
  const std::vector<double>& action_high() const { return high_; }

  /// Starts environment i's episode from seeds[i] (all N of them); observations: N x F.
  void Reset(const uint64_t* seeds, double* observations);
  /// Starts environment `i` only.
  void ResetOne(int i, uint64_t seed, double* observation);
  /// One walking step of every running environment: actions N x M (clamped into their
  /// ranges); fills observations N x F (the next step's features, or the last ones when it
  /// ended), rewards, terminated and truncated (N each). An environment that has ended
  /// stays as it ended (reward 0) until it is reset.
  void Step(const double* actions, double* observations, double* rewards, bool* terminated, bool* truncated);

  /// Environment i's episode so far (its return is `total`).
  const EpisodeResult& episode(int i) const { return runners_[static_cast<size_t>(i)]->stepped(); }
  bool done(int i) const { return runners_[static_cast<size_t>(i)]->stepping_done(); }
  const EpisodeRunner& runner(int i) const { return *runners_[static_cast<size_t>(i)]; }
  /// The trainer's episode (EpisodeRunner::Run) with `params`, on environment 0's runner
  /// (which then needs a Reset before it steps again).
  EpisodeResult RunEpisode(const std::vector<double>& params, uint64_t seed);

 private:
  StepEnvs() = default;

  std::unique_ptr<sim::World> world_;
  rollout::StatePool pool_;
  std::vector<std::unique_ptr<EpisodeRunner>> runners_;
  std::unique_ptr<parallel::WorkerPool> threads_;
  int observation_size_ = 0, action_size_ = 0;
  std::vector<double> low_, high_, clamped_;
};

}  // namespace cascade::train
