// Subcommands about a robot on its own: info, stand, pool.
#include <fmt/core.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cascade/control/balance.h"
#include "cascade/control/motion_policy.h"
#include "cascade/control/regulator.h"
#include "cascade/io/files.h"
#include "cascade/math/angle.h"
#include "cascade/mj/handles.h"
#include "cascade/parallel/cluster.h"
#include "cascade/render/display.h"
#include "cascade/render/video_recorder.h"
#include "cascade/robot/robot_model.h"
#include "cascade/rollout/pool.h"
#include "cascade/rollout/rollout.h"
#include "cascade/sim/simulation.h"
#include "cascade/train/episode.h"
#include "cascade/train/train_config.h"
#include "commands.h"

namespace cascade::app {

bool PrepareOutputFolder(const std::string& out, const char* marker, bool force, std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path earlier = fs::path(out) / marker;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) {
    *error = out + ": exists and is not a folder";
    return false;
  }
  if (!force && fs::exists(earlier, ec)) {
    *error = out + ": holds an earlier run's output (" + marker + "): pass --force to replace it, or choose another --out";
    return false;
  }
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out, ec)) {
    *error = out + ": cannot create the folder" + (ec ? " (" + ec.message() + ")" : std::string());
    return false;
  }
  // What an earlier run killed in the middle of a write left behind.
  const int removed = io::RemoveDeadTemporaries(out, true);
  if (removed > 0) {
    fmt::print(stderr, "cascade: removed {} temporar{} an interrupted earlier run left in {}\n", removed,
               removed == 1 ? "y" : "ies", out);
  }
  return true;
}

void RemoveStaleOutput(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec) && std::filesystem::remove(path, ec)) {
    fmt::print(stderr, "cascade: removed {}: an earlier run's, not this one's\n", path);
  }
}

void PrintError(const std::string& message) { fmt::print(stderr, "cascade: error: {}\n", message); }

PartialFile::~PartialFile() {
  if (file_) {
    std::fclose(file_);
    std::remove((path_ + ".part").c_str());
  }
}

bool PartialFile::Open(const std::string& path, std::string* error) {
  path_ = path;
  file_ = std::fopen((path + ".part").c_str(), "w");
  if (!file_) *error = path + ": cannot write (" + std::strerror(errno) + ")";
  return file_ != nullptr;
}

bool PartialFile::Commit(std::string* error) {
  const std::string part = path_ + ".part";
  const bool written = std::fflush(file_) == 0 && !std::ferror(file_);
  const int saved = errno;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!written || !closed || std::rename(part.c_str(), path_.c_str()) != 0) {
    *error = path_ + ": write failed (" + std::strerror(written ? errno : saved) + "); the old file, if any, is kept";
    std::remove(part.c_str());
    return false;
  }
  return true;
}

CLI::Validator FiniteIn(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value)) return "not a number: " + text;
        if (!std::isfinite(value)) return "must be a finite number (got " + text + ")";
        if (value < lo || value > hi) return fmt::format("must be in [{:g}, {:g}] (got {})", lo, hi, text);
        return std::string();
      },
      fmt::format("in [{:g}, {:g}]", lo, hi));
}

void AddPolicyRobotOptions(CLI::App* cmd, std::string* robot, bool* no_robot_set) {
  cmd->add_option("--robot", *robot, "Robot name or folder with robot.toml (default: the policy's robot)");
  cmd->add_flag("--no-robot-set", *no_robot_set,
                "Load the robot with its robot.toml values, not with the robot_set the policy was trained with "
                "(its recorded config's [robot_set])");
}

namespace {

// The robot for a policy: `robot` its name or folder, `run_folder` whether that is the
// copy in the policy's run folder; `robot_set` the [robot_set] of its recorded config
// (empty: none; a config that cannot be read is an error unless `no_robot_set`).
bool RobotForPolicy(const std::string& robot_arg, const std::string& policy_path, bool no_robot_set, std::string* robot,
                    bool* run_folder, std::map<std::string, double>* robot_set, std::string* error) {
  policy::Policy peek;
  if (!policy::LoadPolicyFile(policy_path, &peek, error)) return false;
  robot_set->clear();
  *run_folder = false;
  if (!train::ReadPolicyRobotSet(policy_path, robot_set, error)) {
    if (!no_robot_set) {
      *error += " (--no-robot-set runs the policy on robot.toml's own values)";
      return false;
    }
    robot_set->clear();
  }
  if (!robot_arg.empty()) {
    *robot = robot_arg;
    return true;
  }
  *robot = peek.robot;
  // A policy in a training run folder runs on the run's own copy of its robot, so a robot
  // brought from anywhere needs no --robot (and an edited models/ changes nothing).
  const std::filesystem::path folder = std::filesystem::path(policy_path).parent_path();
  const std::filesystem::path copy = (folder.empty() ? std::filesystem::path(".") : folder) / "robot.toml";
  std::error_code ec;
  robot::RobotDescription description;
  std::string ignored;
  if (std::filesystem::is_regular_file(copy, ec) && robot::ReadDescription(copy.string(), &description, &ignored) &&
      description.name == peek.robot) {
    *robot = copy.parent_path().string();
    *run_folder = true;
  }
  return true;
}

std::string ListValues(const std::map<std::string, double>& set) {
  std::vector<std::string> values;
  for (const auto& [key, value] : set) values.push_back(fmt::format("{} = {}", key, value));
  return fmt::format("{}", fmt::join(values, ", "));
}

}  // namespace

bool LoadRobotForPolicy(const std::string& robot_arg, bool no_robot_set, const std::string& policy_path,
                        robot::RobotAsset* asset, std::string* error) {
  std::string robot_name;
  bool run_folder = false;
  std::map<std::string, double> set;
  if (!RobotForPolicy(robot_arg, policy_path, no_robot_set, &robot_name, &run_folder, &set, error)) return false;
  if (no_robot_set && run_folder && !set.empty()) {
    fmt::print(stderr,
               "cascade: --no-robot-set: {} is the run folder's copy of the robot, whose robot.toml has the "
               "robot_set the run trained with ({}); name another robot with --robot\n",
               robot_name, ListValues(set));
  } else if (no_robot_set && !set.empty()) {
    fmt::print(stderr,
               "cascade: --no-robot-set: {} runs with its robot.toml values, not with the robot_set {} was "
               "trained with ({})\n",
               robot_name, policy_path, ListValues(set));
  }
  if (no_robot_set) set.clear();
  // The policy runs on the robot it was trained on, whatever robot.toml says: and says so.
  if (!train::LoadCheckedRobot(robot_name, set, asset, error)) {
    if (!set.empty()) {
      *error += fmt::format(
          ": the robot_set {} was trained with ({}); --no-robot-set runs it on robot.toml's own "
          "values",
          policy_path, ListValues(set));
    }
    return false;
  }
  if (!set.empty()) {
    fmt::print(stderr, "cascade: {} was trained with robot_set {}; {} runs with them\n", policy_path, ListValues(set),
               robot_name);
  }
  return true;
}

bool LoadRobotAndPolicy(const std::string& robot_arg, bool no_robot_set, const std::string& policy_path,
                        robot::RobotAsset* asset, policy::Policy* policy, std::string* error) {
  std::string warning;
  if (!LoadRobotForPolicy(robot_arg, no_robot_set, policy_path, asset, error) ||
      !control::LoadPolicyForRobot(policy_path, asset->description, policy, error, &warning)) {
    return false;
  }
  if (!warning.empty()) fmt::print(stderr, "cascade: warning: {}\n", warning);
  return true;
}

namespace {
int g_argc = 0;
char** g_argv = nullptr;
}  // namespace

void SetCommandLine(int argc, char** argv) {
  g_argc = argc;
  g_argv = argv;
}

std::string CommandLineText() {
  std::string text;
  for (int i = 0; i < g_argc; ++i) {
    const std::string arg = g_argv[i];
    const bool plain = !arg.empty() && arg.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                                             "0123456789_./=:,+-@%") == std::string::npos;
    std::string quoted = "'";
    for (const char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    text += (i > 0 ? " " : "") + (plain ? arg : quoted + "'");
  }
  return text;
}

bool EnsureDisplayForVideo() {
  // Rank 0 of an MPI job cannot re-run itself under xvfb-run: the new process is not a
  // member of the job.
  if (parallel::Cluster::size() > 1 && !std::getenv("DISPLAY")) {
    PrintError("under mpirun the video needs a display on rank 0's machine: run 'xvfb-run -a mpirun ...', or pass "
               "--no-video");
    return false;
  }
  return render::EnsureDisplay(g_argc, g_argv);
}

std::unique_ptr<render::VideoRecorder> OpenVideo(const mjModel* model, const std::string& path,
                                                 const std::string& track_body, std::string* error) {
  render::VideoOptions options;
  options.path = path;
  options.track_body = track_body;
  return render::VideoRecorder::Open(model, options, error);
}

std::unique_ptr<render::VideoRecorder> OpenVideo(const mjModel* model, const std::string& path,
                                                 const std::string& track_body) {
  std::string error;
  std::unique_ptr<render::VideoRecorder> video = OpenVideo(model, path, track_body, &error);
  if (!video) PrintError(error);
  return video;
}

bool FinishVideo(render::VideoRecorder* video) {
  std::string error;
  if (!video->Finish(&error)) {
    PrintError(error);
    return false;
  }
  fmt::print("video: {} ({} frames)\n", video->options().path, video->frame_count());
  return true;
}

namespace {

using math::kPi;

std::string RoleList(const robot::SideJoints& s) {
  std::string out;
  auto add = [&](const char* role, const std::string& name) {
    if (!name.empty()) out += fmt::format("{}{}={}", out.empty() ? "" : ", ", role, name);
  };
  add("hip_roll", s.hip_roll);
  add("hip_yaw", s.hip_yaw);
  add("hip_pitch", s.hip_pitch);
  add("knee", s.knee);
  add("toe_pitch", s.toe_pitch);
  add("toe_roll", s.toe_roll);
  add("shoulder_roll", s.shoulder_roll);
  add("shoulder_pitch", s.shoulder_pitch);
  add("shoulder_yaw", s.shoulder_yaw);
  add("elbow", s.elbow);
  return out;
}

struct StandArgs {
  std::string robot;
  double seconds = 10;
  double slope = 0;
  double slope_heading = 0;
  std::string terrain;
  long long randomize = -1;
  std::string pool;
  int state = -1;
  std::string video;
  std::string csv;
  int delay = 0;
  double tolerance = 0.03;
  double max_slide = 0.02;
};

// Stands from one start state; returns the largest height deviation from nominal, or a
// negative number when the robot fell.
struct StandResult {
  bool fell = false;
  double max_height_error = 0;
  double min_height = INFINITY, max_height = -INFINITY;
  double max_tilt = 0;
  double drift = 0;
  /// The farthest either foot moved over the ground after the first second (the settling),
  /// horizontally (m): a stance that slides down a slope stands on no firm footing.
  double foot_slide = 0;
  double seconds = 0;
};

// The feet settle onto the ground in the first moments; sliding is counted after this.
constexpr double kSettleSeconds = 1.0;

// Watches a standing rollout: the pelvis height over the feet and the tilt each tick (a
// fall ends it), the --csv rows and the video frames.
class StandWatch final : public rollout::Observer {
 public:
  StandWatch(StandResult* result, render::VideoRecorder* video, double time_offset, double start_time, std::FILE* csv)
      : r_(*result), video_(video), time_offset_(time_offset), start_time_(start_time), csv_(csv) {}

  void OnTick(rollout::Rollout& run) override {
    const sim::Simulation& sim = run.sim();
    const sim::Measurements& m = run.measured();
    const double nominal = sim.description().nominal_height;
    const double mid_x = 0.5 * (m.foot[0].position[0] + m.foot[1].position[0]);
    const double mid_y = 0.5 * (m.foot[0].position[1] + m.foot[1].position[1]);
    height_ = m.base_position[2] - sim.world().height()(mid_x, mid_y);
    r_.min_height = std::min(r_.min_height, height_);
    r_.max_height = std::max(r_.max_height, height_);
    r_.max_height_error = std::max(r_.max_height_error, std::abs(height_ - nominal));
    r_.max_tilt = std::max({r_.max_tilt, std::abs(m.rpy[0]), std::abs(m.rpy[1])});
    if (m.time - start_time_ >= kSettleSeconds) {
      if (!settled_) {
        for (int f = 0; f < 2; ++f) settled_feet_[f] = m.foot[f].position;
        settled_ = true;
      }
      for (int f = 0; f < 2; ++f) {
        r_.foot_slide = std::max(r_.foot_slide, std::hypot(m.foot[f].position[0] - settled_feet_[f][0],
                                                           m.foot[f].position[1] - settled_feet_[f][1]));
      }
    }
    if (std::abs(height_ - nominal) > 0.3 || std::abs(m.rpy[0]) > 1 || std::abs(m.rpy[1]) > 1) {
      run.Stop();
      return;
    }
    if (csv_ && run.ticks() % 20 == 0) {
      fmt::print(csv_, "{:.4f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},"
                       "{:.5f},{:.2f},{:.2f}\n",
                 time_offset_ + m.time, m.base_position[0], m.base_position[1], height_, m.rpy[0], m.rpy[1], m.rpy[2],
                 m.com[0], m.com[1], m.foot[0].position[0], m.foot[0].position[1], m.foot[1].position[0],
                 m.foot[1].position[1], m.com_velocity[0], m.com_velocity[1], m.foot[0].grf[2], m.foot[1].grf[2]);
    }
  }

  void OnStep(rollout::Rollout& run) override {
    const sim::Simulation& sim = run.sim();
    r_.seconds = sim.time() - start_time_;
    if (video_ && video_->FrameDue(time_offset_ + r_.seconds)) {
      video_->AddFrame(sim.data(), {fmt::format("{}  t = {:.2f} s", sim.description().name, r_.seconds),
                                    fmt::format("pelvis height {:.3f} m (nominal {:.3f})", height_,
                                                sim.description().nominal_height)});
    }
  }

  void OnEnd(rollout::Rollout& run) override { r_.fell = run.end() != rollout::End::kDuration; }

 private:
  StandResult& r_;
  render::VideoRecorder* video_;
  double time_offset_, start_time_;
  std::FILE* csv_;
  double height_ = 0;
  bool settled_ = false;
  sim::Vec3 settled_feet_[2]{};
};

StandResult StandOnce(sim::Simulation& sim, const sim::State* start, double seconds,
                      render::VideoRecorder* video, double time_offset, std::FILE* csv) {
  if (start) {
    sim.Reset(*start);
  } else {
    sim.ResetToStand();
  }
  control::StandingController controller(sim.model(), sim.index(), sim.description(),
                                         control::StandSpecOf(sim.description()));
  StandResult r;
  const sim::Vec3 start_pos = sim.Measure().base_position;
  StandWatch watch(&r, video, time_offset, start ? start->time : 0, csv);
  rollout::Rollout run(sim, controller);
  run.AddObserver(&watch);
  run.Start(std::lround(seconds / sim.model()->opt.timestep));
  run.Run();
  const sim::Vec3 end_pos = sim.Measure().base_position;
  r.drift = std::hypot(end_pos[0] - start_pos[0], end_pos[1] - start_pos[1]);
  return r;
}

bool MakeWorld(const std::string& robot_name, const StandArgs& a, robot::RobotAsset* asset,
               std::unique_ptr<sim::World>* world, std::string* error) {
  if (!train::LoadCheckedRobot(robot_name, asset, error)) return false;
  sim::TerrainSpec terrain;
  if (!a.terrain.empty()) {
    if (!sim::ParseTerrain(a.terrain, &terrain, error)) return false;
  } else if (a.slope != 0) {
    terrain.kind = sim::TerrainSpec::Kind::kSlope;
    terrain.slope_deg = a.slope;
    terrain.slope_heading = a.slope_heading;
  }
  *world = sim::World::Create(*asset, terrain, error);
  return *world != nullptr;
}

}  // namespace

void RegisterInfo(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("info", "Show a robot's model: sizes, DoF, actuators, joint roles, mass");
  auto robot_name = std::make_shared<std::string>();
  auto scene = std::make_shared<std::string>();
  auto terrain = std::make_shared<std::string>();
  cmd->add_option("--robot", *robot_name, "Robot name (rabbit, cassie, digit) or folder with robot.toml")->required();
  cmd->add_option("--scene", *scene, "Also write the compiled scene (robot + terrain) as MJCF, e.g. for mujoco-testspeed");
  cmd->add_option("--terrain", *terrain, "Terrain of the scene: flat | slope:DEG[:HEADING] | rough:AMP:WAVELENGTH[:SEED]");
  cmd->callback([robot_name, scene, terrain, exit_code] {
    robot::RobotAsset asset;
    std::string error;
    std::unique_ptr<sim::World> world;
    StandArgs none;
    none.terrain = *terrain;
    if (!MakeWorld(*robot_name, none, &asset, &world, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    if (!scene->empty()) {
      std::string xml;
      if (!sim::AddTerrainToXml(asset.model_xml, world->terrain(), &xml, &error) ||
          !io::WriteFileAtomically(*scene, xml, &error)) {
        PrintError(error);
        *exit_code = kError;
        return;
      }
    }
    const mjModel* m = world->model();
    const robot::RobotDescription& d = asset.description;
    fmt::print("robot        {} ({})\n", d.name, asset.description_path);
    fmt::print("model        {}\n", asset.model_path);
    fmt::print("MuJoCo       {}: nq {}  nv {}  nu {}  equality constraints {}  bodies {}\n", mj_versionString(),
               m->nq, m->nv, m->nu, m->neq, m->nbody);
    fmt::print("DoF          {} independent (nv {} minus {} loop-closing dofs){}\n",
               robot::IndependentDofs(d, m), m->nv, m->nv - robot::IndependentDofs(d, m), d.planar ? ", planar" : "");
    fmt::print("total mass   {:.3f} kg\n", mj_getTotalmass(m));
    fmt::print("T_step       {} s   nominal height {} m   timestep {} s\n", d.step_duration, d.nominal_height,
               m->opt.timestep);
    fmt::print("actuators    {}\n", m->nu);
    for (const robot::ActuatorIndex& a : world->index().actuators) {
      fmt::print("  {:<22} joint {:<22} gear {:>5g}  limit {:>7.2f} N m  kp {:>6g}  kd {:>5g}\n", a.name,
                 mj_id2name(m, mjOBJ_JOINT, a.joint), a.gear, a.torque_limit, a.kp, a.kd);
    }
    fmt::print("roles left   {}\n", RoleList(d.left));
    fmt::print("roles right  {}\n", RoleList(d.right));
    if (!d.locked_joints.empty()) {
      std::string locked;
      for (const auto& [name, angle] : d.locked_joints) locked += fmt::format("{}{}={:.3f}", locked.empty() ? "" : ", ", name, angle);
      fmt::print("locked       {}\n", locked);
    }
    std::string mirror;
    for (const robot::MirrorPair& p : d.symmetry) {
      mirror += fmt::format("{}{}<->{}({:+g})", mirror.empty() ? "" : ", ", p.left, p.right, p.sign);
    }
    fmt::print("symmetry     {}\n", mirror);
    // What the feedback regulator read off the model: check these when bringing a robot.
    control::FeedbackRegulator regulator(m, world->index(), d, control::RegulatorSpecOf(d));
    for (int side = 0; side < 2; ++side) {
      const auto& dir = regulator.directions(static_cast<robot::Side>(side));
      fmt::print("regulator {:<5} +hip_pitch moves the foot {}, +hip_roll {}, +hip_yaw {}; d(foot pitch)/d(toe pitch) {:+.2f}, "
                 "d(foot roll)/d(toe roll) {:+.2f}; torso tilt per hip roll {:+.2f}, per hip pitch {:+.2f}\n",
                 side == 0 ? "left" : "right",
                 dir.hip_pitch_forward > 0 ? "forward" : (dir.hip_pitch_forward < 0 ? "back" : "-"),
                 dir.hip_roll_left > 0 ? "left" : (dir.hip_roll_left < 0 ? "right" : "-"),
                 dir.hip_yaw_left > 0 ? "turns it left" : (dir.hip_yaw_left < 0 ? "turns it right" : "-"), dir.toe_pitch,
                 dir.toe_roll, dir.hip_roll_tilt, dir.hip_pitch_tilt);
    }
  });
}

void RegisterStand(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("stand", "Balance a robot standing still with the model-based balance controller");
  auto a = std::make_shared<StandArgs>();
  cmd->add_option("--robot", a->robot, "Robot name or folder with robot.toml")->required();
  cmd->add_option("--seconds", a->seconds, "How long to stand (s)")->capture_default_str()->check(FiniteIn(1e-3, 3600));
  cmd->add_option("--slope", a->slope, "Ground slope (degrees; positive rises ahead)")->capture_default_str()->check(FiniteIn(-45, 45));
  cmd->add_option("--slope-heading", a->slope_heading, "Direction of the slope's ascent (rad from +x)")->check(FiniteIn(-10, 10));
  cmd->add_option("--terrain", a->terrain, "Terrain: flat | slope:DEG[:HEADING] | rough:AMPLITUDE:WAVELENGTH[:SEED]");
  cmd->add_option("--randomize", a->randomize, "Randomize link masses and COMs (Table 5) with this seed");
  cmd->add_option("--pool", a->pool, "Stand from every state of this pool file (see 'cascade pool')");
  cmd->add_option("--state", a->state, "With --pool: only this state index");
  cmd->add_option("--delay", a->delay, "Actuator torque delay (simulation steps)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--tolerance", a->tolerance, "Allowed pelvis height deviation from nominal (m)")->capture_default_str()->check(FiniteIn(0, 1));
  cmd->add_option("--max-slide", a->max_slide, "Allowed horizontal slide of either foot after the first second (m)")
      ->capture_default_str()
      ->check(FiniteIn(0, 100));
  cmd->add_option("--video", a->video, "Record an MP4 (rendered offscreen; no display needed)");
  cmd->add_option("--csv", a->csv, "Write a time series (every 10 ms) to this CSV file");
  cmd->callback([a, exit_code] {
    std::string error;
    for (const std::string* out : {&a->csv, &a->video}) {
      if (!out->empty() && !io::CheckOutputFile(*out, {}, true, &error)) {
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
    std::unique_ptr<sim::World> world;
    if (!MakeWorld(a->robot, *a, &asset, &world, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    sim::SimOptions options = a->randomize >= 0 ? sim::SimOptions::Table5() : sim::SimOptions{};
    options.torque_delay_steps = a->delay;
    sim::Simulation sim(*world, options);
    if (a->randomize >= 0) sim.Randomize(static_cast<uint64_t>(a->randomize));

    std::vector<sim::State> starts;
    if (!a->pool.empty()) {
      rollout::StatePool pool;
      if (!rollout::LoadPool(a->pool, &pool, &error)) {
        PrintError(error);
        *exit_code = kError;
        return;
      }
      if (pool.robot != asset.description.name || pool.nq != sim.model()->nq) {
        PrintError(fmt::format("{}: pool is for robot '{}' (nq {}), not '{}' (nq {})", a->pool, pool.robot, pool.nq,
                               asset.description.name, sim.model()->nq));
        *exit_code = kError;
        return;
      }
      if (a->state >= static_cast<int>(pool.states.size())) {
        PrintError(fmt::format("--state {}: the pool holds {} states", a->state, pool.states.size()));
        *exit_code = kError;
        return;
      }
      for (size_t i = 0; i < pool.states.size(); ++i) {
        if (a->state < 0 || static_cast<int>(i) == a->state) starts.push_back(pool.states[i]);
      }
      if (world->terrain().kind != sim::TerrainSpec::Kind::kFlat) {
        PrintError("--pool states are balanced on flat ground; use them without --slope/--terrain");
        *exit_code = kError;
        return;
      }
    }
    std::unique_ptr<render::VideoRecorder> video;
    if (!a->video.empty() && !(video = OpenVideo(sim.model(), a->video, asset.description.base_body))) {
      *exit_code = kError;
      return;
    }
    const size_t runs = starts.empty() ? 1 : starts.size();
    fmt::print("standing {} for {} s on {}{}, {} start state{}\n", asset.description.name, a->seconds,
               sim::DescribeTerrain(world->terrain()),
               a->randomize >= 0 ? fmt::format(", randomized (seed {})", a->randomize) : "", runs,
               runs == 1 ? "" : "s");
    PartialFile csv_file;
    std::FILE* csv = nullptr;
    if (!a->csv.empty()) {
      if (csv_file.Open(a->csv, &error)) csv = csv_file.get();
      if (!csv) {
        PrintError(error);
        *exit_code = kError;
        return;
      }
      fmt::print(csv, "t,base_x,base_y,height,roll,pitch,yaw,com_x,com_y,left_x,left_y,right_x,right_y,com_vx,com_vy,"
                      "grf_left_z,grf_right_z\n");
    }
    bool all_ok = true;
    double worst = 0, worst_slide = 0;
    const auto wall_start = std::chrono::steady_clock::now();
    for (size_t i = 0; i < runs; ++i) {
      const StandResult r = StandOnce(sim, starts.empty() ? nullptr : &starts[i], a->seconds, video.get(),
                                      static_cast<double>(i) * a->seconds, csv);
      const bool ok = !r.fell && r.max_height_error <= a->tolerance && r.foot_slide <= a->max_slide;
      all_ok = all_ok && ok;
      worst = std::max(worst, r.max_height_error);
      worst_slide = std::max(worst_slide, r.foot_slide);
      fmt::print("  {} {:>3}: {} after {:.1f} s, pelvis height {:.4f}..{:.4f} m (max |error| {:.4f} m), "
                 "max tilt {:.4f} rad, drift {:.4f} m, feet slid {:.4f} m{}\n",
                 starts.empty() ? "keyframe" : "state", i, r.fell ? "FELL" : (ok ? "stood" : "OUT OF TOLERANCE"),
                 r.seconds, r.min_height, r.max_height, r.max_height_error, r.max_tilt, r.drift, r.foot_slide,
                 !r.fell && r.foot_slide > a->max_slide ? fmt::format(" (more than --max-slide {} m)", a->max_slide)
                                                        : "");
      std::fflush(stdout);
    }
    if (csv && !csv_file.Commit(&error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    fmt::print("{}: worst pelvis height error {:.4f} m (tolerance {} m), worst foot slide {:.4f} m (--max-slide {} m); "
               "{:.1f} s wall\n",
               all_ok ? "OK" : "FAILED", worst, a->tolerance, worst_slide, a->max_slide, wall);
    if (video && !FinishVideo(video.get())) {
      *exit_code = kError;
      return;
    }
    *exit_code = all_ok ? kOk : kFailedCheck;
  });
}

void RegisterPool(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("pool", "Build the pool of balanced initial states for training");
  auto robot_name = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto options = std::make_shared<rollout::PoolOptions>();
  auto force = std::make_shared<bool>(false);
  cmd->add_option("--robot", *robot_name, "Robot name or folder with robot.toml")->required();
  cmd->add_option("--out", *out, "Pool file to write (JSON; an existing one only with --force)")->required();
  cmd->add_flag("--force", *force, "Replace --out if it exists");
  cmd->add_option("--count", options->count, "Number of states")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--seed", options->seed, "Seed for the varied targets")->capture_default_str();
  cmd->add_option("--settle", options->settle_seconds, "Balance time per state (s)")->capture_default_str()->check(FiniteIn(1e-3, 60));
  cmd->callback([robot_name, out, options, force, exit_code] {
    std::string error;
    if (!io::CheckOutputFile(*out, {}, *force, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    robot::RobotAsset asset;
    std::unique_ptr<sim::World> world;
    StandArgs none;
    if (!MakeWorld(*robot_name, none, &asset, &world, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    rollout::StatePool pool;
    const bool tty = ::isatty(STDOUT_FILENO);
    static bool s_tty;
    s_tty = tty;
    auto progress = [](int done, int total) {
      if (s_tty) {
        fmt::print("\r  balanced {}/{}", done, total);
      } else {
        fmt::print("  balanced {}/{}\n", done, total);
      }
      std::fflush(stdout);
    };
    if (!rollout::BuildPool(*world, *options, &pool, &error, progress)) {
      if (tty) fmt::print("\n");
      PrintError(error);
      *exit_code = kError;
      return;
    }
    if (tty) fmt::print("\n");
    if (!rollout::SavePool(pool, *out, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    fmt::print("wrote {} balanced states of {} to {}\n", pool.states.size(), pool.robot, *out);
  });
}

}  // namespace cascade::app

namespace cascade::app {
namespace {

// One line of `cascade robot check`: a verdict, what was checked, and why.
enum class Verdict { kPass, kWarn, kFail };

class CheckReport {
 public:
  void Line(Verdict v, const std::string& what, const std::string& why) {
    static const char* const kWords[] = {"PASS", "WARN", "FAIL"};
    fmt::print("{}  {:<24} {}\n", kWords[static_cast<int>(v)], what, why);
    std::fflush(stdout);
    ++counts_[static_cast<int>(v)];
  }
  int count(Verdict v) const { return counts_[static_cast<int>(v)]; }

 private:
  int counts_[3] = {0, 0, 0};
};

// Standing with the balance controller on `terrain`, judged as `cascade stand` judges it
// (height within 3 cm of nominal, feet sliding at most 2 cm after the first second), and
// the base drifting at most 10 cm.
// Leaves `sim` at the end of the stand.
void CheckStand(const robot::RobotAsset& asset, const sim::TerrainSpec& terrain, const std::string& what,
                CheckReport* report, std::vector<double>* end_torques) {
  // The base may sway while the balance controller settles, but not wander off.
  constexpr double kSeconds = 10, kTolerance = 0.03, kMaxSlide = 0.02, kMaxDrift = 0.1;
  std::string error;
  std::unique_ptr<sim::World> world = sim::World::Create(asset, terrain, &error);
  if (!world) {
    report->Line(Verdict::kFail, what, error);
    return;
  }
  sim::Simulation sim(*world, sim::SimOptions{});
  const StandResult r = StandOnce(sim, nullptr, kSeconds, nullptr, 0, nullptr);
  const std::string numbers =
      fmt::format("pelvis {:.3f}..{:.3f} m (nominal {:.3f}), feet slid {:.3f} m, drift {:.3f} m, max tilt {:.3f} rad",
                  r.min_height, r.max_height, asset.description.nominal_height, r.foot_slide, r.drift, r.max_tilt);
  if (r.fell) {
    report->Line(Verdict::kFail, what, fmt::format("fell after {:.2f} s: {}", r.seconds, numbers));
  } else if (r.max_height_error > kTolerance || r.foot_slide > kMaxSlide || r.drift > kMaxDrift) {
    const char* why = r.max_height_error > kTolerance ? "the pelvis left the height band"
                      : r.foot_slide > kMaxSlide     ? "the feet slid"
                                                     : "the base drifted away";
    report->Line(Verdict::kFail, what,
                 fmt::format("stood {:.0f} s but {} (allowed: height within {} m, slide {} m, drift {} m): {}",
                             kSeconds, why, kTolerance, kMaxSlide, kMaxDrift, numbers));
  } else {
    report->Line(Verdict::kPass, what, fmt::format("stood {:.0f} s: {}", kSeconds, numbers));
  }
  if (end_torques && !r.fell) {
    end_torques->clear();
    const std::vector<robot::ActuatorIndex>& actuators = sim.index().actuators;
    for (size_t i = 0; i < actuators.size(); ++i) end_torques->push_back(sim.data()->actuator_force[i] * actuators[i].gear);
  }
}

// The joint-direction video: from the standing keyframe, each actuated joint in turn swings
// +-0.3 rad (positive first) for 1 s while the overlay names it. Kinematic only (no
// physics): the pose is set and drawn.
bool JointVideo(const sim::World& world, const std::string& path, std::string* error) {
  const mjModel* m = world.model();
  const robot::RobotIndex& index = world.index();
  std::unique_ptr<render::VideoRecorder> video = OpenVideo(m, path, world.description().base_body, error);
  if (!video) return false;
  mj::DataPtr data = mj::MakeData(m);
  mj_resetDataKeyframe(m, data.get(), index.stand_key);
  std::vector<double> key(data->qpos, data->qpos + m->nq);
  constexpr double kSwing = 0.3;
  constexpr int kFrames = 30;  // One second per joint at the video's 30 fps.
  for (const robot::ActuatorIndex& a : index.actuators) {
    for (int frame = 0; frame < kFrames; ++frame) {
      std::copy(key.begin(), key.end(), data->qpos);
      const double q = kSwing * std::sin(2 * math::kPi * frame / kFrames);
      data->qpos[a.qpos] += q;
      mj_forward(m, data.get());
      video->AddFrame(data.get(), {fmt::format("{}  {:+.2f} rad from the stand pose", a.name, q),
                                   "positive first, then negative"});
    }
  }
  return video->Finish(error);
}

// PD gains for actuators robot.toml gives none (kp or kd 0): a 4 Hz critically damped
// loop on the joint's inertia at the stand pose (the diagonal of M, which includes what the
// joint carries), and a kp that holds twice the standing torque (one leg carrying the
// robot) within 0.1 rad.
void SuggestGains(const robot::RobotAsset& asset, const sim::World& world, const std::vector<double>& stand_torques,
                  CheckReport* report) {
  const mjModel* m = world.model();
  const robot::RobotIndex& index = world.index();
  mj::DataPtr data = mj::MakeData(m);
  mj_resetDataKeyframe(m, data.get(), index.stand_key);
  mj_forward(m, data.get());
  constexpr double kOmega = 2 * math::kPi * 4, kHoldError = 0.1;
  std::string missing;
  for (size_t i = 0; i < index.actuators.size(); ++i) {
    const robot::ActuatorIndex& a = index.actuators[i];
    if (a.kp > 0 && a.kd > 0) continue;
    if (std::find(index.locked_actuators.begin(), index.locked_actuators.end(), static_cast<int>(i)) !=
        index.locked_actuators.end()) {
      continue;
    }
    const double inertia = data->qM[m->dof_Madr[a.dof]];
    // No standing torques when the stand fell: the inertia alone then sets kp.
    const double hold = i < stand_torques.size() ? 2 * std::abs(stand_torques[i]) / kHoldError : 0;
    const double kp = std::max(inertia * kOmega * kOmega, hold);
    const double kd = 2 * std::sqrt(kp * inertia);
    missing += fmt::format("{}{} = {{ torque_limit = {:.4g}, kp = {:.3g}, kd = {:.3g} }}", missing.empty() ? "" : "; ",
                           a.name, a.torque_limit, kp, kd);
  }
  if (missing.empty()) {
    report->Line(Verdict::kPass, "PD gains", fmt::format("every actuator of {} has kp and kd", asset.description.name));
  } else {
    report->Line(Verdict::kWarn, "PD gains",
                 std::string("no kp or kd for some actuators; suggested (a 4 Hz critically damped loop on the joint's "
                             "inertia at the stand pose") +
                     (stand_torques.empty() ? "; the stand fell, so no standing torque was measured to hold"
                                            : ", stiff enough to hold the standing torque on one leg") +
                     "): " + missing);
  }
}

// Policy ranges when robot.toml plans no joint: the Cassie set of roles the robot has,
// each centred on the stand pose and clipped to the joint's limits (the swing roles in the
// left leg's angles, the stance roles in the right leg's: the right-stance gait).
void SuggestPolicy(const robot::RobotAsset& asset, const sim::World& world, CheckReport* report) {
  const robot::RobotDescription& d = asset.description;
  if (!d.policy.joints.empty()) {
    report->Line(Verdict::kPass, "policy joints", fmt::format("{} planned joints", d.policy.joints.size()));
    return;
  }
  const mjModel* m = world.model();
  const robot::RobotIndex& index = world.index();
  struct Role {
    const char* name;
    robot::JointRole joint;
    int side;
    double half_width;
  };
  const Role roles[] = {{"swing_hip_roll", robot::JointRole::kHipRoll, robot::kLeft, 0.2},
                        {"swing_hip_yaw", robot::JointRole::kHipYaw, robot::kLeft, 0.2},
                        {"swing_hip_pitch", robot::JointRole::kHipPitch, robot::kLeft, 0.7},
                        {"swing_knee", robot::JointRole::kKnee, robot::kLeft, 0.7},
                        {"stance_hip_yaw", robot::JointRole::kHipYaw, robot::kRight, 0.2},
                        {"stance_knee", robot::JointRole::kKnee, robot::kRight, 0.4}};
  const double* key = m->key_qpos + static_cast<size_t>(index.stand_key) * m->nq;
  std::string lines, empty;
  for (const Role& r : roles) {
    const robot::JointIndex& j = index.side[r.side].joint(r.joint);
    if (!j.present()) continue;
    double lo = key[j.qpos] - r.half_width, hi = key[j.qpos] + r.half_width;
    // Within this joint's limits, and mirrored within the other leg's (left stance).
    const double sign = index.mirror_sign[static_cast<size_t>(r.joint)];
    const robot::JointIndex& other = index.side[1 - r.side].joint(r.joint);
    if (m->jnt_limited[j.joint]) {
      lo = std::max(lo, m->jnt_range[2 * j.joint]);
      hi = std::min(hi, m->jnt_range[2 * j.joint + 1]);
    }
    if (other.present() && m->jnt_limited[other.joint] && sign != 0) {
      const double a = m->jnt_range[2 * other.joint] / sign, b = m->jnt_range[2 * other.joint + 1] / sign;
      lo = std::max(lo, std::min(a, b));
      hi = std::min(hi, std::max(a, b));
    }
    if (!(lo < hi)) {
      empty += fmt::format(" {}", r.name);
      continue;
    }
    lines += fmt::format("{}{{ role = \"{}\", lo = {:.2f}, hi = {:.2f} }}", lines.empty() ? "" : ", ", r.name, lo, hi);
  }
  report->Line(Verdict::kWarn, "policy joints",
               "[policy] plans no joint: the robot would only stand; suggested joints = [" + lines +
                   "] (centred on the stand pose; widen the swing knee toward flexion so the foot lifts)" +
                   (empty.empty() ? "" : "; no range fits the stand pose within the limits for:" + empty));
}

int RobotCheck(const std::string& name, const std::string& video_path) {
  CheckReport report;
  robot::RobotAsset asset;
  std::string error;
  // A robot that does not load is bad input (exit 1), like everywhere else in the CLI; a
  // robot that loads but fails a check exits 3.
  if (!train::LoadCheckedRobot(name, &asset, &error)) {
    report.Line(Verdict::kFail, "description and MJCF", error);
    return kError;
  }
  std::unique_ptr<sim::World> world = sim::World::Create(asset, sim::TerrainSpec{}, &error);
  if (!world) {
    report.Line(Verdict::kFail, "scene on flat ground", error);
    return kFailedCheck;
  }
  const robot::RobotDescription& d = asset.description;
  const mjModel* m = world->model();
  const robot::RobotIndex& index = world->index();
  report.Line(Verdict::kPass, "description and MJCF",
              fmt::format("{} from {} and {}", d.name, asset.description_path, asset.model_path));

  // Masses: the total, and the heaviest bodies (a missing inertial shows up here).
  std::vector<std::pair<double, std::string>> bodies;
  for (int b = 1; b < m->nbody; ++b) {
    const char* body_name = mj_id2name(m, mjOBJ_BODY, b);
    bodies.emplace_back(m->body_mass[b], body_name ? body_name : fmt::format("body {}", b));
  }
  std::sort(bodies.begin(), bodies.end(), std::greater<>());
  std::string heaviest;
  for (size_t i = 0; i < std::min<size_t>(3, bodies.size()); ++i) {
    heaviest += fmt::format("{}{} {:.2f} kg", i ? ", " : "", bodies[i].second, bodies[i].first);
  }
  report.Line(index.total_mass > 0 ? Verdict::kPass : Verdict::kFail, "masses",
              fmt::format("total {:.2f} kg over {} bodies; heaviest: {}", index.total_mass, m->nbody - 1, heaviest));
  report.Line(Verdict::kPass, "degrees of freedom",
              fmt::format("nv {}, independent {} (the paper's count), {} actuators, {} planned by the policy", m->nv,
                          robot::IndependentDofs(d, m), m->nu, index.policy_roles.size()));

  // Timestep and solver: the controller runs every tick; 2 ms is already coarse for contact.
  static const char* const kIntegrators[] = {"Euler", "RK4", "implicit"};
  static const char* const kSolvers[] = {"PGS", "CG", "Newton"};
  const std::string solver = fmt::format(
      "timestep {:g} s, integrator {}, solver {} ({} iterations), cone {}", m->opt.timestep,
      m->opt.integrator >= 0 && m->opt.integrator < 3 ? kIntegrators[m->opt.integrator] : "?",
      m->opt.solver >= 0 && m->opt.solver < 3 ? kSolvers[m->opt.solver] : "?", m->opt.iterations,
      m->opt.cone == mjCONE_ELLIPTIC ? "elliptic" : "pyramidal");
  report.Line(m->opt.timestep <= 0.002 ? Verdict::kPass : Verdict::kWarn, "timestep and solver",
              m->opt.timestep <= 0.002 ? solver : solver + ": above 0.002 s, contacts may be soft or jitter");

  // Foot contact with the terrain (World::Create refused a foot that cannot collide).
  std::string feet;
  for (int side = 0; side < 2; ++side) {
    feet += fmt::format("{}{} geom{} on body {}", side ? "; " : "", index.side[side].foot_geoms.size(),
                        index.side[side].foot_geoms.size() == 1 ? "" : "s",
                        mj_id2name(m, mjOBJ_BODY, index.side[side].foot_body));
  }
  report.Line(Verdict::kPass, "foot contact", feet + ", each able to collide with the terrain");

  // Which way the regulators think each hip joint moves the foot (read off the model at the
  // keyframe): a zero means the joint does not move the foot there, and a regulation
  // through it does nothing.
  {
    control::FeedbackRegulator regulator(m, index, d, control::RegulatorSpecOf(d));
    auto word = [](double v, const char* plus, const char* minus) { return v > 0 ? plus : v < 0 ? minus : "nowhere"; };
    std::string text, dead;
    for (const robot::Side side : {robot::kLeft, robot::kRight}) {
      const auto& dir = regulator.directions(side);
      const robot::SideIndex& joints = index.side[side];
      const char* side_name = side == robot::kLeft ? "left" : "right";
      text += fmt::format("{}{}: +hip_pitch moves the foot {}", side == robot::kLeft ? "" : "; ", side_name,
                          word(dir.hip_pitch_forward, "forward", "back"));
      if (dir.hip_pitch_forward == 0) dead += fmt::format(" {}_hip_pitch", side_name);
      if (joints.hip_roll.present()) {
        text += fmt::format(", +hip_roll {}", word(dir.hip_roll_left, "left", "right"));
        if (dir.hip_roll_left == 0) dead += fmt::format(" {}_hip_roll", side_name);
      }
      if (joints.hip_yaw.present()) {
        text += fmt::format(", +hip_yaw {}", word(dir.hip_yaw_left, "turns it left", "turns it right"));
        if (dir.hip_yaw_left == 0) dead += fmt::format(" {}_hip_yaw", side_name);
      }
    }
    // The mirror image of a left joint's motion is the right joint's times its [[symmetry]]
    // sign: forward stays forward, left becomes right.
    const auto& l = regulator.directions(robot::kLeft);
    const auto& r = regulator.directions(robot::kRight);
    std::string mismatched;
    auto mirror = [&](robot::JointRole role, double left, double right, double flip, const char* joint) {
      if (!index.side[robot::kLeft].joint(role).present() || left == 0 || right == 0) return;
      if (right != flip * index.mirror_sign[static_cast<size_t>(role)] * left) {
        mismatched += fmt::format(" {} (sign {:+g})", joint, index.mirror_sign[static_cast<size_t>(role)]);
      }
    };
    mirror(robot::JointRole::kHipPitch, l.hip_pitch_forward, r.hip_pitch_forward, 1, "hip_pitch");
    mirror(robot::JointRole::kHipRoll, l.hip_roll_left, r.hip_roll_left, -1, "hip_roll");
    mirror(robot::JointRole::kHipYaw, l.hip_yaw_left, r.hip_yaw_left, -1, "hip_yaw");
    if (!dead.empty()) text += "; these roles move the foot nowhere at the keyframe (check their axes):" + dead;
    if (!mismatched.empty()) {
      text += "; the two sides do not mirror each other as [[symmetry]] says (check the axes and the signs):" +
              mismatched;
    }
    report.Line(dead.empty() && mismatched.empty() ? Verdict::kPass : Verdict::kFail, "joint directions", text);
  }

  // The keyframe's feet: the soles should rest on the ground, not float or sink.
  {
    sim::Simulation sim(*world, sim::SimOptions{});
    sim.ResetToStand();
    const sim::Measurements s = sim.Measure();
    double worst = 0;
    std::string heights;
    for (int side = 0; side < 2; ++side) {
      const double z = s.foot[side].position[2] - world->height()(s.foot[side].position[0], s.foot[side].position[1]);
      heights += fmt::format("{}{} {:+.3f} m", side ? ", " : "", side == robot::kLeft ? "left" : "right", z);
      worst = std::max(worst, std::abs(z));
    }
    report.Line(worst <= 0.01 ? Verdict::kPass : (worst <= 0.03 ? Verdict::kWarn : Verdict::kFail),
                "keyframe feet on ground",
                fmt::format("foot sites above the ground at keyframe '{}': {}{}", d.stand_keyframe, heights,
                            worst <= 0.01 ? "" : " (more than 1 cm: move the keyframe's base height or the sites)"));
    // The stand and the reward judge heights against robot.nominal_height.
    const double pelvis = s.base_position[2] - world->height()(s.base_position[0], s.base_position[1]);
    const bool near = std::abs(pelvis - d.nominal_height) <= 0.01;
    report.Line(near ? Verdict::kPass : Verdict::kWarn, "nominal height",
                near ? fmt::format("robot.nominal_height {:.3f} m; the keyframe's pelvis stands {:.3f} m high",
                                   d.nominal_height, pelvis)
                     : fmt::format("robot.nominal_height is {:.3f} m but the keyframe's pelvis stands {:.3f} m high: "
                                   "suggested nominal_height = {:.3f} (and reward.height, termination.min_height "
                                   "and max_height with it)",
                                   d.nominal_height, pelvis, pelvis));
  }

  // The policy's ranges against the joints' limits: in right stance (swing = left leg) as
  // written, in left stance mirrored (sign x range) onto the other leg.
  int outside = 0;
  std::string which;
  for (size_t k = 0; k < d.policy.joints.size() && k < index.policy_roles.size(); ++k) {
    const robot::GaitRole& role = index.policy_roles[k];
    const robot::PolicyJointSpec& spec = d.policy.joints[k];
    const int right_stance_side = role.leg == robot::LegRole::kSwing ? robot::kLeft : robot::kRight;
    const double sign = index.mirror_sign[static_cast<size_t>(role.joint)];
    for (const int side : {right_stance_side, 1 - right_stance_side}) {
      const robot::JointIndex& j = index.side[side].joint(role.joint);
      if (!j.present() || !m->jnt_limited[j.joint]) continue;
      const double lo = m->jnt_range[2 * j.joint], hi = m->jnt_range[2 * j.joint + 1];
      const double a = side == right_stance_side ? spec.lo : sign * spec.lo;
      const double b = side == right_stance_side ? spec.hi : sign * spec.hi;
      if (std::min(a, b) < lo || std::max(a, b) > hi) {
        ++outside;
        which += fmt::format("{}{} [{:g}, {:g}] as {} [{:g}, {:g}] vs its limits [{:.3g}, {:.3g}]",
                             which.empty() ? "" : "; ", spec.role, spec.lo, spec.hi, mj_id2name(m, mjOBJ_JOINT, j.joint),
                             std::min(a, b), std::max(a, b), lo, hi);
      }
    }
  }
  report.Line(outside ? Verdict::kWarn : Verdict::kPass, "policy ranges",
              outside ? fmt::format("{} range{} reach past the joint limits (the PD then pushes on the limit): {}",
                                    outside, outside == 1 ? "" : "s", which)
                      : fmt::format("all {} planned joints' ranges lie within their joint limits", d.policy.joints.size()));

  // Standing on flat ground and on +-5 degree slopes, with the torques it takes on flat.
  std::vector<double> torques;
  CheckStand(asset, sim::TerrainSpec{}, "stand, flat", &report, &torques);
  for (double deg : {5.0, -5.0}) {
    sim::TerrainSpec slope;
    slope.kind = sim::TerrainSpec::Kind::kSlope;
    slope.slope_deg = deg;
    CheckStand(asset, slope, fmt::format("stand, slope {:+.0f} deg", deg), &report, nullptr);
  }
  if (!torques.empty()) {
    double worst = 0;
    std::string worst_name;
    for (size_t i = 0; i < torques.size(); ++i) {
      const robot::ActuatorIndex& a = index.actuators[i];
      if (a.torque_limit <= 0) continue;
      const double share = std::abs(torques[i]) / a.torque_limit;
      if (share > worst) {
        worst = share;
        worst_name = fmt::format("{} {:.1f} of {:.1f} N m", a.name, std::abs(torques[i]), a.torque_limit);
      }
    }
    report.Line(worst < 0.6 ? Verdict::kPass : (worst < 0.99 ? Verdict::kWarn : Verdict::kFail),
                "torques when standing",
                fmt::format("the largest share of a torque limit held after 10 s on flat ground: {:.0f}% ({}){}",
                            100 * worst, worst_name,
                            worst < 0.6 ? "" : worst < 0.99 ? ": little left for walking" : ": at the limit"));
  }
  if (!video_path.empty()) {
    if (JointVideo(*world, video_path, &error)) {
      fmt::print("joint directions: {} (each actuated joint swings +-0.3 rad in turn, positive first)\n",
                 video_path);
    } else {
      report.Line(Verdict::kFail, "joint video", error);
    }
  }
  SuggestGains(asset, *world, torques, &report);
  SuggestPolicy(asset, *world, &report);
  const int fails = report.count(Verdict::kFail), warns = report.count(Verdict::kWarn);
  fmt::print("{}: {} passed, {} warned, {} failed\n", fails ? "FAILED" : "OK", report.count(Verdict::kPass), warns,
             fails);
  return fails ? kFailedCheck : kOk;
}

}  // namespace

void RegisterRobot(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("robot", "Check a robot folder before training on it");
  cmd->require_subcommand(1);
  auto* check = cmd->add_subcommand(
      "check", "Load a robot and judge it: masses, DoF, timestep and solver, foot contact, the keyframe's feet, policy "
               "ranges vs joint limits, standing 10 s on flat and +-5 deg, torques when standing. Exit 0 only when "
               "nothing fails (3 when something does)");
  auto name = std::make_shared<std::string>();
  auto video = std::make_shared<std::string>();
  check->add_option("--robot", *name, "Robot name or folder with robot.toml")->required();
  check->add_option("--video", *video,
                    "Also record an MP4 that swings each actuated joint in turn from the stand pose, positive first "
                    "(offscreen; no display needed)");
  check->callback([name, video, exit_code] {
    std::string error;
    if (!video->empty() && (!io::CheckOutputFile(*video, {}, true, &error) || !EnsureDisplayForVideo())) {
      if (!error.empty()) PrintError(error);
      *exit_code = kError;
      return;
    }
    *exit_code = RobotCheck(*name, *video);
  });
}

}  // namespace cascade::app
