// The experiments of the paper's Section VI as library calls over RunScenario
// (README, "Report"): speed tracking over a command profile (Fig. 7), limit-cycle phase portraits
// at a constant command (Fig. 8), push recovery over a grid of directions and force
// magnitudes (Figs. 11-12), walking up and down slopes (VI-B-3) and over rough ground
// (Fig. 14), tracking every command of a (v_x, v_y) grid, and the learning curve of a
// training run (Fig. 6).
//
// Each suite is three calls: <Suite>Scenarios (the runs it needs, as plain Scenarios),
// Collect<Suite> (their results into the suite's numbers) and Run<Suite> (both, around
// RunBatch). The split lets a report run every suite's simulations in one batch on one
// thread pool, with one progress count. Every run is a fresh simulation from the
// standing keyframe, so results are a pure function of the options: the same with any
// thread count.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cascade/eval/evaluation.h"

namespace cascade::eval {

// ---- Many independent runs on a thread pool --------------------------------------------

/// Progress of a batch, reported after each run ends (one call at a time, from the
/// thread that ran it).
struct BatchProgress {
  int done = 0;          ///< Runs finished so far.
  int total = 0;         ///< Runs in the batch.
  double elapsed_s = 0;  ///< Wall time since the batch started.
  /// Wall time left, extrapolated from the simulated seconds done and left (runs differ
  /// in length); NaN until the first run ends.
  double eta_s = NAN;
  std::string label;     ///< The scenario name of the run that just ended.
};
using BatchProgressCallback = std::function<void(const BatchProgress&)>;

struct BatchOptions {
  int threads = 0;       ///< Worker threads; 0: one per hardware thread.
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
bool RunBatch(const robot::RobotAsset& robot, const policy::Policy& policy, const std::vector<Scenario>& scenarios,
              const BatchOptions& options, std::vector<EvalResult>* results, std::string* error);

// ---- Speed tracking (Fig. 7) -----------------------------------------------------------

struct SpeedTrackingOptions {
  std::string scenario = "speed_profile";  ///< Built-in name or scenario file (FindScenario).
  /// Cut the scenario to this many seconds (keyframes after it dropped); 0: whole.
  double max_duration = 0;
};

struct SpeedTrackingResult {
  EvalResult run;        ///< The whole run (time series kept), for the Fig. 7 plot.
  double vx_rmse = NAN;  ///< Per-step average against the command after the first 2 s (m/s).
  double vy_rmse = NAN;
};

/// The scenario of the speed-tracking run; false with FindScenario's error.
bool SpeedTrackingScenario(const SpeedTrackingOptions& options, Scenario* out, std::string* error);
SpeedTrackingResult CollectSpeedTracking(EvalResult run);
bool RunSpeedTracking(const robot::RobotAsset& robot, const policy::Policy& policy,
                      const SpeedTrackingOptions& options, const BatchOptions& batch, SpeedTrackingResult* out,
                      std::string* error);

// ---- Limit cycles (Fig. 8) -------------------------------------------------------------

struct LimitCycleOptions {
  double vx = 0.3, vy = 0;  ///< Constant command, heading frame (m/s).
  double duration = 20;     ///< s.
  double skip = 2;          ///< The first seconds (start-up transient) are left out of the portraits.
};

/// One actuated joint's orbit in the (q, qdot) plane after the skipped start.
struct JointCycle {
  std::string joint;
  double q_min = NAN, q_max = NAN;    ///< rad.
  double qd_min = NAN, qd_max = NAN;  ///< rad/s.
  /// Poincare section in the middle of every right-stance step: the standard deviation of
  /// q (rad) and of qdot (rad/s) there. Near zero for a converged limit cycle.
  double section_q_std = NAN, section_qd_std = NAN;
};

struct LimitCycleResult {
  EvalResult run;                 ///< The whole run (time series with joint velocities).
  double skip_s = 0;
  int section_crossings = 0;      ///< Complete right-stance steps after the skip.
  std::vector<JointCycle> joints;  ///< In actuator (MuJoCo) order.
};

Scenario LimitCycleScenario(const LimitCycleOptions& options);
LimitCycleResult CollectLimitCycle(const LimitCycleOptions& options, EvalResult run);
/// One run on the calling thread; `eval` may carry an observer (e.g. a video recorder).
bool RunLimitCycle(const robot::RobotAsset& robot, const policy::Policy& policy, const LimitCycleOptions& options,
                   const EvalOptions& eval, LimitCycleResult* out, std::string* error);

// ---- Push recovery (Figs. 11-12) -------------------------------------------------------

struct PushSweepOptions {
  double vx = 0.3, vy = 0;      ///< Constant command while walking (m/s).
  double settle = 5;            ///< s walking before the push starts.
  double push_duration = 0.1;   ///< s.
  double observe = 5;           ///< s after the push ends that must pass without a fall.
  /// Directions evenly spaced in the heading frame at the push: 0 deg forward, 90 deg to
  /// the left (counterclockwise seen from above).
  int directions = 8;
  std::vector<double> magnitudes = {50, 100, 150, 200, 250, 300, 350, 400, 450, 500};  ///< N, increasing.
  std::string body;             ///< Pushed body; empty: the robot's base (pelvis).
};

/// One cell of the grid: one fresh run with one push.
struct PushCell {
  double direction_deg = 0;
  double magnitude_n = 0;
  double impulse_ns = 0;         ///< magnitude x duration (N s).
  bool survived = false;         ///< Walked to the end of the observation window.
  bool fell_before_push = false;  ///< Fell while settling: the cell says nothing about the push.
  double fall_after_push_s = NAN;  ///< Fall time after the push started; NaN when it survived.
  double vx_rmse = NAN, vy_rmse = NAN;  ///< Of the whole run (m/s).
};

struct PushSweepResult {
  PushSweepOptions options;
  std::vector<double> directions_deg;
  std::vector<std::vector<PushCell>> cells;  ///< [direction][magnitude], in option order.
  Summary baseline;                          ///< The same walk with no push.
  std::string body;                          ///< The body pushed (the base's name by default).
  /// Per direction: the largest impulse survived (N s; 0 when none), and the largest
  /// impulse below which every magnitude of the grid survived (the robust limit; 0 when
  /// the smallest failed). They differ when survival is not monotonic in the force.
  std::vector<double> max_survived_impulse_ns;
  std::vector<double> robust_impulse_ns;
  int survived = 0;                          ///< Cells that survived.
  int cells_total = 0;
};

/// "forward", "forward-left", "left", ... for multiples of 45 deg; else "NNN deg".
std::string DirectionName(double direction_deg);

/// Checks the options (one line naming the field on failure).
bool ValidatePushSweep(const PushSweepOptions& options, std::string* error);
/// The baseline (index 0) and then one run per cell, direction-major.
std::vector<Scenario> PushSweepScenarios(const PushSweepOptions& options);
/// `runs` as PushSweepScenarios ordered them.
PushSweepResult CollectPushSweep(const PushSweepOptions& options, const std::vector<EvalResult>& runs);
bool RunPushSweep(const robot::RobotAsset& robot, const policy::Policy& policy, const PushSweepOptions& options,
                  const BatchOptions& batch, PushSweepResult* out, std::string* error);

// ---- Slopes (VI-B-3) and rough terrain (Fig. 14) ---------------------------------------

/// One walk on one terrain.
struct TerrainRun {
  std::string label;       ///< e.g. "up 5 deg", "rough 0.02 m".
  double parameter = 0;    ///< Signed slope (deg; positive uphill) or rough amplitude (m).
  bool survived = false;
  Summary summary;
  std::vector<StepSample> steps;  ///< For the tracking plots.
};

struct SlopeSuiteOptions {
  /// Signed inclinations (deg): positive uphill along the walking direction, negative
  /// downhill. Default 0, then 1..11 up and 1..11 down.
  std::vector<double> degrees = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, -1, -2, -3, -4, -5, -6, -7, -8, -9, -10, -11};
  double vx = 0.3, vy = 0;  ///< Constant command (m/s), unless `command` is given.
  double duration = 20;     ///< s per slope.
  /// A command profile instead of the constant (e.g. the speed profile's keyframes).
  std::vector<CommandKeyframe> command;
};

struct SlopeSuiteResult {
  SlopeSuiteOptions options;
  std::vector<TerrainRun> runs;  ///< In option order.
  /// The steepest uphill / downhill angle (deg, unsigned) up to which every angle of the
  /// list in that direction (and 0) was walked; 0 when the first one failed.
  double max_up_deg = 0, max_down_deg = 0;
  int survived = 0;
};

bool ValidateSlopeSuite(const SlopeSuiteOptions& options, std::string* error);
std::vector<Scenario> SlopeSuiteScenarios(const SlopeSuiteOptions& options);
SlopeSuiteResult CollectSlopeSuite(const SlopeSuiteOptions& options, const std::vector<EvalResult>& runs);
bool RunSlopeSuite(const robot::RobotAsset& robot, const policy::Policy& policy, const SlopeSuiteOptions& options,
                   const BatchOptions& batch, SlopeSuiteResult* out, std::string* error);

struct RoughSuiteOptions {
  /// Peak height deviation (m); 0 is flat ground, the reference the others compare with.
  std::vector<double> amplitudes = {0, 0.01, 0.02, 0.03, 0.05};
  double wavelength = 0.6;  ///< Bump spacing (m).
  uint64_t seed = 3;        ///< Fixes the bumps (the same for every amplitude).
  double vx = 0.3, vy = 0;  ///< Constant command (m/s), unless `command` is given.
  double duration = 20;     ///< s per terrain.
  std::vector<CommandKeyframe> command;
};

struct RoughSuiteResult {
  RoughSuiteOptions options;
  std::vector<TerrainRun> runs;  ///< In option order.
  int survived = 0;
};

bool ValidateRoughSuite(const RoughSuiteOptions& options, std::string* error);
std::vector<Scenario> RoughSuiteScenarios(const RoughSuiteOptions& options);
RoughSuiteResult CollectRoughSuite(const RoughSuiteOptions& options, const std::vector<EvalResult>& runs);
bool RunRoughSuite(const robot::RobotAsset& robot, const policy::Policy& policy, const RoughSuiteOptions& options,
                   const BatchOptions& batch, RoughSuiteResult* out, std::string* error);

// ---- Command grid ----------------------------------------------------------------------

/// Every command (vx, vy) of a grid, each held constant on flat ground from standing.
struct CommandGridOptions {
  std::vector<double> vx = {-0.3, 0, 0.3, 0.5};  ///< m/s, heading frame; increasing.
  std::vector<double> vy = {-0.2, 0, 0.2};       ///< m/s, left positive; increasing.
  double duration = 20;                          ///< s per cell.
  /// A cell is within tolerance when every tracked per-step average lies within this of
  /// the command on both axes (m/s).
  double tolerance = 0.1;
};

/// The default grid of a planar robot (Rabbit: forward only, 0.1-0.9 m/s in training):
/// vx {0.2, 0.5, 0.8} x vy {0}.
CommandGridOptions PlanarCommandGrid();

/// One cell: one fresh run at one constant command. The errors are the run's Summary's
/// (the per-step averages after the tracking start against the command); NaN when no step
/// was tracked.
struct CommandCell {
  double vx = 0, vy = 0;          ///< The command (m/s).
  bool survived = false;          ///< Walked the whole duration.
  double time_survived_s = 0;
  long steps = 0;
  long tracked_steps = 0;         ///< Per-step samples the errors are over.
  double vx_rmse = NAN, vy_rmse = NAN;            ///< m/s.
  double vx_max_error = NAN, vy_max_error = NAN;  ///< Largest |per-step average - command| (m/s).
  /// Survived, with at least one tracked step, and every one within the tolerance on both axes.
  bool within_tolerance = false;
  control::GaitStats gait;        ///< What ended the steps, step length, clearance, pelvis height.
};

struct CommandGridResult {
  CommandGridOptions options;
  std::vector<std::vector<CommandCell>> cells;  ///< [vx][vy], in option order.
  int cells_total = 0;
  int walked = 0;            ///< Cells survived.
  int within_tolerance = 0;  ///< Cells within tolerance.
  /// The largest vx or vy RMS error over the cells walked (m/s), and its cell's command;
  /// NaN when no walked cell has a tracked step.
  double worst_rmse = NAN;
  double worst_vx = NAN, worst_vy = NAN;
};

/// Checks the options (one line naming the field on failure).
bool ValidateCommandGrid(const CommandGridOptions& options, std::string* error);
/// One run per cell, vx-major: index i * vy.size() + j is (vx[i], vy[j]).
std::vector<Scenario> CommandGridScenarios(const CommandGridOptions& options);
/// `runs` as CommandGridScenarios ordered them.
CommandGridResult CollectCommandGrid(const CommandGridOptions& options, const std::vector<EvalResult>& runs);
bool RunCommandGrid(const robot::RobotAsset& robot, const policy::Policy& policy, const CommandGridOptions& options,
                    const BatchOptions& batch, CommandGridResult* out, std::string* error);

// ---- The learning curve (Fig. 6) -------------------------------------------------------

/// A training run's progress.csv (train/trainer.h): the columns a learning curve needs,
/// one entry per update row. Other columns are ignored.
struct LearningCurve {
  std::string path;
  std::vector<double> update;
  std::vector<double> episodes;
  std::vector<double> sim_steps;
  std::vector<double> wall_seconds;
  std::vector<double> return_mean, return_max, return_min;
  std::vector<double> eval_return;  ///< NaN for updates without evaluation.
};

/// Reads a progress.csv. Fails with "FILE: problem" or "FILE:LINE: problem" when the file
/// is missing, empty, lacks a column (update, episodes, sim_steps, wall_seconds,
/// return_mean, return_max, return_min, eval_return), has a row with the wrong number of
/// fields or a field that is not a number ("nan" is one), or updates that do not increase.
bool ReadLearningCurve(const std::string& path, LearningCurve* out, std::string* error);

/// Where the training progress of the policy file `policy_path` is: the file its metadata
/// names under "progress" (relative to the policy's folder), else `<stem>_progress.csv`
/// next to it (policies/rabbit.json -> policies/rabbit_progress.csv), else progress.csv in
/// the same folder when that is a training run folder (best.json, latest.json). Empty
/// when none exists; `*searched` then lists where it looked.
std::string FindProgressCsv(const std::string& policy_path, std::string* searched);

/// The headline numbers of a learning curve.
struct LearningCurveSummary {
  int updates = 0;
  double episodes = 0, sim_steps = 0, wall_seconds = 0;  ///< At the last update.
  double best_eval_return = NAN;
  double best_eval_update = NAN;
  double final_return_mean = NAN;
};
LearningCurveSummary SummarizeLearningCurve(const LearningCurve& curve);

}  // namespace cascade::eval
