// Subcommand eval: run a scenario (built-in or file) with the cascade controller and a
// policy, and write an evaluation folder (summary.json, CSVs, plots, optionally a video).
#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>

#include "cascade/control/cascade_controller.h"
#include "cascade/control/motion_policy.h"
#include "cascade/eval/evaluation.h"
#include "cascade/eval/scenario.h"
#include "cascade/render/video_recorder.h"
#include "cascade/robot/robot_model.h"
#include "commands.h"

namespace cascade::app {
namespace {

struct EvalArgs {
  std::string robot;
  bool no_robot_set = false;
  std::string policy;
  std::string scenario;
  std::string out;
  std::string show;
  bool video = false;
  bool force = false;
  bool list = false;
};

std::string BuiltinList() {
  std::string text;
  for (const eval::BuiltinScenario& b : eval::BuiltinScenarios()) {
    eval::Scenario s;
    std::string error;
    const std::string description = eval::ParseScenario(b.toml, "builtin:" + b.name, b.name, &s, &error)
                                        ? s.description
                                        : "(invalid: " + error + ")";
    text += fmt::format("  {:<18}{}\n", b.name, description);
  }
  return text;
}

std::string Number(double x, const char* unit) {
  return std::isnan(x) ? std::string("n/a") : fmt::format("{:.3f} {}", x, unit);
}

}  // namespace

VideoObserver::VideoObserver(render::VideoOptions options, std::string hint)
    : options_(std::move(options)), hint_(std::move(hint)) {}

bool VideoObserver::OnStart(rollout::Rollout& run, std::string* error) {
  const sim::Simulation& sim = run.sim();
  if (options_.track_body.empty()) options_.track_body = sim.description().base_body;
  video_ = render::VideoRecorder::Open(sim.model(), options_, error);
  if (!video_) *error += hint_;
  return video_ != nullptr;
}

void VideoObserver::OnStep(rollout::Rollout& run) {
  const sim::Simulation& sim = run.sim();
  if (!video_->FrameDue(sim.time())) return;
  std::vector<std::string> lines = {fmt::format("{}  t = {:.2f} s", sim.description().name, sim.time())};
  if (const control::CascadeController* controller = run.walking()) {
    const control::ControllerStatus& s = controller->status();
    const control::VelocityCommand& c = controller->command();
    lines[0] += fmt::format("  step {}  {} stance", s.steps, s.stance == robot::kRight ? "right" : "left");
    lines.push_back(fmt::format("cmd vx {:+.2f} vy {:+.2f} heading {:+.2f}   per-step avg vx {:+.2f} vy {:+.2f}", c.vx,
                                c.vy, c.heading, s.step_average_x, s.step_average_y));
  }
  const sim::Vec3 f = sim.push_force();
  if (f[0] != 0 || f[1] != 0 || f[2] != 0) {
    lines.push_back(fmt::format("PUSH {:.0f} N  ({:+.0f}, {:+.0f}, {:+.0f})", std::hypot(f[0], f[1], f[2]), f[0],
                                f[1], f[2]));
  }
  video_->AddFrame(sim.data(), lines);
}

void RegisterEval(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("eval", "Evaluate a policy on a scenario: summary.json, time series, plots, video");
  auto a = std::make_shared<EvalArgs>();
  cmd->add_option("--policy", a->policy, "Policy file (JSON)");
  cmd->add_option("--scenario", a->scenario,
                  "Built-in scenario name (see --list) or scenario file (TOML; see scenarios/README.md)");
  cmd->add_option("--out", a->out, "Folder to write the evaluation into (created; an earlier one there only with --force)");
  AddPolicyRobotOptions(cmd, &a->robot, &a->no_robot_set);
  cmd->add_flag("--video", a->video, "Also record OUT/video.mp4 (offscreen; no display needed)");
  cmd->add_flag("--force", a->force, "Replace an earlier evaluation in --out (its summary.json, CSVs, plots, video)");
  cmd->add_flag("--list", a->list, "List the built-in scenarios and exit");
  cmd->add_option("--show", a->show, "Print a built-in scenario's TOML (a template for your own) and exit");
  cmd->footer(
      "Writes into OUT: summary.json (robot, scenario, fell, time_survived_s, steps, vx_rmse, vy_rmse, yaw_rmse, ...; "
      "errors of the per-step average velocity at each stance switch after the first 2 s), timeseries.csv (every "
      "10 ms), steps.csv (one row per step), velocity.png, joints.png, base.png, plots.gp and, with --video, "
      "video.mp4.\nExit code: 0 walked the whole scenario, 3 fell, 4 the simulation diverged, 1 bad input.\n\nBuilt-in scenarios:\n" +
      BuiltinList());
  cmd->callback([a, exit_code] {
    *exit_code = kError;
    std::string error;
    if (a->list) {
      fmt::print("{}", BuiltinList());
      *exit_code = kOk;
      return;
    }
    if (!a->show.empty()) {
      for (const eval::BuiltinScenario& b : eval::BuiltinScenarios()) {
        if (b.name == a->show) {
          fmt::print("{}", b.toml);
          *exit_code = kOk;
          return;
        }
      }
      eval::Scenario ignored;
      eval::FindScenario(a->show, &ignored, &error);
      PrintError(error.empty() ? "--show " + a->show + ": not a built-in scenario" : error);
      return;
    }
    if (a->policy.empty() || a->scenario.empty() || a->out.empty()) {
      PrintError("eval needs --policy, --scenario and --out (or --list; see 'cascade eval --help')");
      return;
    }
    if (a->video && !EnsureDisplayForVideo()) return;
    eval::Scenario scenario;
    if (!eval::FindScenario(a->scenario, &scenario, &error)) {
      PrintError(error);
      return;
    }
    robot::RobotAsset asset;
    policy::Policy policy;
    if (!LoadRobotAndPolicy(a->robot, a->no_robot_set, a->policy, &asset, &policy, &error)) {
      PrintError(error);
      return;
    }
    if (!PrepareOutputFolder(a->out, eval::kSummaryFile, a->force, &error)) {
      PrintError(error);
      return;
    }
    std::unique_ptr<VideoObserver> video;
    eval::EvalOptions options;
    options.policy_path = a->policy;
    if (a->video) {
      render::VideoOptions video_options;
      video_options.path = a->out + "/video.mp4";
      video = std::make_unique<VideoObserver>(video_options);
      options.observers = {video.get()};
    }
    const auto wall0 = std::chrono::steady_clock::now();
    eval::EvalResult result;
    if (!eval::RunScenario(asset, policy, scenario, options, &result, &error)) {
      PrintError(error);
      return;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (!eval::WriteEvaluation(result, a->out, &error)) {
      PrintError(error);
      return;
    }
    // Plots are a view of the CSVs: without gnuplot the evaluation still stands.
    const bool plotted = eval::WritePlots(result, a->out, &error);
    if (!plotted) fmt::print(stderr, "cascade: warning: plots not drawn: {}\n", error);
    if (video && !FinishVideo(video->video())) return;
    if (!video) RemoveStaleOutput(a->out + "/video.mp4");

    const eval::Summary& s = result.summary;
    fmt::print("scenario {} ({}), robot {}, {} s\n", s.scenario, s.scenario_source, s.robot, s.duration_s);
    if (!s.unstable.empty()) {
      fmt::print("UNSTABLE after {:.4f} s ({} steps): {}\n", s.time_survived_s, s.steps, s.unstable);
    } else if (s.fell) {
      fmt::print("FELL after {:.2f} s ({} steps)\n", s.time_survived_s, s.steps);
    } else {
      fmt::print("walked {:.1f} s: {} steps (mean {:.3f} s), {} policy queries, {:.2f} m from the start\n",
                 s.time_survived_s, s.steps, s.mean_step_duration_s, s.policy_queries, s.distance_m);
    }
    fmt::print("per-step average velocity after {:.0f} s, over {} steps: rmse vx {}, vy {}, yaw {}; max error vx {}, "
               "vy {}, yaw {}\n",
               s.tracking_start_s, s.tracked_steps, Number(s.vx_rmse, "m/s"), Number(s.vy_rmse, "m/s"),
               Number(s.yaw_rmse, "rad"), Number(s.vx_max_error, "m/s"), Number(s.vy_max_error, "m/s"),
               Number(s.yaw_max_error, "rad"));
    fmt::print("wrote {}/: {}, {}, {}{} ({:.1f} s wall)\n", a->out, eval::kSummaryFile, eval::kTimeseriesFile,
               eval::kStepsFile,
               plotted ? fmt::format(", {}, {}, {}", eval::kVelocityPlot, eval::kJointsPlot, eval::kBasePlot) : "",
               wall);
    *exit_code = !s.unstable.empty() ? kUnstable : s.fell ? kFailedCheck : kOk;
  });
}

}  // namespace cascade::app
