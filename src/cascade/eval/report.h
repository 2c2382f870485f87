// The evaluation report (README, "Report"): every suite of suites.h on one policy, written
// as a folder with one self-contained HTML page (plots and the walk video embedded as
// base64 data URIs), report.json with every number, and one sub-folder per suite with
// its CSVs, gnuplot scripts and PNGs:
//
//   report.html  report.json  walk.mp4 (recorded by the caller; see ReportExtras)
//   speed_tracking/  summary.json timeseries.csv steps.csv velocity.png joints.png base.png plots.gp
//   limit_cycle/     the same, plus limit_cycle.csv and phase_portraits.png
//   push_recovery/   push_grid.csv push_limits.csv push_recovery.png plots.gp
//   slopes/          slopes.csv slopes.png plots.gp
//   rough_terrain/   rough_terrain.csv steps_<k>.csv rough_terrain.png plots.gp
//   command_grid/    command_grid.csv command_grid.png plots.gp
//   learning_curve/  progress.csv (a copy) learning_curve.png plots.gp
//
// The content is a function of the robot, the policy and the config: no dates, no wall
// times, no thread counts, so two reports of the same inputs are the same. Rendering
// stays with the caller: the limit-cycle walk takes a rollout::Observer, which the CLI uses
// to record the video.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <functional>
#include <string>
#include <vector>

#include "cascade/eval/suites.h"

namespace cascade::eval {

/// What a report runs. The defaults are the full report (the suites' defaults).
struct ReportConfig {
  std::string policy_path;   ///< Shown in the report; the learning curve is looked up from it.
  std::string progress_csv;  ///< The training progress.csv; empty: FindProgressCsv(policy_path).
  bool quick = false;        ///< Shown in the report (QuickReportConfig sets the smaller sweeps).
  SpeedTrackingOptions speed;
  LimitCycleOptions cycle;
  PushSweepOptions push;
  SlopeSuiteOptions slopes;
  RoughSuiteOptions rough;
  CommandGridOptions grid;
  /// How the grid was chosen when not the default (e.g. a planar robot's grid), shown
  /// with it in the report; empty: the default.
  std::string grid_note;
};

/// The full report's config with a constant command of `vx` m/s for the limit cycle, the
/// pushes and the terrains (the paper walks at 0.3-0.4 m/s).
ReportConfig FullReportConfig(double vx = 0.3);
/// Shrunk sweeps for tests and CI: 3 force magnitudes, slopes 0, +-5, +-10 deg, two rough
/// amplitudes, a 2 x 2 command grid, runs of 3-12 s.
ReportConfig QuickReportConfig(double vx = 0.3);

/// Fits the robot-dependent defaults of a Full/QuickReportConfig to the robot: a planar
/// robot gets PlanarCommandGrid() (in a quick config its lowest and highest v_x only)
/// and a grid_note saying so. Call it before applying explicit options, which win.
void CompleteReportConfig(const robot::RobotDescription& robot, ReportConfig* config);

/// Hooks into a running report (each may be empty or null).
struct ReportHooks {
  std::function<void(const std::string&)> log;  ///< One line per stage ("push recovery: 81 runs ...").
  BatchProgressCallback progress;               ///< The batch of sweep runs.
  rollout::Observer* walk_observer = nullptr;   ///< Watches the limit-cycle walk, on the calling thread.
};

/// Everything a report shows.
struct ReportResults {
  ReportConfig config;
  std::string robot;
  bool planar = false;  ///< The robot moves in its sagittal plane only (Rabbit).
  SpeedTrackingResult speed;
  LimitCycleResult cycle;
  PushSweepResult push;
  SlopeSuiteResult slopes;
  RoughSuiteResult rough;
  CommandGridResult grid;
  bool have_curve = false;
  LearningCurve curve;
  std::string curve_note;  ///< Why there is no learning curve, or a warning about it.
};

/// Runs every suite: the limit-cycle walk on the calling thread (with the observer), then
/// every other run in one batch on `threads` threads (0: all hardware threads). An
/// explicit config.progress_csv that cannot be read is an error; one found next to the
/// policy that cannot be read becomes a note. Fails with one line on invalid options.
bool RunReport(const robot::RobotAsset& robot, const policy::Policy& policy, const ReportConfig& config, int threads,
               const ReportHooks& hooks, ReportResults* out, std::string* error);

/// What the caller adds to the folder.
struct ReportExtras {
  std::string video_path;   ///< The walk video to embed (e.g. FOLDER/walk.mp4); empty: none.
  std::string video_note;   ///< Shown when there is no video.
  std::string generator;    ///< e.g. "cascade 0.1.0", shown at the bottom.
};

/// The files of a report folder.
inline constexpr const char* kReportHtml = "report.html";
inline constexpr const char* kReportJson = "report.json";
inline constexpr const char* kWalkVideo = "walk.mp4";

/// report.json's content: every suite's numbers and settings.
nlohmann::ordered_json ReportJson(const ReportResults& results, const ReportExtras& extras);

/// Writes the report folder (created if missing; its files are replaced), every file
/// atomically. Plots that cannot be drawn (no gnuplot) are warnings, and the page says so;
/// a file that cannot be written is an error.
bool WriteReport(const ReportResults& results, const std::string& folder, const ReportExtras& extras,
                 std::vector<std::string>* warnings, std::string* error);

}  // namespace cascade::eval
