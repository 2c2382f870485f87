// Subcommands that drive a robot with the cascade controller: run, policy.
#include <fmt/core.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <toml++/toml.h>

#include "cascade/control/balance.h"
#include "cascade/control/cascade_controller.h"
#include "cascade/control/gait_statistics.h"
#include "cascade/control/motion_policy.h"
#include "cascade/eval/evaluation.h"
#include "cascade/io/files.h"
#include "cascade/render/video_recorder.h"
#include "cascade/robot/robot_model.h"
#include "cascade/sim/simulation.h"
#include "cascade/train/episode.h"
#include "commands.h"

namespace cascade::app {
namespace {

struct RunArgs {
  std::string robot;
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
  for (const robot::RegulationSwitch& s : robot::kRegulationSwitches) names += std::string(s.name) + ", ";
  return names + "all";
}

bool DisableRegulations(const std::vector<std::string>& names, robot::RegulatorSpec* g, std::string* error) {
  for (const std::string& n : names) {
    bool known = false;
    for (const robot::RegulationSwitch& s : robot::kRegulationSwitches) {
      if (n == "all" || n == s.name) {
        g->*s.enabled = false;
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

}  // namespace

void RegisterRun(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("run", "Walk a robot with the cascade controller and a policy file");
  auto a = std::make_shared<RunArgs>();
  cmd->add_option("--robot", a->robot, "Robot name or folder with robot.toml (default: the policy's robot)");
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
    std::string robot_name = a->robot;
    if (robot_name.empty()) {
      policy::Policy peek;
      if (!policy::LoadPolicyFile(a->policy, &peek, &error)) {
        PrintError(error);
        *exit_code = kError;
        return;
      }
      robot_name = peek.robot;
    }
    robot::RobotAsset asset;
    if (!robot::LoadRobot(robot_name, &asset, &error) ||
        !DisableRegulations(a->disable, &asset.description.regulator, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    policy::Policy policy;
    if (!control::LoadPolicyForRobot(a->policy, asset.description, &policy, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    sim::TerrainSpec terrain;
    if (!a->terrain.empty() && !sim::ParseTerrain(a->terrain, &terrain, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    std::unique_ptr<sim::World> world = sim::World::Create(asset, terrain, &error);
    if (!world) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    sim::SimOptions options = a->randomize >= 0 ? sim::SimOptions::Table5() : sim::SimOptions{};
    options.torque_delay_steps = a->delay;
    sim::Simulation sim(*world, options);
    if (a->randomize >= 0) sim.Randomize(static_cast<uint64_t>(a->randomize));
    sim.ResetToStand(0, 0, 0);

    // `cascade eval --video`'s recorder and overlay (the command, the per-step average).
    std::unique_ptr<VideoObserver> video;
    if (!a->video.empty()) {
      render::VideoOptions video_options;
      video_options.path = a->video;
      video = std::make_unique<VideoObserver>(video_options);
      if (!video->Begin(sim, &error)) {
        PrintError(error);
        *exit_code = kError;
        return;
      }
    }
    PartialFile csv_file;
    std::FILE* csv = nullptr;
    if (!a->csv.empty()) {
      if (csv_file.Open(a->csv, &error)) csv = csv_file.get();
      if (!csv) {
        PrintError(error);
        *exit_code = kError;
        return;
      }
      fmt::print(csv, "t,x,y,z,roll,pitch,yaw,vx,vy,vbar_x,vbar_y,vx_cmd,vy_cmd,heading_cmd,stance,phase,steps,"
                      "grf_left,grf_right,slope_pitch,slope_roll,foot_wz_left,foot_wz_right,foot_vx_left,foot_vx_right,com_x_rel_left,com_x_rel_right,com_y_rel_left,com_y_rel_right");
      for (const auto& act : sim.index().actuators) fmt::print(csv, ",q_{0},qref_{0},u_{0}", act.name);
      fmt::print(csv, "\n");
    }

    control::CascadeController controller(sim, policy);
    controller.SetCommand({a->vx, a->vy, a->heading});
    controller.Reset(sim.Measure());
    const sim::TerrainHeight& ground = sim.world().height();
    control::GaitStatistics gait;
    {
      const sim::Measurements& m0 = sim.Measure();
      gait.Reset(m0, ground(m0.foot[robot::kLeft].position[0], m0.foot[robot::kLeft].position[1]),
                 ground(m0.foot[robot::kRight].position[0], m0.foot[robot::kRight].position[1]));
    }
    std::vector<double> torques(sim.model()->nu);
    const double dt = sim.model()->opt.timestep;
    const long ticks = std::lround(a->seconds / dt);
    bool fell = false;
    double fell_at = 0;
    std::string unstable;  // Why the simulation diverged, if it did.
    sim::Vec3 final_position{};
    double final_yaw = 0;
    // Speed tracking after the first 2 s: per-step averages at each switch.
    double sum_ex2 = 0, sum_ey2 = 0, max_ex = 0, max_ey = 0;
    long samples = 0;
    // When training's early termination (27) would have ended this walk, and why: the
    // first thing to look at when training episodes end early.
    train::RewardInputs reward_inputs;
    train::Termination first_termination = train::Termination::kNone;
    double terminated_at = 0;
    const auto wall0 = std::chrono::steady_clock::now();
    for (long i = 0; i < ticks; ++i) {
      const sim::Measurements& m = sim.Measure();
      if (eval::HasFallen(sim, m.base_position, m.rpy)) {
        fell = true;
        fell_at = m.time;
        break;
      }
      controller.Compute(m, torques.data());
      const control::ControllerStatus& s = controller.status();
      const sim::Vec3& swing_foot = m.foot[s.stance == robot::kRight ? robot::kLeft : robot::kRight].position;
      gait.Tick(s, m, ground(m.base_position[0], m.base_position[1]), ground(swing_foot[0], swing_foot[1]));
      if (first_termination == train::Termination::kNone) {
        train::MeasureRewardInputs(asset.description, m, s,
                                   sim.world().height()(m.base_position[0], m.base_position[1]), a->heading,
                                   &reward_inputs);
        first_termination = train::TerminationCause(asset.description.termination, asset.description.planar,
                                                    reward_inputs);
        terminated_at = m.time;
      }
      if (s.switched && m.time >= 2.0) {
        sum_ex2 += std::pow(s.step_average_x - a->vx, 2);
        sum_ey2 += std::pow(s.step_average_y - a->vy, 2);
        max_ex = std::max(max_ex, std::abs(s.step_average_x - a->vx));
        max_ey = std::max(max_ey, std::abs(s.step_average_y - a->vy));
        ++samples;
      }
      if (csv && i % 20 == 0) {
        fmt::print(csv, "{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{},{},{},{},{:.4f},{},{:.1f},{:.1f},{:.4f},{:.4f}",
                   m.time, m.base_position[0], m.base_position[1], m.base_position[2], m.rpy[0], m.rpy[1], m.rpy[2],
                   m.base_velocity_heading[0], m.base_velocity_heading[1], s.velocity.vbar_x, s.velocity.vbar_y, a->vx,
                   a->vy, a->heading, s.stance == robot::kRight ? "R" : "L", s.phase, s.steps, m.foot[0].grf[2],
                   m.foot[1].grf[2], s.regulation.slope_pitch, s.regulation.slope_roll);
        fmt::print(csv, ",{:.4f},{:.4f},{:.4f},{:.4f}", m.foot[0].angular_velocity[2], m.foot[1].angular_velocity[2],
                   m.foot[0].linear_velocity[0], m.foot[1].linear_velocity[0]);
        {
          // COM relative to each foot, heading frame (where the foot is under the robot).
          const double cy = std::cos(m.rpy[2]), sy = std::sin(m.rpy[2]);
          double rel[2][2];
          for (int f = 0; f < 2; ++f) {
            const double dx = m.com[0] - m.foot[f].position[0], dy = m.com[1] - m.foot[f].position[1];
            rel[f][0] = cy * dx + sy * dy;
            rel[f][1] = -sy * dx + cy * dy;
          }
          fmt::print(csv, ",{:.4f},{:.4f},{:.4f},{:.4f}", rel[0][0], rel[1][0], rel[0][1], rel[1][1]);
        }
        for (size_t k = 0; k < torques.size(); ++k) {
          const auto& act = sim.index().actuators[k];
          fmt::print(csv, ",{:.4f},{:.4f},{:.2f}", m.qpos[act.qpos], controller.reference()[k], torques[k]);
        }
        fmt::print(csv, "\n");
      }
      sim.SetTorques(torques.data());
      sim.Step();
      if (sim.Unstable()) {
        // MuJoCo has reset the state: the run ends at the last state it had (still in m).
        unstable = sim.InstabilityDescription();
        fell = true;
        fell_at = m.time;
        final_position = m.base_position;
        final_yaw = m.rpy[2];
        break;
      }
      if (video) video->AfterStep(sim, controller);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const control::ControllerStatus& s = controller.status();
    if (unstable.empty()) {
      const sim::Measurements& end = sim.Measure();
      final_position = end.base_position;
      final_yaw = end.rpy[2];
    }
    if (csv && !csv_file.Commit(&error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    if (!unstable.empty()) {
      fmt::print("UNSTABLE after {:.4f} s ({} steps): {}\n", fell_at, s.steps, unstable);
    } else if (fell) {
      fmt::print("FELL after {:.2f} s ({} steps)\n", fell_at, s.steps);
    } else {
      fmt::print("walked {:.1f} s: {} steps (mean {:.3f} s), {} policy queries\n", a->seconds, s.steps,
                 s.steps > 1 ? a->seconds / static_cast<double>(s.steps) : 0.0, s.policy_queries);
    }
    fmt::print("gait: {}\n", control::DescribeGait(gait.Result()));
    if (first_termination != train::Termination::kNone) {
      fmt::print("training's early termination (27) would have ended this walk at {:.2f} s: {} (feet distance "
                 "{:.3f} m, height {:.3f} m, roll {:.2f}, pitch {:.2f}, yaw error {:.2f} rad)\n",
                 terminated_at, train::TerminationName(first_termination), reward_inputs.feet_distance,
                 reward_inputs.height, reward_inputs.roll, reward_inputs.pitch, reward_inputs.yaw_error);
    }
    if (samples > 0) {
      fmt::print("per-step average velocity after 2 s: rmse vx {:.3f} m/s, vy {:.3f} m/s; max error vx {:.3f}, "
                 "vy {:.3f} m/s; over {} steps\n",
                 std::sqrt(sum_ex2 / static_cast<double>(samples)), std::sqrt(sum_ey2 / static_cast<double>(samples)),
                 max_ex, max_ey, samples);
    }
    fmt::print("final position ({:.2f}, {:.2f}) m, yaw {:.3f} rad; {:.1f} s wall\n", final_position[0],
               final_position[1], final_yaw, wall);
    if (video && !FinishVideo(video->video())) {
      *exit_code = kError;
      return;
    }
    *exit_code = !unstable.empty() ? kUnstable : fell ? kFailedCheck : kOk;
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
    if (!robot::LoadRobot(*robot_name, &asset, &error)) {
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
    if (!robot::LoadRobot(*init_robot, &asset, &error)) {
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
