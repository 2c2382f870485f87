// Running a scenario with the cascade controller and measuring it (README, "Evaluating a policy"): one
// call from a robot, a policy and a Scenario to an EvalResult (summary, a time series and
// one sample per walking step), and writers for the evaluation folder (summary.json,
// timeseries.csv, steps.csv, PNG plots). No CLI or rendering types: a video recorder, a
// report over many scenarios or a push sweep watch or call a run through this header.
#pragma once

#include <map>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "cascade/control/cascade_controller.h"
#include "cascade/control/gait_statistics.h"
#include "cascade/eval/scenario.h"
#include "cascade/robot/robot_model.h"
#include "cascade/rollout/rollout.h"
#include "cascade/sim/simulation.h"

namespace cascade::eval {

/// One row of the time series. The robot's state is the true one (the controller reads
/// it with the scenario's sensor noise); velocities are in the heading frame of the true yaw.
struct Sample {
  double t = 0;                  ///< s.
  sim::Vec3 position{};          ///< Base body, world (m).
  sim::Vec3 rpy{};               ///< Base roll, pitch, yaw (rad).
  sim::Vec3 velocity{};          ///< Base velocity, heading frame (m/s).
  double vbar_x = 0, vbar_y = 0;    ///< The controller's average velocity vbar (m/s).
  double step_vx = 0, step_vy = 0;  ///< Per-step average at the last step switch (m/s).
  control::VelocityCommand command;  ///< The command at t.
  robot::Side stance = robot::kRight;
  double phase = 0;              ///< tau of the current step.
  long steps = 0;                ///< Steps completed (stance switches) so far.
  sim::Vec3 push_force{};        ///< Push force applied now, world (N).
  std::vector<double> q;         ///< Per actuator (MuJoCo order): joint angle (rad).
  std::vector<double> qd;        ///< Joint velocity (rad/s), for phase portraits; not in timeseries.csv.
  std::vector<double> q_ref;     ///< Regulated reference (rad); NaN where torque-regulated.
  std::vector<double> torque;    ///< Commanded joint-side torque (N m).
};

/// One stance switch: the per-step average velocity against the command at that moment.
struct StepSample {
  double t = 0;                     ///< s.
  long step = 0;                    ///< 1 for the first switch.
  double vx = 0, vy = 0;            ///< Per-step average velocity, heading frame (m/s).
  control::VelocityCommand command;
  double yaw = 0;                   ///< True base yaw (rad).
  double yaw_error = 0;             ///< yaw - commanded heading, wrapped to [-pi, pi] (rad).
  bool tracked = false;             ///< After the tracking start: counts in the errors.
};

/// The numbers an evaluation is judged by. Errors are NaN when no step switched after the
/// tracking start (e.g. a fall in the first 2 s).
struct Summary {
  std::string robot;
  /// robot.toml values the robot ran with on top of its file (RobotAsset::set: the
  /// robot_set its policy was trained with); written only when there are any.
  std::map<std::string, double> robot_set;
  std::string scenario;
  std::string scenario_source;
  std::string policy;              ///< EvalOptions::policy_path.
  double duration_s = 0;           ///< The scenario's duration.
  bool fell = false;
  /// Why the simulation diverged (sim::Simulation::InstabilityDescription), empty when it
  /// did not. Such a run ends there and counts as fell; time_survived_s and final_position
  /// are those of the last state before the failing step (MuJoCo resets the state).
  std::string unstable;
  double time_survived_s = 0;      ///< The fall time, or the duration (to 1 us).
  long steps = 0;                  ///< Walking steps completed (stance switches).
  long policy_queries = 0;
  long tracked_steps = 0;          ///< Step samples after the tracking start.
  double tracking_start_s = 0;
  double vx_rmse = 0, vy_rmse = 0, yaw_rmse = 0;  ///< m/s, m/s, rad.
  double vx_max_error = 0, vy_max_error = 0, yaw_max_error = 0;
  double mean_step_duration_s = 0;  ///< Over the completed steps.
  sim::Vec3 final_position{};       ///< Base, world (m).
  double distance_m = 0;            ///< Horizontal distance of the base from its start.
  int pushes = 0;                   ///< Pushes that started.
  std::string terrain;              ///< sim::DescribeTerrain of the compiled terrain.
  control::GaitStats gait;          ///< What ended the steps, clearance, pelvis height.
};

/// The tracking numbers of `*summary` from a run's step samples: tracked_steps, and the
/// RMS and largest errors of v_x, v_y (against the command) and yaw (yaw_error) over the
/// samples marked tracked; the errors are NaN when none is. RunScenario fills a Summary
/// with this; the suites read those fields rather than computing their own.
void SummarizeTracking(const std::vector<StepSample>& steps, Summary* summary);

/// Everything one run produced.
struct EvalResult {
  Summary summary;
  Scenario scenario;                ///< As run (terrain with its resolved size).
  std::vector<std::string> joints;  ///< Actuator names, the order of Sample's vectors.
  std::vector<Sample> samples;      ///< Every sample_period, and the final (or fall) state.
  std::vector<StepSample> step_samples;
};

struct EvalOptions {
  double sample_period = 0.01;   ///< Time series spacing (s).
  double tracking_start = 2.0;   ///< Step samples before this time (s) do not count in the errors.
  std::string policy_path;       ///< Recorded in the summary.
  /// Keep EvalResult::samples (the time series). Off for a caller that needs only the
  /// summary and the step samples (`cascade run`): an hour's run keeps no 100 Hz series.
  bool record_time_series = true;
  /// Watch the run after the scenario's own recording (a video, a CSV), in this order; not
  /// owned. Their Rollout::walking() is the scenario's cascade controller.
  std::vector<rollout::Observer*> observers;
};

/// Runs `scenario` with the cascade controller from the robot's standing keyframe (facing
/// the initial commanded heading) until the duration ends or the robot falls
/// (rollout::HasFallen, checked on the true state at the start of every tick). `policy`
/// must fit the robot (control::LoadPolicyForRobot). Fails, with one line, only when the
/// scenario cannot be set up (terrain, a push body the robot lacks, the observer).
/// Deterministic: the same inputs give the same result.
bool RunScenario(const robot::RobotAsset& robot, const policy::Policy& policy, const Scenario& scenario,
                 const EvalOptions& options, EvalResult* result, std::string* error);

/// The gait statistics as summary.json's "gait" object (NaN as null).
nlohmann::ordered_json GaitJson(const control::GaitStats& gait);

/// summary.json's content: the Summary's fields, in declaration order, plus the scenario as run.
nlohmann::ordered_json SummaryJson(const EvalResult& result);
/// timeseries.csv: a header row, then one row per Sample. Columns: t, x, y, z, roll,
/// pitch, yaw, vx, vy, vz, vbar_x, vbar_y, step_vx, step_vy, vx_cmd, vy_cmd, heading_cmd,
/// stance (L/R), phase, steps, push_fx, push_fy, push_fz, then per actuator q_NAME,
/// qref_NAME, u_NAME.
std::string TimeseriesCsv(const EvalResult& result);
/// steps.csv: one row per StepSample. Columns: t, step, vx, vy, vx_cmd, vy_cmd,
/// heading_cmd, yaw, yaw_error, tracked (0/1).
std::string StepsCsv(const EvalResult& result);

/// The files an evaluation folder holds.
inline constexpr const char* kSummaryFile = "summary.json";
inline constexpr const char* kTimeseriesFile = "timeseries.csv";
inline constexpr const char* kStepsFile = "steps.csv";
inline constexpr const char* kPlotScriptFile = "plots.gp";
inline constexpr const char* kVelocityPlot = "velocity.png";
inline constexpr const char* kJointsPlot = "joints.png";
inline constexpr const char* kBasePlot = "base.png";

/// Writes summary.json, timeseries.csv and steps.csv into `folder` (created if missing),
/// each atomically.
bool WriteEvaluation(const EvalResult& result, const std::string& folder, std::string* error);

/// Writes plots.gp into `folder` (next to the CSVs WriteEvaluation wrote) and draws
/// velocity.png (commanded vs per-step average v_x, v_y: Fig. 7), joints.png (every
/// actuated joint's angle and reference) and base.png (height, roll, pitch, yaw against
/// the commanded heading) with gnuplot.
bool WritePlots(const EvalResult& result, const std::string& folder, std::string* error);

}  // namespace cascade::eval
