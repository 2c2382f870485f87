// cascade render: a policy walking, recorded to an MP4 offscreen (no display needed).
#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "cascade/control/cascade_controller.h"
#include "cascade/control/motion_policy.h"
#include "cascade/eval/evaluation.h"
#include "cascade/eval/scenario.h"
#include "cascade/io/files.h"
#include "cascade/render/video_recorder.h"
#include "cascade/robot/robot_model.h"
#include "cascade/sim/simulation.h"
#include "cascade/sim/terrain.h"
#include "commands.h"

namespace cascade::app {
namespace {

struct RenderArgs {
  std::string robot;
  bool no_robot_set = false;
  std::string policy;
  std::string scenario;
  std::string out;
  double vx = 0, vy = 0, heading = 0;
  double seconds = 10;
  int width = 960, height = 540;
  double fps = 30;
};

}  // namespace

void RegisterRender(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("render", "Render a policy walking to an MP4 (offscreen; no display needed)");
  auto a = std::make_shared<RenderArgs>();
  cmd->add_option("--policy", a->policy, "Policy file (JSON)")->required();
  cmd->add_option("--out", a->out, "MP4 file to write (replaced atomically at the end)")->required();
  cmd->add_option("--scenario", a->scenario,
                  "Built-in scenario name (see 'cascade eval --list') or scenario file (TOML); its pushes, terrain, "
                  "noise and command profile apply. Without it: a constant command for --seconds");
  AddPolicyRobotOptions(cmd, &a->robot, &a->no_robot_set);
  auto* vx = cmd->add_option("--vx", a->vx, "Constant v_x^d (m/s)")->capture_default_str()->check(FiniteIn(-5, 5));
  auto* vy = cmd->add_option("--vy", a->vy, "Constant v_y^d (m/s, left positive)")->capture_default_str()->check(FiniteIn(-5, 5));
  auto* heading = cmd->add_option("--heading", a->heading, "Constant heading q_phi^d (rad)")->capture_default_str()->check(FiniteIn(-100, 100));
  auto* seconds =
      cmd->add_option("--seconds", a->seconds, "Duration (s)")->capture_default_str()->check(FiniteIn(1e-3, 600));
  cmd->add_option("--width", a->width, "Frame width (pixels, even)")->capture_default_str();
  cmd->add_option("--height", a->height, "Frame height (pixels, even)")->capture_default_str();
  cmd->add_option("--fps", a->fps, "Frame rate")->capture_default_str()->check(FiniteIn(1, 240));
  cmd->footer("Exit code: 0 walked to the end, 3 fell (the video shows the fall), 1 bad input.");
  cmd->callback([a, exit_code, vx, vy, heading, seconds] {
    *exit_code = kError;
    std::string error;
    // Everything checkable is checked before EnsureDisplayForVideo, which may re-run the
    // whole process under xvfb-run: bad input fails fast and without Xvfb.
    if (!io::CheckOutputFile(a->out, {a->policy}, true, &error)) {
      PrintError(error);
      return;
    }
    eval::Scenario scenario;
    if (!a->scenario.empty()) {
      if (vx->count() + vy->count() + heading->count() + seconds->count() > 0) {
        PrintError("render: --vx, --vy, --heading and --seconds give a constant command; with --scenario the "
                   "scenario's command and duration apply");
        return;
      }
      if (!eval::FindScenario(a->scenario, &scenario, &error)) {
        PrintError(error);
        return;
      }
    } else {
      scenario.name = "constant";
      scenario.source = "command line";
      scenario.description = fmt::format("constant command vx {} vy {} heading {}", a->vx, a->vy, a->heading);
      scenario.duration = a->seconds;
      scenario.command = {{.t = 0, .vx = a->vx, .vy = a->vy, .heading = a->heading}};
    }
    robot::RobotAsset asset;
    policy::Policy policy;
    if (!LoadRobotAndPolicy(a->robot, a->no_robot_set, a->policy, &asset, &policy, &error)) {
      PrintError(error);
      return;
    }
    if (!EnsureDisplayForVideo()) return;

    // The same recording path as `cascade eval --video`: RunScenario's observer. The
    // recorder encodes into OUT.part and renames it onto OUT only in Finish().
    render::VideoOptions video_options;
    video_options.path = a->out;
    video_options.width = a->width;
    video_options.height = a->height;
    video_options.fps = a->fps;
    VideoObserver video(video_options);
    eval::EvalOptions options;
    options.policy_path = a->policy;
    options.observers = {&video};
    eval::EvalResult result;
    if (!eval::RunScenario(asset, policy, scenario, options, &result, &error)) {
      PrintError(error);
      return;
    }
    if (!FinishVideo(video.video())) return;
    const eval::Summary& s = result.summary;
    if (s.fell) {
      fmt::print("FELL after {:.2f} s ({} steps)\n", s.time_survived_s, s.steps);
      *exit_code = kFailedCheck;
      return;
    }
    fmt::print("walked {:.1f} s ({}): {} steps, {:.2f} m from the start\n", s.time_survived_s, scenario.name, s.steps,
               s.distance_m);
    *exit_code = kOk;
  });
}

}  // namespace cascade::app
