// Subcommands that drive a robot with the cascade controller: run, policy.
#include <fmt/core.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cascade/control/cascade_controller.h"
#include "cascade/control/gait_statistics.h"
#include "cascade/control/motion_policy.h"
#include "cascade/eval/evaluation.h"
#include "cascade/io/files.h"
#include "cascade/render/video_recorder.h"
#include "cascade/robot/robot_model.h"
#include "cascade/rollout/rollout.h"
#include "cascade/sim/simulation.h"
#include "cascade/train/episode.h"
#include "commands.h"

namespace cascade::app {
namespace {

struct RunArgs {
  std::string robot;
  bool no_robot_set = false;
  std::string policy;
  double vx = 0, vy = 0, heading = 0;
  double seconds = 10;
  std::string terrain;
  long long randomize = -1;
  std::vector<std::string> disable;
  std::string csv;
  std::string video;
  int delay = 0;
};

std::string RegulationNames() {
  std::string names;
  for (const control::RegulationEntry& e : control::Regulations()) names += std::string(e.name) + ", ";
  return names + "all";
}

// Switches regulations off as robot.toml's [regulator] switches would, so that whatever the
// run reads (and writes) sees them off.
bool DisableRegulations(const std::vector<std::string>& names, robot::RobotDescription* d, std::string* error) {
  for (const std::string& n : names) {
    bool known = false;
    for (const control::RegulationEntry& e : control::Regulations()) {
      if (n == "all" || n == e.name) {
        d->file.Set(std::string("regulator.") + e.name, false);
        known = true;
      }
    }
    if (!known) {
      *error = "--disable " + n + ": unknown regulation (" + RegulationNames() + ")";
      return false;
    }
  }
  return true;
}

// What `cascade run` adds to a scenario run: when training's early termination (27) would
// first have ended the walk (the first thing to look at when training episodes end
// early), the final yaw, the --csv time series (every 10 ms, with the contact and regulation
// signals a tuner looks at).
class RunWatch final : public rollout::Observer {
 public:
  RunWatch(const robot::RobotDescription& description, double heading)
      : description_(description), termination_(train::TerminationSpecOf(description)), heading_(heading) {}
  void WriteCsvTo(std::FILE* csv) { csv_ = csv; }
  double final_yaw() const { return final_yaw_; }

  bool OnStart(rollout::Rollout& run, std::string* error) override {
    if (csv_) {
      fmt::print(csv_, "t,x,y,z,roll,pitch,yaw,vx,vy,vbar_x,vbar_y,vx_cmd,vy_cmd,heading_cmd,stance,phase,steps,"
                       "grf_left,grf_right,slope_pitch,slope_roll,foot_wz_left,foot_wz_right,foot_vx_left,"
                       "foot_vx_right,com_x_rel_left,com_x_rel_right,com_y_rel_left,com_y_rel_right");
      for (const auto& act : run.sim().index().actuators) fmt::print(csv_, ",q_{0},qref_{0},u_{0}", act.name);
      fmt::print(csv_, "\n");
    }
    (void)error;
    return true;
  }

  void OnTick(rollout::Rollout& run) override {
    const sim::Measurements& m = run.measured();
    const control::CascadeController& controller = *run.walking();
    const control::ControllerStatus& s = controller.status();
    final_yaw_ = m.rpy[2];
    if (first_termination_ == train::Termination::kNone) {
      train::MeasureRewardInputs(description_, m, s, run.sim().world().height()(m.base_position[0], m.base_position[1]),
                                 heading_, &inputs_);
      first_termination_ = train::TerminationCause(termination_, description_.planar, inputs_);
      terminated_at_ = m.time;
    }
    if (csv_ && run.ticks() % 20 == 0) WriteCsvRow(run, m, controller);
  }

  // The yaw at the end, or at the last state an unstable run had (this tick's).
  void OnEnd(rollout::Rollout& run) override {
    if (run.end() != rollout::End::kUnstable) final_yaw_ = rollout::MeasureTrueBase(run.sim()).rpy[2];
  }

  void PrintTermination() const {
    if (first_termination_ == train::Termination::kNone) return;
    fmt::print("training's early termination (27) would have ended this walk at {:.2f} s: {} (feet distance "
               "{:.3f} m, height {:.3f} m, roll {:.2f}, pitch {:.2f}, yaw error {:.2f} rad)\n",
               terminated_at_, train::TerminationName(first_termination_), inputs_.feet_distance, inputs_.height,
               inputs_.roll, inputs_.pitch, inputs_.yaw_error);
  }

 private:
  void WriteCsvRow(const rollout::Rollout& run, const sim::Measurements& m,
                   const control::CascadeController& controller) const {
    const control::ControllerStatus& s = controller.status();
    const control::VelocityCommand& c = controller.target_command();
    fmt::print(csv_, "{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{},{},{},{},{:.4f},{},"
                     "{:.1f},{:.1f},{:.4f},{:.4f}",
               m.time, m.base_position[0], m.base_position[1], m.base_position[2], m.rpy[0], m.rpy[1], m.rpy[2],
               m.base_velocity_heading[0], m.base_velocity_heading[1], s.velocity.vbar_x, s.velocity.vbar_y, c.vx,
               c.vy, c.heading, s.stance == robot::kRight ? "R" : "L", s.phase, s.steps, m.foot[0].grf[2],
               m.foot[1].grf[2], s.regulation.slope_pitch, s.regulation.slope_roll);
    fmt::print(csv_, ",{:.4f},{:.4f},{:.4f},{:.4f}", m.foot[0].angular_velocity[2], m.foot[1].angular_velocity[2],
               m.foot[0].linear_velocity[0], m.foot[1].linear_velocity[0]);
    // COM relative to each foot, heading frame (where the foot is under the robot).
    const double cy = std::cos(m.rpy[2]), sy = std::sin(m.rpy[2]);
    double rel[2][2];
    for (int f = 0; f < 2; ++f) {
      const double dx = m.com[0] - m.foot[f].position[0], dy = m.com[1] - m.foot[f].position[1];
      rel[f][0] = cy * dx + sy * dy;
      rel[f][1] = -sy * dx + cy * dy;
    }
    fmt::print(csv_, ",{:.4f},{:.4f},{:.4f},{:.4f}", rel[0][0], rel[1][0], rel[0][1], rel[1][1]);
    const std::vector<double>& torques = run.torques();
    for (size_t k = 0; k < torques.size(); ++k) {
      const auto& act = run.sim().index().actuators[k];
      fmt::print(csv_, ",{:.4f},{:.4f},{:.2f}", m.qpos[act.qpos], controller.reference()[k], torques[k]);
    }
    fmt::print(csv_, "\n");
  }

  const robot::RobotDescription& description_;
  const train::TerminationSpec termination_;
  double heading_;
  std::FILE* csv_ = nullptr;
  train::RewardInputs inputs_;
  train::Termination first_termination_ = train::Termination::kNone;
  double terminated_at_ = 0;
  double final_yaw_ = 0;
};

}  // namespace

void RegisterRun(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("run", "Walk a robot with the cascade controller and a policy file");
  auto a = std::make_shared<RunArgs>();
  AddPolicyRobotOptions(cmd, &a->robot, &a->no_robot_set);
  cmd->add_option("--policy", a->policy, "Policy file (JSON)")->required();
  cmd->add_option("--vx", a->vx, "Commanded forward velocity v_x^d (m/s)")->capture_default_str()->check(FiniteIn(-5, 5));
  cmd->add_option("--vy", a->vy, "Commanded lateral velocity v_y^d (m/s, left positive)")->capture_default_str()->check(FiniteIn(-5, 5));
  cmd->add_option("--heading", a->heading, "Commanded heading q_phi^d (rad)")->capture_default_str()->check(FiniteIn(-100, 100));
  cmd->add_option("--seconds", a->seconds, "Duration (s)")->capture_default_str()->check(FiniteIn(1e-3, 3600));
  cmd->add_option("--terrain", a->terrain, "flat | slope:DEG[:HEADING] | rough:AMPLITUDE:WAVELENGTH[:SEED]");
  cmd->add_option("--randomize", a->randomize, "Randomize link masses and COMs (Table 5) with this seed");
  cmd->add_option("--delay", a->delay, "Actuator torque delay (simulation steps)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--disable", a->disable,
                  "Switch regulations off: " + RegulationNames())->delimiter(',');
  cmd->add_option("--csv", a->csv, "Write a time series (every 10 ms) to this CSV file");
  cmd->add_option("--video", a->video, "Record an MP4 (offscreen; no display needed)");
  cmd->callback([a, exit_code] {
    std::string error;
    for (const std::string* out : {&a->csv, &a->video}) {
      if (!out->empty() && !io::CheckOutputFile(*out, {a->policy}, true, &error)) {
        PrintError(error);
        *exit_code = kError;
        return;
      }
    }
    if (!a->video.empty() && !EnsureDisplayForVideo()) {
      *exit_code = kError;
      return;
    }
    robot::RobotAsset asset;
    if (!LoadRobotForPolicy(a->robot, a->no_robot_set, a->policy, &asset, &error) ||
        !DisableRegulations(a->disable, &asset.description, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    policy::Policy policy;
    std::string warning;
    if (!control::LoadPolicyForRobot(a->policy, asset.description, &policy, &error, &warning)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    if (!warning.empty()) fmt::print(stderr, "cascade: warning: {}\n", warning);
    // A constant-command scenario: the same path as `cascade eval`.
    eval::Scenario scenario;
    scenario.name = "run";
    scenario.source = "cascade run";
    scenario.duration = a->seconds;
    scenario.command = {{0, a->vx, a->vy, a->heading}};
    if (!a->terrain.empty() && !sim::ParseTerrain(a->terrain, &scenario.terrain, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    scenario.terrain.half_size = 0;  // Sized for the commanded path (eval::TerrainFor).
    // As in a scenario file, a slope without a heading rises along the commanded heading.
    if (scenario.terrain.kind == sim::TerrainSpec::Kind::kSlope && std::count(a->terrain.begin(), a->terrain.end(), ':') < 2) {
      scenario.terrain.slope_heading = a->heading;
    }
    scenario.actuator_delay = a->delay;
    if (a->randomize >= 0) {
      scenario.mismatch.randomize = true;
      scenario.mismatch.randomize_seed = static_cast<uint64_t>(a->randomize);
    }

    RunWatch watch(asset.description, a->heading);
    PartialFile csv_file;
    if (!a->csv.empty()) {
      if (!csv_file.Open(a->csv, &error)) {
        PrintError(error);
        *exit_code = kError;
        return;
      }
      watch.WriteCsvTo(csv_file.get());
    }
    // `cascade eval --video`'s recorder and overlay (the command, the per-step average).
    std::unique_ptr<VideoObserver> video;
    if (!a->video.empty()) {
      render::VideoOptions video_options;
      video_options.path = a->video;
      video = std::make_unique<VideoObserver>(video_options);
    }
    eval::EvalOptions options;
    options.policy_path = a->policy;
    options.record_time_series = false;  // The summary and the step samples are all `run` prints.
    options.observers = {&watch};
    if (video) options.observers.push_back(video.get());
    eval::EvalResult result;
    const auto wall0 = std::chrono::steady_clock::now();
    if (!eval::RunScenario(asset, policy, scenario, options, &result, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (!a->csv.empty() && !csv_file.Commit(&error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    const eval::Summary& s = result.summary;
    if (!s.unstable.empty()) {
      fmt::print("UNSTABLE after {:.4f} s ({} steps): {}\n", s.time_survived_s, s.steps, s.unstable);
    } else if (s.fell) {
      fmt::print("FELL after {:.2f} s ({} steps)\n", s.time_survived_s, s.steps);
    } else {
      fmt::print("walked {:.1f} s: {} steps (mean {:.3f} s), {} policy queries\n", s.duration_s, s.steps,
                 s.gait.mean_step_duration_s, s.policy_queries);
    }
    fmt::print("gait: {}\n", control::DescribeGait(s.gait));
    watch.PrintTermination();
    if (s.tracked_steps > 0) {
      fmt::print("per-step average velocity after {:g} s: rmse vx {:.3f} m/s, vy {:.3f} m/s; max error vx {:.3f}, "
                 "vy {:.3f} m/s; over {} steps\n",
                 s.tracking_start_s, s.vx_rmse, s.vy_rmse, s.vx_max_error, s.vy_max_error, s.tracked_steps);
    }
    fmt::print("final position ({:.2f}, {:.2f}) m, yaw {:.3f} rad; {:.1f} s wall\n", s.final_position[0],
               s.final_position[1], watch.final_yaw(), wall);
    if (video && !FinishVideo(video->video())) {
      *exit_code = kError;
      return;
    }
    *exit_code = !s.unstable.empty() ? kUnstable : s.fell ? kFailedCheck : kOk;
  });
}

void RegisterPolicy(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("policy", "Make or inspect policy files");
  cmd->require_subcommand(1);
  auto* fixed = cmd->add_subcommand("fixed", "Make a fixed (not learned) policy from hand-chosen Bezier coefficients");
  auto robot_name = std::make_shared<std::string>();
  auto coefficients = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto force = std::make_shared<bool>(false);
  fixed->add_option("--robot", *robot_name, "Robot name or folder with robot.toml")->required();
  fixed->add_option("--coefficients", *coefficients,
                    "TOML file: [coefficients] <role> = [a1, a2, a3, a4] for every planned joint")->required();
  fixed->add_option("--out", *out, "Policy file to write (an existing one only with --force)")->required();
  fixed->add_flag("--force", *force, "Replace --out if it exists");
  fixed->callback([robot_name, coefficients, out, force, exit_code] {
    std::string error;
    if (!io::CheckOutputFile(*out, {*coefficients}, *force, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    robot::RobotAsset asset;
    if (!train::LoadCheckedRobot(*robot_name, &asset, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    toml::table t;
    std::error_code ec;
    if (std::filesystem::is_directory(*coefficients, ec)) {
      PrintError(*coefficients + ": is a directory, not a coefficients file");
      *exit_code = kError;
      return;
    }
    try {
      t = toml::parse_file(*coefficients);
    } catch (const toml::parse_error& e) {
      PrintError(fmt::format("{}:{}: {}", *coefficients, e.source().begin.line, e.description()));
      *exit_code = kError;
      return;
    }
    // A key nobody reads is a typo (a misspelt role would otherwise be reported as missing
    // only when the right one is absent, and an extra one never).
    std::vector<std::string> roles;
    for (const robot::PolicyJointSpec& j : asset.description.policy.joints) roles.push_back(j.role);
    const auto unknown = [&](const std::string& key) {
      PrintError(fmt::format("{}: {}: unknown key (the roles of {}: {})", *coefficients, key, asset.description.name,
                             fmt::join(roles, ", ")));
      *exit_code = kError;
    };
    for (const auto& [key, node] : t) {
      if (key.str() != "coefficients") return unknown(std::string(key.str()));
    }
    const toml::table* given = t["coefficients"].as_table();
    for (const auto& [key, node] : given ? *given : toml::table{}) {
      if (std::find(roles.begin(), roles.end(), key.str()) == roles.end()) {
        return unknown("coefficients." + std::string(key.str()));
      }
    }
    std::vector<double> values;
    for (const robot::PolicyJointSpec& j : asset.description.policy.joints) {
      const toml::array* arr = t.at_path("coefficients." + j.role).as_array();
      if (!arr || arr->size() != static_cast<size_t>(control::kFreeCoefficients)) {
        PrintError(fmt::format("{}: coefficients.{}: expected an array of {} numbers", *coefficients, j.role,
                               control::kFreeCoefficients));
        *exit_code = kError;
        return;
      }
      for (const toml::node& n : *arr) values.push_back(n.value<double>().value_or(NAN));
    }
    policy::Policy p;
    if (!control::MakeFixedPolicy(asset.description, values, &p, &error)) {
      PrintError(*coefficients + ": " + error);
      *exit_code = kError;
      return;
    }
    std::string source;
    io::ReadFile(*coefficients, &source, &error);
    nlohmann::json meta = {{"kind", "fixed"}, {"coefficients_file", *coefficients}, {"coefficients_text", source}};
    if (!control::SavePolicy(p, meta, *out, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    fmt::print("wrote fixed policy for {} ({} parameters) to {}\n", p.robot, p.ParameterCount(), *out);
  });
  auto* init = cmd->add_subcommand("init", "Write an untrained policy (zero weights: every output mid-range)");
  auto init_robot = std::make_shared<std::string>();
  auto init_out = std::make_shared<std::string>();
  auto init_force = std::make_shared<bool>(false);
  init->add_option("--robot", *init_robot, "Robot name or folder with robot.toml")->required();
  init->add_option("--out", *init_out, "Policy file to write (an existing one only with --force)")->required();
  init->add_flag("--force", *init_force, "Replace --out if it exists (a trained policy there would be lost)");
  init->callback([init_robot, init_out, init_force, exit_code] {
    std::string error;
    if (!io::CheckOutputFile(*init_out, {}, *init_force, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    robot::RobotAsset asset;
    if (!train::LoadCheckedRobot(*init_robot, &asset, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    const policy::Policy p = control::MakePolicy(asset.description);
    if (!control::SavePolicy(p, {{"kind", "untrained"}}, *init_out, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    fmt::print("wrote untrained policy for {} ({} parameters) to {}\n", p.robot, p.ParameterCount(), *init_out);
  });
  auto* show = cmd->add_subcommand("show", "Print a policy file's structure");
  auto path = std::make_shared<std::string>();
  show->add_option("policy", *path, "Policy file")->required();
  show->callback([path, exit_code] {
    std::string error;
    policy::Policy p;
    if (!policy::LoadPolicyFile(*path, &p, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    fmt::print("robot {}  T_step {} s  features {}  outputs {}  parameters {}\n", p.robot, p.step_duration,
               p.input_count(), p.output_count(), p.ParameterCount());
    std::string layers;
    for (const policy::Layer& l : p.layers) layers += fmt::format(" {}x{}({})", l.outputs, l.inputs, l.relu ? "relu" : "sigmoid");
    fmt::print("layers{}\n", layers);
  });
}

}  // namespace cascade::app
