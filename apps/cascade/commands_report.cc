// Subcommand report: every experiment of the paper's Section VI on one policy (speed
// tracking, limit cycles, push recovery, slopes, rough terrain, the command grid, the
// learning curve), as one self-contained HTML page with report.json and a folder per suite.
#include <fmt/core.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cascade/control/motion_policy.h"
#include "cascade/eval/report.h"
#include "cascade/eval/suites/command_grid.h"
#include "cascade/render/video_recorder.h"
#include "cascade/robot/robot_model.h"
#include "commands.h"

namespace cascade::app {
namespace {

struct ReportArgs {
  std::string policy;
  std::string out;
  std::string robot;
  bool no_robot_set = false;
  std::string progress;
  int threads = 0;
  double vx = 0.3;
  bool quick = false;
  bool no_video = false;
  bool force = false;
  std::vector<std::string> grid_vx, grid_vy;  // As typed; empty: the robot's default grid.
  double grid_seconds = 0;                     // Used when given.
  double grid_tolerance = 0;                   // Used when given.
};

// The speeds of a comma-separated list option (CLI11 splits at the commas).
bool ParseSpeeds(const char* flag, const std::vector<std::string>& fields, std::vector<double>* out,
                 std::string* error) {
  std::vector<double> speeds;
  for (const std::string& field : fields) {
    char* end = nullptr;
    const double v = std::strtod(field.c_str(), &end);
    if (field.empty() || end != field.c_str() + field.size() || !std::isfinite(v)) {
      *error = fmt::format("{} {}: '{}' is not a speed in m/s (expected e.g. -0.3,0,0.3)", flag,
                           fmt::join(fields, ","), field);
      return false;
    }
    speeds.push_back(v);
  }
  *out = std::move(speeds);
  return true;
}

std::string Duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  if (s >= 3600) return fmt::format("{}h{:02}m", s / 3600, (s % 3600) / 60);
  if (s >= 60) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

// The limit-cycle walk's recording for the report: `cascade eval --video`'s recorder and
// overlay, smaller with --quick (a quarter of the pixels and half the frames render ~8x faster).
render::VideoOptions WalkVideoOptions(const std::string& path, bool small) {
  render::VideoOptions options;
  options.path = path;
  if (small) {
    options.width = 640;
    options.height = 360;
    options.fps = 15;
  }
  return options;
}

// "[#####.....] 12/97 runs, 1m05s, ETA 2m10s": one updating line on a terminal, else a
// line at every tenth of the batch (logs, CI).
class BatchPrinter {
 public:
  explicit BatchPrinter(bool tty) : tty_(tty) {}

  void operator()(const eval::BatchProgress& p) {
    const std::string text = fmt::format("{}/{} runs, {} elapsed, ETA {} (last: {})", p.done, p.total,
                                         Duration(p.elapsed_s), Duration(p.eta_s), p.label);
    if (tty_) {
      constexpr int kWidth = 20;
      const int filled = p.total > 0 ? kWidth * p.done / p.total : kWidth;
      fmt::print(stderr, "\r[{}{}] {}\x1b[K", std::string(static_cast<size_t>(filled), '#'),
                 std::string(static_cast<size_t>(kWidth - filled), '.'), text);
      if (p.done == p.total) fmt::print(stderr, "\n");
    } else {
      const int tenth = std::max(1, p.total / 10);
      if (p.done % tenth == 0 || p.done == p.total) fmt::print(stderr, "  {}\n", text);
    }
    std::fflush(stderr);
  }

 private:
  bool tty_;
};

// Every suite's at-a-glance line, as on the page: "push recovery    24/24 pushes survived; ...".
void PrintHeadlines(const eval::Report& report) {
  for (const std::unique_ptr<eval::Suite>& suite : report.suites()) {
    std::string name = suite->title();
    name = name.substr(0, name.find(" ("));  // "Push recovery (Figs. 11-12)" -> "push recovery".
    for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    fmt::print("{:<16} {}\n", name, suite->Glance());
  }
}

}  // namespace

void RegisterReport(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("report", "Run every Section VI experiment on a policy and write one self-contained "
                                           "HTML report (plots, tables, video) plus report.json");
  auto a = std::make_shared<ReportArgs>();
  cmd->add_option("--policy", a->policy, "Policy file (JSON)");
  cmd->add_option("--out", a->out, "Folder to write the report into (created; an earlier report there only with --force)");
  AddPolicyRobotOptions(cmd, &a->robot, &a->no_robot_set);
  cmd->add_option("--threads", a->threads, "Simulation threads (default: one per hardware thread); results do not "
                                           "depend on it")->check(CLI::Range(0, 256));
  cmd->add_option("--vx", a->vx, "Constant forward command (m/s) of the limit cycle, push and terrain walks")
      ->capture_default_str()
      ->check(FiniteIn(-5, 5));
  cmd->add_option("--progress", a->progress, "Training progress.csv for the learning curve (default: the policy "
                                             "metadata's \"progress\", <stem>_progress.csv next to the policy, or a "
                                             "run folder's progress.csv)");
  cmd->add_option("--grid-vx", a->grid_vx, "Forward commands of the command grid (m/s, comma-separated, increasing; "
                                           "default -0.3,0,0.3,0.5, for a planar robot 0.2,0.5,0.8)")
      ->delimiter(',');
  cmd->add_option("--grid-vy", a->grid_vy, "Lateral commands of the command grid (m/s, left positive, comma-separated, "
                                           "increasing; default -0.2,0,0.2, for a planar robot 0)")
      ->delimiter(',');
  cmd->add_option("--grid-seconds", a->grid_seconds, "Seconds walked at each command of the grid (default 20; "
                                                     "--quick 6)");
  cmd->add_option("--grid-tolerance", a->grid_tolerance, "A grid cell is within tolerance when every per-step "
                                                         "average after 2 s is within this of the command on both "
                                                         "axes (m/s; default 0.1)");
  cmd->add_flag("--quick", a->quick, "Shrunk sweeps and short runs (3 forces, slopes 0/5/10 deg, 2 rough terrains, "
                                     "a 2 x 2 command grid, 3-12 s runs; for tests and CI)");
  cmd->add_flag("--no-video", a->no_video, "Do not record walk.mp4 (no display or xvfb-run needed)");
  cmd->add_flag("--force", a->force, "Replace an earlier report in --out");
  cmd->footer(
      "Writes into OUT: report.html (self-contained: PNG plots and the walk video embedded), report.json (every "
      "number), walk.mp4, and one folder per experiment with its CSVs, gnuplot scripts and PNGs: speed_tracking/ "
      "(Fig. 7: the speed_profile scenario), limit_cycle/ (Fig. 8: phase portraits of every actuated joint at a "
      "constant command), push_recovery/ (Figs. 11-12: 8 directions x forces of 0.1 s on the pelvis, survival "
      "grid and largest survived impulse), slopes/ (VI-B-3: 0-11 deg up and down), rough_terrain/ (Fig. 14: speed "
      "tracking on rough ground), command_grid/ (every command of --grid-vx x --grid-vy held for --grid-seconds on "
      "flat ground: walked or fell, rms and largest error of the per-step v_x and v_y after 2 s, cells within "
      "--grid-tolerance), learning_curve/ (Fig. 6, when the policy's training progress.csv is found).\n"
      "A full report of Cassie takes a few minutes on 2 cores; --quick well under a minute.\n"
      "Exit code: 0 report written (whatever the robot did), 1 bad input or a file that cannot be written.");
  cmd->callback([a, cmd, exit_code] {
    *exit_code = kError;
    std::string error;
    if (a->policy.empty() || a->out.empty()) {
      PrintError("report needs --policy and --out (see 'cascade report --help')");
      return;
    }
    if (!std::isfinite(a->vx)) {
      PrintError(fmt::format("--vx {}: must be a finite speed in m/s", a->vx));
      return;
    }
    // The grid as given, checked before any work (the robot's default fills what is not given).
    const bool has_seconds = cmd->count("--grid-seconds") > 0, has_tolerance = cmd->count("--grid-tolerance") > 0;
    eval::CommandGridOptions grid;
    if (has_seconds) grid.duration = a->grid_seconds;
    if (has_tolerance) grid.tolerance = a->grid_tolerance;
    if ((!a->grid_vx.empty() && !ParseSpeeds("--grid-vx", a->grid_vx, &grid.vx, &error)) ||
        (!a->grid_vy.empty() && !ParseSpeeds("--grid-vy", a->grid_vy, &grid.vy, &error)) ||
        !eval::ValidateCommandGrid(grid, &error)) {
      PrintError(error);
      return;
    }
    if (!a->progress.empty() && !std::filesystem::is_regular_file(a->progress)) {
      PrintError("--progress " + a->progress + ": no such file");
      return;
    }
    // Before any work: without a display this re-runs the whole command under xvfb-run.
    if (!a->no_video && !EnsureDisplayForVideo()) return;
    robot::RobotAsset asset;
    policy::Policy policy;
    if (!LoadRobotAndPolicy(a->robot, a->no_robot_set, a->policy, &asset, &policy, &error)) {
      PrintError(error);
      return;
    }
    if (!PrepareOutputFolder(a->out, eval::kReportHtml, a->force, &error)) {
      PrintError(error);
      return;
    }

    eval::ReportConfig config = a->quick ? eval::QuickReportConfig(a->vx) : eval::FullReportConfig(a->vx);
    config.policy_path = a->policy;
    config.progress_csv = a->progress;
    config.robot_set = asset.set;
    eval::Report report(config, asset.description);
    eval::CommandGridSuite& grid_suite = report.Get<eval::CommandGridSuite>();
    eval::CommandGridOptions& report_grid = grid_suite.options();
    if (!a->grid_vx.empty()) report_grid.vx = grid.vx;
    if (!a->grid_vy.empty()) report_grid.vy = grid.vy;
    if (!a->grid_vx.empty() || !a->grid_vy.empty()) {
      // Part of a planar robot's grid may still be its default: say which part.
      grid_suite.note() = !asset.description.planar
                             ? ""
                             : fmt::format("{} is planar; the grid: v_x = {} m/s ({}), v_y = {} m/s ({})",
                                           asset.description.name, fmt::join(report_grid.vx, ", "),
                                           a->grid_vx.empty() ? "the default for a planar robot" : "--grid-vx",
                                           fmt::join(report_grid.vy, ", "),
                                           a->grid_vy.empty() ? "the default for a planar robot" : "--grid-vy");
    }
    if (has_seconds) report_grid.duration = a->grid_seconds;
    if (has_tolerance) report_grid.tolerance = a->grid_tolerance;
    const std::string video_path = a->out + "/" + eval::kWalkVideo;
    std::unique_ptr<VideoObserver> video;
    if (!a->no_video) video = std::make_unique<VideoObserver>(WalkVideoOptions(video_path, a->quick),
                                                               " (pass --no-video to report without the video)");
    BatchPrinter printer(::isatty(STDERR_FILENO) != 0);
    eval::ReportHooks hooks;
    hooks.log = [](const std::string& line) {
      fmt::print(stderr, "{}\n", line);
      std::fflush(stderr);
    };
    hooks.progress = std::ref(printer);
    hooks.walk_observer = video.get();
    fmt::print(stderr, "{} report of {} ({}) into {}\n", a->quick ? "quick" : "full", asset.description.name,
               a->policy, a->out);

    const auto wall0 = std::chrono::steady_clock::now();
    if (!eval::RunReport(asset, policy, a->threads, hooks, &report, &error)) {
      PrintError(error);
      return;
    }
    eval::ReportExtras extras;
    extras.generator = std::string("cascade ") + CASCADE_VERSION;
    if (video) {
      // A video that cannot be encoded leaves the report without it, not without the numbers.
      if (video->video()->Finish(&error)) {
        extras.video_path = video_path;
      } else {
        fmt::print(stderr, "cascade: warning: no video: {}\n", error);
        extras.video_note = error;
      }
    } else {
      extras.video_note = "not recorded (--no-video)";
    }
    if (extras.video_path.empty()) RemoveStaleOutput(video_path);
    fmt::print(stderr, "writing {}/{} and the suite folders...\n", a->out, eval::kReportHtml);
    std::vector<std::string> warnings;
    if (!eval::WriteReport(report, a->out, extras, &warnings, &error)) {
      PrintError(error);
      return;
    }
    for (const std::string& w : warnings) fmt::print(stderr, "cascade: warning: {}\n", w);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

    PrintHeadlines(report);
    const std::string html = a->out + "/" + eval::kReportHtml;
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(html, ec);
    fmt::print("report           {} ({:.1f} MB), {}/{}{} ({} wall)\n", html, static_cast<double>(ec ? 0 : bytes) / 1e6,
               a->out, eval::kReportJson, extras.video_path.empty() ? "" : ", " + extras.video_path, Duration(wall));
    *exit_code = kOk;
  });
}

}  // namespace cascade::app
