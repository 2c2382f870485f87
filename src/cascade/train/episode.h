// One training episode (III-D, V-C): a start state from the pool of balanced states, a
// velocity command drawn uniformly from the configured ranges, Table 5 dynamics
// randomization, the cascade controller with candidate policy parameters, the reward (13)
// summed over every simulation step, and early termination (27).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>

#include "cascade/control/cascade_controller.h"
#include "cascade/rollout/pool.h"
#include "cascade/rollout/rollout.h"
#include "cascade/sim/simulation.h"
#include "cascade/train/reward.h"

namespace cascade::train {

/// How episodes are drawn. Defaults: Cassie's 10000 steps (5 s) and command ranges.
struct EpisodeConfig {
  int steps = 10000;          ///< Simulation steps (Cassie 10000, Digit 15000).
  double vx_min = -0.3, vx_max = 0.6;  ///< Uniform range of v_x^d (m/s).
  double vy_min = -0.2, vy_max = 0.2;  ///< Uniform range of v_y^d (m/s).
  bool randomize = true;      ///< Table 5 dynamics randomization.
  double tracking_after = 2.0;  ///< Velocity error statistics start after this time (s).
};

/// The robot's parameters that score and steer an episode, read once from its description.
struct EpisodeSpecs {
  RewardSpec reward;
  TerminationSpec termination;
  control::RegulatorSpec regulation;
};
/// Reads [reward], [termination] and [regulator]; on failure false with the one line.
bool ReadEpisodeSpecs(const robot::RobotDescription& description, EpisodeSpecs* out, std::string* error);
/// The same for a description already read without error (the trainer reads it at start).
EpisodeSpecs EpisodeSpecsOf(const robot::RobotDescription& description);

/// robot::LoadRobot, then every section the upper layers own ([stand], [regulator],
/// [reward], [termination]), each read by its layer, so that a typo anywhere in the file is
/// one error before any simulation: the load of the CLI, the Python module and the tests.
/// On failure false with "<file>: <key>: <problem>" and `asset` left as it was.
bool LoadCheckedRobot(const std::string& name_or_path, robot::RobotAsset* asset, std::string* error);
/// The same for a variant: `set` as robot::LoadRobot takes it (a config's robot_set); an
/// error then ends in " (with the config's robot_set applied)".
bool LoadCheckedRobot(const std::string& name_or_path, const std::map<std::string, double>& set,
                      robot::RobotAsset* asset, std::string* error);

/// The outcome of one episode.
struct EpisodeResult {
  double total = 0;          ///< Return: sum over steps of w^T r.
  RewardVector terms{};      ///< Each term weighted and summed: w_i x sum over steps of r_i.
  long sim_steps = 0;
  /// Steps before (27) would first have ended the episode (= sim_steps when it never
  /// would, or when it did end it).
  long steps_within_termination = 0;
  long policy_queries = 0;
  /// Completed steps by what ended them (control::StepEnd order), and how many of them
  /// never lifted the swing foot: the gait's health, for the train log's diagnosis.
  std::array<long, control::kStepEndKinds> step_ends{};
  double step_seconds = 0;  ///< The completed steps' durations, summed (s).
  long dragged_steps = 0;
  /// Completed steps whose swing foot stayed on the ground for most of the step: it never
  /// lifted, or it landed again within the step's first half and the min_phase guard held
  /// it there. A gait of such steps stands rather than walks.
  long standing_steps = 0;
  /// The reward.guard_hold penalty charged (already in `total`, as a negative number).
  double guard_hold_penalty = 0;
  /// The reward.short_step penalty charged (already in `total`, as a negative number).
  double short_step_penalty = 0;
  /// The reward.long_step bonus paid (already in `total`).
  double long_step_bonus = 0;
  bool terminated = false;   ///< Ended early by (27) or an unstable simulation.
  Termination termination = Termination::kNone;  ///< Why, when terminated.
  double mean_velocity_error = 0;  ///< Mean |vbar - v^d| (both axes) at step ends after tracking_after.
  double vx_cmd = 0, vy_cmd = 0;
  /// With EpisodeRunner::set_timing(true): the episode's wall time and the part of it
  /// spent in mj_step (s), to measure what rollouts cost beyond the physics; else 0.
  double wall_seconds = 0;
  double physics_seconds = 0;
};

/// A commanded velocity (m/s) that replaces an episode's random draw.
struct CommandOverride {
  double vx = 0, vy = 0;
};

/// Evaluation episode k of n under "stratified" evaluation commands: a Latin-hypercube
/// design over the configured ranges, so that slow, fast, backward and both sideways
/// directions are all among the episodes that choose the best policy. v_x^d takes the
/// centres of n equal bins in order; v_y^d the same centres, visited in a stride order
/// (stride near 0.618 n, coprime with n) so the two are not correlated. Needs 0 <= k < n.
CommandOverride StratifiedCommand(const EpisodeConfig& config, int k, int n);

/// The reward and termination inputs at one simulation step, from the measurements and the
/// controller's status (everything except vx_cmd, vy_cmd and control_squared, which the
/// caller sets). `heading` is the commanded yaw, `ground_height` the terrain under the pelvis.
void MeasureRewardInputs(const robot::RobotDescription& description, const sim::Measurements& s,
                         const control::ControllerStatus& status, double ground_height, double heading,
                         RewardInputs* in);

/// Sees the simulation state just before each step of a timed episode (set_timing), for a
/// benchmark that replays the training states' physics alone. Called on the episode's thread.
class StateRecorder {
 public:
  virtual ~StateRecorder() = default;
  virtual void Record(const mjModel* model, const mjData* data) = 0;
};

class EpisodeScorer;

/// A push on the base during an episode (the step-level environments' disturbances).
struct EpisodePush {
  double start = 0;               ///< s after the episode's start.
  double duration = 0.1;          ///< s.
  std::array<double, 3> force{};  ///< N: world frame, or the base's heading frame.
  bool heading_frame = false;
};

/// Runs episodes on one thread: owns its Simulation (and model copy for randomization).
class EpisodeRunner {
 public:
  /// Lifetime: `world` and `pool` are referenced and must outlive the runner; the policy
  /// structure, the specs and the config are copied.
  EpisodeRunner(const sim::World& world, const rollout::StatePool& pool, const policy::Policy& structure,
                const EpisodeSpecs& specs, const EpisodeConfig& config);
  EpisodeRunner(const EpisodeRunner&) = delete;
  EpisodeRunner& operator=(const EpisodeRunner&) = delete;
  ~EpisodeRunner();

  /// Runs one episode with `params` (the policy's flat parameters). Everything random in
  /// the episode (start state, command, randomization) comes from `seed`; `command`, when
  /// given, replaces the drawn command (the other draws stay as they are). `steps` > 0
  /// replaces the configured episode length; `fall_only` ends the episode on FallCause
  /// instead of the whole of (27); `min_phase` > 0 replaces gait.min_phase for this episode
  /// (CascadeController::set_min_phase), 0 keeps it.
  EpisodeResult Run(const double* params, uint64_t seed, const CommandOverride* command = nullptr, int steps = 0,
                    bool fall_only = false, double min_phase = 0);

  /// The step-level MDP: one action = one walking step's Bezier coefficients. BeginSteps
  /// sets up the episode Run(params, seed, command, steps) would run (the same start state,
  /// command and randomization) and stops where its first step waits for its action; then
  /// each StepWith plans the waiting step with `action` (the policy's output_count()
  /// values, in its output ranges) and simulates until the next step waits or the episode
  /// ends. Giving each step the policy's own output for observation() gives Run's episode,
  /// bit for bit.
  void BeginSteps(uint64_t seed, const CommandOverride* command = nullptr, int steps = 0);
  struct StepOutcome {
    double reward = 0;        ///< (13), weighted, summed over the step's simulation steps.
    bool terminated = false;  ///< (27) ended the episode, or the simulation diverged.
    bool truncated = false;   ///< The episode's length ran out.
  };
  StepOutcome StepWith(const double* action);
  /// Pushes every episode from now on gets (in start order); none by default.
  void set_pushes(std::vector<EpisodePush> pushes);

  /// The features G the waiting step's action is for (mirrored in left stance).
  const std::vector<double>& observation() const { return controller_.features(); }
  /// The running totals of the stepped episode (its return so far is `total`).
  const EpisodeResult& stepped() const { return stepped_; }
  bool stepping_done() const { return stepping_done_; }
  /// Simulation steps and walking steps (policy queries, or step actions) so far.
  long stepped_ticks() const { return rollout_.ticks(); }
  long stepped_queries() const { return controller_.status().policy_queries; }

  /// Times the episodes Run from now on (EpisodeResult::wall_seconds, physics_seconds).
  /// Changes no result; costs two clock reads per simulation step. `recorder` (not owned;
  /// may be null) is shown the state before every step of the timed episodes.
  void set_timing(bool on, StateRecorder* recorder = nullptr);

 private:
  class RecordingObserver;
  class PushObserver;
  // Everything of an episode before its first tick; `params` null: external step actions.
  void Setup(const double* params, uint64_t seed, const CommandOverride* command, int steps, bool fall_only,
             double min_phase, EpisodeResult* out);

  const sim::World& world_;
  const rollout::StatePool& pool_;
  EpisodeSpecs specs_;
  EpisodeConfig config_;
  sim::Simulation sim_;
  control::CascadeController controller_;
  rollout::Rollout rollout_;
  std::unique_ptr<EpisodeScorer> scorer_;  // The reward (13) and termination (27) of each tick.
  std::unique_ptr<RecordingObserver> recording_;
  std::unique_ptr<PushObserver> pushes_;
  bool timing_ = false;
  EpisodeResult stepped_;
  bool stepping_done_ = true;
};

}  // namespace cascade::train
