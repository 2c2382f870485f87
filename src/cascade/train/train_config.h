// The settings of a training run (docs/training.md): plain structs with defaults, read from
// and written to TOML by one visitor (VisitConfig in train_config.cc), so the file format
// and the structs cannot drift apart. The command line changes any key
// with `--set key=value`, checked by the same reader.
//
// File layout (every key optional; absent keys keep their defaults):
//
//   robot = "rabbit"            seed = 1              updates = 1500       threads = 0
//   episodes_per_candidate = 1  checkpoint_every = 10 eval_every = 1       eval_episodes = 4
//   eval_commands = "random" | "stratified"
//   init = "random" | "zeros"   init_output_scale   init_gait = FILE   init_policy = FILE
//   [es]       population sigma sigma_decay sigma_min learning_rate learning_rate_decay
//              learning_rate_min antithetic centered_rank optimizer ("adam" | "sgd")
//              momentum adam_beta1 adam_beta2 adam_epsilon weight_decay
//   [episode]  steps (0: the robot's default) vx_min vx_max vy_min vy_max randomize tracking_after
//   [pool]     count seed settle_seconds height_range com_range tilt_range yaw_range
//   [gait_search] updates steps (0: as long as [episode]) episodes sigma learning_rate
//              commands ("zero" | "random" | "stratified") keep ("last" | "best")
//              score ("fall_and_termination" | "termination" | "alternate") tries accept
//              min_phase (0: the robot's gait.min_phase)
//   [robot_set] any number of robot.toml, e.g. gait.min_phase = 0.5 (see robot_set below)
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "cascade/es/evolution_strategy.h"
#include "cascade/robot/description.h"
#include "cascade/rollout/pool.h"
#include "cascade/train/episode.h"

namespace cascade::train {

/// The first stage of a run (trainer.h): before Evolution Strategies touch the whole
/// network, a small ES over the output biases alone (N x 4 numbers: one gait, the same
/// at every feature value to first order) looks for a gait that survives short episodes.
/// That is the search for a stepping gait a person would otherwise do by hand
/// (init_gait); its result becomes the whole network's starting biases.
struct GaitSearchConfig {
  /// The first `updates` updates of the run are gait-search updates (0: no search).
  int updates = 0;
  /// Simulation steps of a gait-search episode; 0: as long as a training episode. Shorter
  /// episodes (2 s) reward gaits that topple slowly as much as gaits that step.
  int steps = 0;
  int episodes = 1;       ///< Episodes per candidate (both members of a pair share them).
  /// Perturbation scale, in logit units of the sigmoid outputs. 0.3: at 1.0 the searched
  /// plans ended as kicks at the ranges' edges that fall once a command is followed
  /// (docs/training.md).
  double sigma = 0.3;
  double learning_rate = 0.2;  ///< Adam step size on the biases.
  /// The gait-search episodes' command: "zero" (stepping in place, what a hand-found gait
  /// does), "random" (drawn like a training episode's) or "stratified" (episode e of a
  /// candidate's `episodes` has StratifiedCommand(e, episodes): every candidate is scored on
  /// the same spread of commands, so a gait must also stay inside (27) while it follows them).
  std::string commands = "zero";
  /// Which gait the whole network's ES starts from: "best" (of the search's evaluated
  /// means, on the evaluation that chooses best.json, the first in the order of `accept`:
  /// accepted, then the most evaluation episodes walked to their end, then the best
  /// evaluation return) or "last" (its mean after its last update). The search scores
  /// steps at its own commands, and its gait's evaluation at the evaluation's commands goes
  /// up and down: on Cassie, seed 1, 4,048 after update 26, 3,166 after 34, 5,360 after 38.
  std::string keep = "best";
  /// A candidate's score: "fall_and_termination" (the steps until the robot falls plus the
  /// steps until (27) would have ended the episode; the episode runs until a fall) or
  /// "termination" (only the steps until (27), where the episode then ends, as the
  /// whole network's training episodes do) or "alternate" (tries 1, 3, ... are
  /// "fall_and_termination"'s tries 1, 2, ..., tries 2, 4, ... "termination"'s tries 1,
  /// 2, ..., each with that score's noise and episodes: each score found gaits the other
  /// missed, docs/training.md; with one try, the former's). RobotTrainDefaults gives a
  /// robot that is not planar "alternate".
  std::string score = "fall_and_termination";
  /// Searches of `updates` updates each, at most. A try ends with its best-evaluated gait
  /// (Trainer's order: accepted, then walked, then return); unless that gait is accepted,
  /// the next try searches again from the initial biases with new noise ("alternate": its
  /// score's next try's). The whole network's ES starts from the first accepted gait, or,
  /// when no try found one, from the initial network, as without a search. 1: one try.
  int tries = 1;
  /// A try accepts a gait that walked at least this fraction of the evaluation episodes to
  /// their end (no (27), no fall, at most half of the steps standing: the swing foot down
  /// for most of the step) and whose evaluation return beats the initial network's (0: any
  /// gait, and no evaluation of the initial network). On Cassie, the kept gaits that walked
  /// the report's grid had run 3, 4 and 6 of 8 to their end, those that did not 0, 0 and 1;
  /// on Rabbit the search's gaits that stood (8 of 8 run to their end, none walked) or
  /// walked backward (return -1,690 against the initial network's 510) held the ES back
  /// (docs/training.md).
  double accept = 0.3;
  /// The min_phase guard of the search's episodes (its training and evaluation episodes,
  /// and the initial network's evaluation that `accept` compares with), as a fraction of
  /// T_step; 0: the robot's gait.min_phase, as in the rest of the run. A searched gait's
  /// swing foot lands just before a late guard (Cassie: at 0.29 s under 0.75 x 0.4 s, at
  /// 0.19 s under 0.5; under 0.3 at 0.15-0.2 s, after it), so a search guard above the run's
  /// gait.min_phase hands the whole network's ES a gait whose steps the ground reaction
  /// ends, at the search guard's pace (docs/training.md). The search rows' evaluation
  /// returns are measured under it; the ES's first evaluation replaces best.json.
  double min_phase = 0;
};

/// Whether gait search try `k` (0 first) scores candidates by the steps within (27) alone.
bool ScoresStepsWithinTermination(const GaitSearchConfig& g, int k);

/// Which try of its own score gait search try `k` is (0 first): k / 2 with "alternate",
/// else k. A try's noise and episodes are those of that try of a run with that score alone.
int GaitTryOfItsScore(const GaitSearchConfig& g, int k);

/// Everything that defines a training run. Two runs with equal configs (and the same robot
/// files) produce the same parameters bit for bit, whatever `threads` is.
struct TrainConfig {
  std::string robot;          ///< Robot name or folder, as given to robot::LoadRobot.
  /// Fixes the ES perturbations (es.seed is set from it) and every episode draw. Explicit,
  /// never taken from the clock.
  uint64_t seed = 1;
  /// ES updates of the whole run (>= 1). 1500: Cassie from scratch walked its whole command
  /// grid after 1376 and scored best at 1498 (README, Time to walk).
  int updates = 1500;
  /// Rollout threads; 0 means one per hardware thread. Changes speed only, never results.
  int threads = 0;
  /// Episodes per candidate; a candidate's fitness is the mean return over them (>= 1).
  int episodes_per_candidate = 1;
  int checkpoint_every = 10;  ///< Updates between checkpoints (>= 1); also one when a run stops.
  /// The mean parameters theta are evaluated after every eval_every-th update (>= 1), on
  /// eval_episodes fixed episodes (>= 1), the same ones every time so the numbers compare.
  int eval_every = 2;
  int eval_episodes = 8;
  /// The evaluation episodes' commands: "random" (drawn from the episode ranges like a
  /// training episode's) or "stratified" (StratifiedCommand: spread over the ranges, so the
  /// best policy is chosen on backward and sideways walking too).
  std::string eval_commands = "stratified";
  /// Initial policy parameters: "random" (control::RandomParameters from the run seed) or
  /// "zeros" (every output mid-range, features ignored until the weights grow).
  std::string init = "random";
  double init_output_scale = 0.1;  ///< With "random": spread of the output layer's weights.
  /// A policy file (for instance a hand-chosen fixed gait) or "": when set, the initial
  /// output biases are shifted so the first policy plans, at zero features, what this one
  /// plans there (control::AnchorAtZeroFeatures). The run folder keeps a copy.
  std::string init_gait;
  /// A trained policy file or "": when set, training starts from all of its weights
  /// (fine-tuning, e.g. after a change of robot.toml) and `init` is not used. The run
  /// folder keeps a copy. Not together with init_gait.
  std::string init_policy;
  /// Table 3, except sigma 0.05 and learning rate 0.005 (half of Table 3's): the settings
  /// Cassie's and Digit's training runs were measured with (README, Training). `seed` is
  /// not read from the file: it is the run's seed.
  es::EsOptions es{.sigma = 0.05, .learning_rate = 0.005};
  /// steps = 0 means the robot's default (DefaultEpisodeSteps); the resolved value is what
  /// the run folder's config.toml records.
  /// Commands a little beyond the report's grid (v_x -0.3..0.6, v_y -0.2..0.2), so that
  /// its edges are inside what training saw.
  EpisodeConfig episode{.steps = 0, .vx_min = -0.35, .vx_max = 0.65, .vy_min = -0.25, .vy_max = 0.25};
  rollout::PoolOptions pool;  ///< The pool of balanced initial states built for the run.
  GaitSearchConfig gait_search;  ///< The first stage; its updates count in `updates`.
  /// Numbers of the robot's robot.toml that this run changes, by dotted key
  /// ("gait.min_phase" -> 0.5, "reward.guard_hold" -> 0.3), so that a variant of a robot is
  /// part of the run's one config instead of a copied folder. They are set on the robot as
  /// loaded (LoadCheckedRobot), checked like the file's own values, and the run folder's
  /// robot.toml has them: a resume, an MPI rank or a report from the folder sees them.
  std::map<std::string, double> robot_set;
};

/// The most rollout threads a run may ask for (more than any machine this runs on has
/// cores; a run also never uses more threads than one update has episodes).
inline constexpr int kMaxTrainThreads = 256;
/// The largest es.sigma, es.learning_rate and gait-search step: the parameters are network
/// weights of order one.
inline constexpr double kMaxStepSize = 10;
/// The largest commanded speed of a training episode (m/s).
inline constexpr double kMaxCommandSpeed = 10;

/// Episode length when the config says 0: 15000 steps (7.5 s) for a robot with arms (its
/// description names a shoulder pitch joint, as Digit's does), else 10000 (5 s), as in V-C.
int DefaultEpisodeSteps(const robot::RobotDescription& description);

/// The gait search a robot that balances in 3D starts with by default: up to 4 tries of 40
/// updates. From random weights alone Cassie's whole-network ES took off on 1 of seeds 1-3
/// (after ~900 updates); with this search all three walked the grid's 12 cells for 20 s
/// within 200 updates (9 of them within 0.1 m/s). On Rabbit (planar) the searched gaits
/// stood or shuffled, and the ES after them stayed near 1,300 where seed 1's plain run took
/// off (docs/training.md).
inline constexpr int kDefaultGaitSearchUpdates = 40;
inline constexpr int kDefaultGaitSearchTries = 4;

/// The defaults of a new run on this robot: TrainConfig{} with `robot` left empty, the
/// episode command ranges taken from the description's [commands] where it gives them, and,
/// unless the robot is planar, the default gait search. A --config file and --set overrides
/// go on top (cascade train does so).
TrainConfig RobotTrainDefaults(const robot::RobotDescription& description);

/// What a run from a known gait does: with init_gait or init_policy set there is no gait
/// search (gait_search.updates becomes 0), whatever the default. Returns whether it changed
/// `config`.
bool ResolveStart(TrainConfig* config);

/// Checks every value. On failure returns false and sets `error` to one line naming the
/// key and the value: "es.population must be even when antithetic sampling is on (got 7)".
bool ValidateConfig(const TrainConfig& config, std::string* error);

/// Applies the keys present in TOML `text` on top of `config` (keys absent from the text
/// keep their current values). `name` names the text in messages. Unknown keys and values
/// of the wrong type are errors: "<name>: <key>: <problem>". Does not run ValidateConfig.
bool ParseConfig(const std::string& text, const std::string& name, TrainConfig* config, std::string* error);

/// ParseConfig for a config another version of cascade may have written (a checkpoint's
/// record): keys this version does not know are skipped instead of refused.
bool ParseConfigSkippingUnknown(const std::string& text, const std::string& name, TrainConfig* config,
                                std::string* error);

/// Only the [robot_set] of a config's TOML `text` (a policy's recorded config, from any
/// version: nothing else in it is read), flattened as TrainConfig::robot_set. Errors are
/// "<name>: <problem>"; no table gives an empty set.
bool ParseRobotSet(const std::string& text, const std::string& name, std::map<std::string, double>* set,
                   std::string* error);

/// The [robot_set] a policy file records: ParseRobotSet of its metadata's "config" (the
/// run's config.toml); empty when it records no config. Errors name the file
/// ("<path>: metadata.config: ...").
bool ReadPolicyRobotSet(const std::string& policy_path, std::map<std::string, double>* set, std::string* error);

/// A warning when `config` sets gait_search.min_phase for a run without a gait search
/// (init_gait, init_policy, or gait_search.updates = 0, a planar robot's default); empty
/// otherwise. The same before and after ResolveStart.
std::string UnusedSearchGuardWarning(const TrainConfig& config);

/// Reads a config file on top of the defaults and validates it. Errors name the file.
bool ReadConfigFile(const std::string& path, TrainConfig* config, std::string* error);

/// Applies one command-line override "key=value" (e.g. "es.sigma=0.05", "es.optimizer=sgd",
/// "updates=500"). The value is read as a TOML value, or as a string when it is not one.
/// Errors are one line: "--set es.sigmaa=0.05: es.sigmaa: unknown key".
bool ApplyOverride(const std::string& assignment, TrainConfig* config, std::string* error);

/// Applies overrides in order; stops at the first error.
bool ApplyOverrides(const std::vector<std::string>& assignments, TrainConfig* config, std::string* error);

/// The whole config as TOML text with every key, which ParseConfig reads back to an equal
/// config (doubles are written in their shortest exact form).
std::string WriteConfig(const TrainConfig& config);

}  // namespace cascade::train
