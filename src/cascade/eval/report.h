// The evaluation report (README, "Report"): every suite of the registry
// (suites/registry.h) on one policy, written as a folder with one self-contained HTML page
// (plots and the walk video embedded as base64 data URIs), report.json with every number,
// and one sub-folder per suite with its CSVs, gnuplot scripts and PNGs:
//
//   report.html  report.json  walk.mp4 (recorded by the caller; see ReportExtras)
//   speed_tracking/  summary.json timeseries.csv steps.csv velocity.png joints.png base.png plots.gp
//   limit_cycle/     the same, plus limit_cycle.csv and phase_portraits.png
//   push_recovery/   push_grid.csv push_limits.csv push_recovery.png plots.gp
//   slopes/          slopes.csv slopes.png plots.gp
//   rough_terrain/   rough_terrain.csv steps_<k>.csv rough_terrain.png plots.gp
//   command_grid/    command_grid.csv command_grid.png plots.gp
//   learning_curve/  learning_curve.csv learning_curve.png plots.gp
//
// The suites own their experiments, numbers and sections (suite.h); this file keeps the
// page skeleton: the header, the "At a glance" table, the contents, the video and the
// list of files. The content is a function of the robot, the policy and the config: no
// dates, no wall times, no thread counts, so two reports of the same inputs are the same.
// Rendering stays with the caller: the watched suite's walk takes a rollout::Observer,
// which the CLI uses to record the video.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "cascade/eval/batch.h"
#include "cascade/eval/suite.h"

namespace cascade::eval {

/// What a report runs, beyond each suite's own options.
struct ReportConfig {
  std::string policy_path;   ///< Shown in the report; the learning curve is looked up from it.
  std::string progress_csv;  ///< The training progress.csv; empty: FindProgressCsv(policy_path).
  bool quick = false;        ///< Shrunk sweeps and short runs (tests, CI), shown in the report.
  double vx = 0.3;           ///< The constant command of the limit cycle, the pushes and the terrains (m/s).
  /// robot.toml values the robot runs with on top of its file (the robot_set the policy
  /// was trained with), shown in the report when there are any.
  std::map<std::string, double> robot_set;
};

/// The full report at a constant command of `vx` m/s (the paper walks at 0.3-0.4 m/s).
ReportConfig FullReportConfig(double vx = 0.3);
/// Shrunk sweeps for tests and CI: 3 force magnitudes, slopes 0, +-5, +-10 deg, two rough
/// amplitudes, a 2 x 2 command grid, runs of 3-12 s.
ReportConfig QuickReportConfig(double vx = 0.3);

/// A report: its config and its suites, each holding its options (the registry's
/// defaults for the config and the robot, adjustable before RunReport) and then its results.
class Report {
 public:
  Report(const ReportConfig& config, const robot::RobotDescription& robot);

  const ReportConfig& config() const { return config_; }
  const std::string& robot() const { return robot_; }
  bool planar() const { return planar_; }
  const std::vector<std::unique_ptr<Suite>>& suites() const { return suites_; }
  /// Adds a suite after the registry's (e.g. a library user's own experiment).
  void Add(std::unique_ptr<Suite> suite) { suites_.push_back(std::move(suite)); }

  /// The suite of type S; a report without one is a programming error (aborts).
  template <class S>
  S& Get() {
    for (const std::unique_ptr<Suite>& s : suites_) {
      if (auto* found = dynamic_cast<S*>(s.get())) return *found;
    }
    std::fprintf(stderr, "cascade: internal error: the report has no such suite\n");
    std::abort();
  }
  template <class S>
  const S& Get() const {
    return const_cast<Report*>(this)->Get<S>();
  }

 private:
  ReportConfig config_;
  std::string robot_;
  bool planar_ = false;
  std::vector<std::unique_ptr<Suite>> suites_;
};

/// Hooks into a running report (each may be empty or null).
struct ReportHooks {
  std::function<void(const std::string&)> log;  ///< One line per stage ("sweeps: 81 push runs ...").
  BatchProgressCallback progress;               ///< The batch of sweep runs.
  rollout::Observer* walk_observer = nullptr;   ///< Watches the watched suite's walk, on the calling thread.
};

/// Prepares every suite (options checked, inputs read) before the first simulation, runs
/// the watched suites' walks on the calling thread (with the observer), then every other
/// run in one batch on `threads` threads (0: all hardware threads), and collects each
/// suite's results. Fails with one line on invalid options or an unreadable explicit
/// progress.csv.
bool RunReport(const robot::RobotAsset& robot, const policy::Policy& policy, int threads, const ReportHooks& hooks,
               Report* report, std::string* error);

/// What the caller adds to the folder.
struct ReportExtras {
  std::string video_path;  ///< The walk video to embed (e.g. FOLDER/walk.mp4); empty: none.
  std::string video_note;  ///< Shown when there is no video.
  std::string generator;   ///< e.g. "cascade 0.1.0", shown at the bottom.
};

/// The files of a report folder.
inline constexpr const char* kReportHtml = "report.html";
inline constexpr const char* kReportJson = "report.json";
inline constexpr const char* kWalkVideo = "walk.mp4";

/// report.json's content: the report's settings and every suite's entry.
nlohmann::ordered_json ReportJson(const Report& report, const ReportExtras& extras);

/// Writes the report folder (created if missing; its files are replaced), every file
/// atomically. Plots that cannot be drawn (no gnuplot) are warnings, and the page says so;
/// a file that cannot be written is an error.
bool WriteReport(const Report& report, const std::string& folder, const ReportExtras& extras,
                 std::vector<std::string>* warnings, std::string* error);

}  // namespace cascade::eval
