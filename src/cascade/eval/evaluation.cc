#include "cascade/eval/evaluation.h"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>

#include "cascade/io/files.h"
#include "cascade/io/plot.h"
#include "cascade/math/angle.h"
#include "cascade/rollout/rollout.h"

namespace cascade::eval {
namespace {

using math::kPi;

using Truth = rollout::TrueBase;

using math::WrapAngle;

Sample MakeSample(const sim::Simulation& sim, const Truth& truth, const control::CascadeController& controller,
                  const control::VelocityCommand& command, long steps, const std::vector<double>& torques) {
  const control::ControllerStatus& s = controller.status();
  Sample out;
  out.t = sim.time();
  out.position = truth.position;
  out.rpy = truth.rpy;
  out.velocity = truth.velocity_heading;
  out.vbar_x = s.velocity.vbar_x;
  out.vbar_y = s.velocity.vbar_y;
  out.step_vx = s.step_average_x;
  out.step_vy = s.step_average_y;
  out.command = command;
  out.stance = s.stance;
  out.phase = s.phase;
  out.steps = steps;
  out.push_force = sim.push_force();
  const std::vector<robot::ActuatorIndex>& actuators = sim.index().actuators;
  out.q.resize(actuators.size());
  out.qd.resize(actuators.size());
  for (size_t a = 0; a < actuators.size(); ++a) {
    out.q[a] = sim.data()->qpos[actuators[a].qpos];
    out.qd[a] = sim.data()->qvel[actuators[a].dof];
  }
  out.q_ref = controller.reference();
  out.torque = torques;
  return out;
}

void Summarize(const sim::Vec3& end, const sim::Vec3& start, const control::CascadeController& controller,
               double tracking_start, EvalResult* r) {
  Summary& s = r->summary;
  s.steps = static_cast<long>(r->step_samples.size());
  s.policy_queries = controller.status().policy_queries;
  s.tracking_start_s = tracking_start;
  SummarizeTracking(r->step_samples, &s);
  s.mean_step_duration_s = s.steps > 0 ? r->step_samples.back().t / static_cast<double>(s.steps) : NAN;
  s.final_position = end;
  s.distance_m = std::hypot(end[0] - start[0], end[1] - start[1]);
}

}  // namespace

nlohmann::ordered_json GaitJson(const control::GaitStats& g) {
  auto number = [](double x) { return std::isnan(x) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(x); };
  return {{"steps", g.steps},
          {"steps_ended_by_ground", g.ended_by[static_cast<size_t>(control::StepEnd::kGround)]},
          {"steps_ended_by_min_phase", g.ended_by[static_cast<size_t>(control::StepEnd::kMinPhase)]},
          {"steps_ended_by_max_phase", g.ended_by[static_cast<size_t>(control::StepEnd::kMaxPhase)]},
          {"guard_fraction", g.GuardFraction()},
          {"mean_guard_hold_s", g.mean_guard_hold_s},
          {"mean_step_duration_s", g.mean_step_duration_s},
          {"median_swing_clearance_m", number(g.median_swing_clearance_m)},
          {"mean_pelvis_height_m", g.mean_pelvis_height_m}};
}

namespace {

const char* KindName(sim::TerrainSpec::Kind k) {
  switch (k) {
    case sim::TerrainSpec::Kind::kFlat: return "flat";
    case sim::TerrainSpec::Kind::kSlope: return "slope";
    case sim::TerrainSpec::Kind::kRough: return "rough";
  }
  return "flat";
}

std::vector<std::string> TimeseriesColumns(const std::vector<std::string>& joints) {
  std::vector<std::string> c = {"t",      "x",      "y",      "z",      "roll",        "pitch",   "yaw",
                                "vx",     "vy",     "vz",     "vbar_x", "vbar_y",      "step_vx", "step_vy",
                                "vx_cmd", "vy_cmd", "heading_cmd",    "stance",      "phase",   "steps",
                                "push_fx", "push_fy", "push_fz"};
  for (const std::string& j : joints) {
    c.push_back("q_" + j);
    c.push_back("qref_" + j);
    c.push_back("u_" + j);
  }
  return c;
}

const std::vector<std::string>& StepsColumns() {
  static const std::vector<std::string> c = {"t",           "step", "vx",  "vy",        "vx_cmd",
                                             "vy_cmd",      "heading_cmd", "yaw", "yaw_error", "tracked"};
  return c;
}

std::string JoinRow(const std::vector<std::string>& columns) {
  std::string line;
  for (const std::string& c : columns) line += (line.empty() ? "" : ",") + c;
  return line + "\n";
}

// gnuplot counts columns from 1.
size_t Column(const std::vector<std::string>& columns, const std::string& name) {
  return static_cast<size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin()) + 1;
}

}  // namespace

void SummarizeTracking(const std::vector<StepSample>& steps, Summary* summary) {
  Summary& s = *summary;
  s.vx_max_error = s.vy_max_error = s.yaw_max_error = 0;
  double ex2 = 0, ey2 = 0, eyaw2 = 0;
  long n = 0;
  for (const StepSample& p : steps) {
    if (!p.tracked) continue;
    const double ex = p.vx - p.command.vx, ey = p.vy - p.command.vy;
    ex2 += ex * ex;
    ey2 += ey * ey;
    eyaw2 += p.yaw_error * p.yaw_error;
    s.vx_max_error = std::max(s.vx_max_error, std::abs(ex));
    s.vy_max_error = std::max(s.vy_max_error, std::abs(ey));
    s.yaw_max_error = std::max(s.yaw_max_error, std::abs(p.yaw_error));
    ++n;
  }
  s.tracked_steps = n;
  const double count = static_cast<double>(n);
  s.vx_rmse = n > 0 ? std::sqrt(ex2 / count) : NAN;
  s.vy_rmse = n > 0 ? std::sqrt(ey2 / count) : NAN;
  s.yaw_rmse = n > 0 ? std::sqrt(eyaw2 / count) : NAN;
  if (n == 0) s.vx_max_error = s.vy_max_error = s.yaw_max_error = NAN;
}

namespace {

// Records a scenario run tick by tick: it starts the pushes and moves the command along
// the schedule before each tick, keeps a sample every sample_period and one per stance
// switch, the gait statistics, and at the end the final (or fall) state.
class ScenarioRecorder final : public rollout::Observer {
 public:
  ScenarioRecorder(const Scenario& scenario, const EvalOptions& options, const std::vector<int>& push_bodies,
                   double dt, control::CascadeController& controller, EvalResult* result)
      : scenario_(scenario),
        options_(options),
        push_bodies_(push_bodies),
        controller_(controller),
        r_(*result),
        every_(std::max(1L, std::lround(options.sample_period / dt))) {}

  long every() const { return every_; }
  const sim::Vec3& end_position() const { return end_; }
  control::GaitStats gait() const { return gait_.Result(); }

  void ResetGait(sim::Simulation& sim) {
    const sim::TerrainHeight& ground = sim.world().height();
    const sim::Measurements& m0 = sim.Measure();
    gait_.Reset(m0, ground(m0.foot[robot::kLeft].position[0], m0.foot[robot::kLeft].position[1]),
                ground(m0.foot[robot::kRight].position[0], m0.foot[robot::kRight].position[1]));
  }

  bool OnStart(rollout::Rollout& run, std::string*) override {
    truth_ = rollout::MeasureTrueBase(run.sim());
    end_ = truth_.position;
    return true;
  }

  void BeforeTick(rollout::Rollout& run) override {
    sim::Simulation& sim = run.sim();
    const double t = run.tick_time();
    const double dt = sim.model()->opt.timestep;
    truth_ = rollout::MeasureTrueBase(sim);
    // A push starts at the first tick at (or within half a step of) its start time.
    while (next_push_ < scenario_.pushes.size() && t >= scenario_.pushes[next_push_].start - 0.5 * dt) {
      const PushSpec& p = scenario_.pushes[next_push_];
      sim::Vec3 force = p.force;
      if (p.frame == PushFrame::kHeading) {
        const double c = std::cos(truth_.rpy[2]), s = std::sin(truth_.rpy[2]);
        force = {c * p.force[0] - s * p.force[1], s * p.force[0] + c * p.force[1], p.force[2]};
      }
      sim.Push(force, p.duration, {0, 0, 0}, push_bodies_[next_push_]);
      ++r_.summary.pushes;
      ++next_push_;
    }
    command_ = CommandAt(scenario_, t);
    controller_.SetCommand(command_);
  }

  void OnTick(rollout::Rollout& run) override {
    const sim::Simulation& sim = run.sim();
    const double t = run.tick_time();
    const sim::TerrainHeight& ground = sim.world().height();
    const sim::Measurements& measured = run.measured();
    const control::ControllerStatus& s = controller_.status();
    const sim::Vec3& swing_foot = measured.foot[s.stance == robot::kRight ? robot::kLeft : robot::kRight].position;
    gait_.Tick(s, measured, ground(truth_.position[0], truth_.position[1]), ground(swing_foot[0], swing_foot[1]));
    if (s.switched) {
      ++steps_;
      StepSample p;
      p.t = t;
      p.step = steps_;
      p.vx = s.step_average_x;
      p.vy = s.step_average_y;
      p.command = command_;
      p.yaw = truth_.rpy[2];
      p.yaw_error = WrapAngle(truth_.rpy[2] - command_.heading);
      p.tracked = t >= options_.tracking_start;
      r_.step_samples.push_back(p);
    }
    if (options_.record_time_series && run.ticks() % every_ == 0) {
      r_.samples.push_back(MakeSample(sim, truth_, controller_, command_, steps_, run.torques()));
    }
  }

  void OnEnd(rollout::Rollout& run) override {
    const sim::Simulation& sim = run.sim();
    const double t = run.tick_time();
    Summary& summary = r_.summary;
    // To the microsecond: the sum of time steps carries round-off in the last digits.
    summary.time_survived_s = std::round(t * 1e6) / 1e6;
    if (run.end() == rollout::End::kUnstable) {
      // MuJoCo has reset the state (time too): the run ends at the last state it had.
      summary.fell = true;
      summary.unstable = sim.InstabilityDescription();
      end_ = truth_.position;
      return;
    }
    // The end of the duration, or a fall: the last row is the state then, so the series
    // covers exactly the time survived.
    const Truth truth = rollout::MeasureTrueBase(sim);
    if (options_.record_time_series) {
      r_.samples.push_back(MakeSample(sim, truth, controller_, CommandAt(scenario_, t), steps_, run.torques()));
    }
    summary.fell = rollout::HasFallen(sim, truth.position, truth.rpy);
    end_ = truth.position;
  }

 private:
  const Scenario& scenario_;
  const EvalOptions& options_;
  const std::vector<int>& push_bodies_;
  control::CascadeController& controller_;
  EvalResult& r_;
  control::GaitStatistics gait_;
  long every_;  // Ticks between time-series samples.
  Truth truth_;  // The true base state at the start of the current tick.
  control::VelocityCommand command_;
  size_t next_push_ = 0;
  long steps_ = 0;
  sim::Vec3 end_{};
};

}  // namespace

bool RunScenario(const robot::RobotAsset& robot, const policy::Policy& policy, const Scenario& scenario,
                 const EvalOptions& options, EvalResult* result, std::string* error) {
  EvalResult r;
  r.scenario = scenario;
  r.scenario.terrain = TerrainFor(scenario);
  control::RegulatorSpec regulation;
  if (!control::ReadRegulatorSpec(robot.description, &regulation, error)) return false;
  std::unique_ptr<sim::World> world = sim::World::Create(robot, r.scenario.terrain, error);
  if (!world) return false;
  std::vector<int> push_bodies;
  for (size_t i = 0; i < scenario.pushes.size(); ++i) {
    const std::string& name = scenario.pushes[i].body;
    const int body = name.empty() ? world->index().base_body : mj_name2id(world->model(), mjOBJ_BODY, name.c_str());
    if (body < 0) {
      *error = fmt::format("{}: push[{}].body: robot {} has no body '{}'", scenario.source, i, robot.description.name,
                           name);
      return false;
    }
    const mjModel* m = world->model();
    if (body == 0 || m->body_rootid[body] != m->body_rootid[world->index().base_body]) {
      *error = fmt::format("{}: push[{}].body: '{}' is not part of robot {} (a push acts on one of its bodies)",
                           scenario.source, i, name, robot.description.name);
      return false;
    }
    push_bodies.push_back(body);
    if (name.empty()) r.scenario.pushes[i].body = robot.description.base_body;
  }
  sim::Simulation sim(*world, SimOptionsFor(scenario));
  if (scenario.mismatch.randomize) sim.Randomize(scenario.mismatch.randomize_seed);
  sim.ResetToStand(0, 0, CommandAt(scenario, 0).heading);
  control::CascadeController controller(sim.model(), sim.index(), sim.description(), regulation, policy);

  for (const robot::ActuatorIndex& a : sim.index().actuators) r.joints.push_back(a.name);
  Summary& summary = r.summary;
  summary.robot = robot.description.name;
  summary.robot_set = robot.set;
  summary.scenario = scenario.name;
  summary.scenario_source = scenario.source;
  summary.policy = options.policy_path;
  summary.duration_s = scenario.duration;
  summary.terrain = sim::DescribeTerrain(r.scenario.terrain);

  const double dt = sim.model()->opt.timestep;
  const long ticks = std::lround(scenario.duration / dt);
  const sim::Vec3 start = rollout::MeasureTrueBase(sim).position;
  controller.SetCommand(CommandAt(scenario, 0));
  controller.Reset(sim.Measure());
  ScenarioRecorder recorder(scenario, options, push_bodies, dt, controller, &r);
  recorder.ResetGait(sim);

  rollout::Rollout run(sim, controller);
  rollout::FallTerminator fall;
  run.AddObserver(&fall);
  run.AddObserver(&recorder);
  for (rollout::Observer* o : options.observers) run.AddObserver(o);
  if (options.record_time_series) r.samples.reserve(static_cast<size_t>(ticks / recorder.every() + 2));
  if (!run.Start(ticks, error)) return false;
  run.Run();
  Summarize(recorder.end_position(), start, controller, options.tracking_start, &r);
  r.summary.gait = recorder.gait();
  *result = std::move(r);
  return true;
}

namespace {

nlohmann::ordered_json MismatchJson(const MismatchSpec& m) {
  nlohmann::ordered_json j = {
      {"mass_scale", m.mass_scale}, {"com_scale", m.com_scale}, {"friction_scale", m.friction_scale}};
  // Only when on, so that the summaries of scenarios without it keep their content.
  if (m.randomize) {
    j["randomize"] = true;
    j["randomize_seed"] = m.randomize_seed;
  }
  return j;
}

}  // namespace

nlohmann::ordered_json SummaryJson(const EvalResult& result) {
  const Summary& s = result.summary;
  const Scenario& sc = result.scenario;
  nlohmann::ordered_json commands = nlohmann::ordered_json::array();
  for (const CommandKeyframe& k : sc.command) {
    commands.push_back({{"t", k.t}, {"vx", k.vx}, {"vy", k.vy}, {"heading", k.heading}});
  }
  nlohmann::ordered_json pushes = nlohmann::ordered_json::array();
  for (const PushSpec& p : sc.pushes) {
    pushes.push_back({{"start", p.start},
                      {"duration", p.duration},
                      {"force", p.force},
                      {"frame", p.frame == PushFrame::kWorld ? "world" : "heading"},
                      {"body", p.body}});
  }
  const sim::TerrainSpec& t = sc.terrain;
  nlohmann::ordered_json terrain = {{"kind", KindName(t.kind)}, {"friction", t.friction}, {"half_size", t.half_size}};
  if (t.kind == sim::TerrainSpec::Kind::kSlope) {
    terrain["degrees"] = t.slope_deg;
    terrain["heading"] = t.slope_heading;
  } else if (t.kind == sim::TerrainSpec::Kind::kRough) {
    terrain["amplitude"] = t.amplitude;
    terrain["wavelength"] = t.wavelength;
    terrain["seed"] = t.seed;
  }
  // NaN (no tracked steps) is null.
  auto number = [](double x) { return std::isnan(x) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(x); };
  nlohmann::ordered_json j = {
      {"robot", s.robot},
      {"scenario", s.scenario},
      {"scenario_source", s.scenario_source},
      {"policy", s.policy},
      {"duration_s", s.duration_s},
      {"fell", s.fell},
      {"unstable", s.unstable.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s.unstable)},
      {"time_survived_s", s.time_survived_s},
      {"steps", s.steps},
      {"policy_queries", s.policy_queries},
      {"tracked_steps", s.tracked_steps},
      {"tracking_start_s", s.tracking_start_s},
      {"vx_rmse", number(s.vx_rmse)},
      {"vy_rmse", number(s.vy_rmse)},
      {"yaw_rmse", number(s.yaw_rmse)},
      {"vx_max_error", number(s.vx_max_error)},
      {"vy_max_error", number(s.vy_max_error)},
      {"yaw_max_error", number(s.yaw_max_error)},
      {"mean_step_duration_s", number(s.mean_step_duration_s)},
      {"final_position", s.final_position},
      {"distance_m", s.distance_m},
      {"pushes", s.pushes},
      {"terrain", s.terrain},
      {"gait", GaitJson(s.gait)},
      {"scenario_as_run",
       {{"name", sc.name},
        {"description", sc.description},
        {"duration", sc.duration},
        {"command", commands},
        {"push", pushes},
        {"terrain", terrain},
        {"mismatch", MismatchJson(sc.mismatch)},
        {"noise",
         {{"joint_pos", sc.noise.joint_pos},
          {"joint_vel", sc.noise.joint_vel},
          {"orientation", sc.noise.orientation},
          {"gyro", sc.noise.gyro},
          {"velocity", sc.noise.velocity}}},
        {"actuator_delay", sc.actuator_delay},
        {"seed", sc.seed}}}};
  if (!s.robot_set.empty()) j["robot_set"] = s.robot_set;
  return j;
}

std::string TimeseriesCsv(const EvalResult& result) {
  std::string out = JoinRow(TimeseriesColumns(result.joints));
  auto it = std::back_inserter(out);
  for (const Sample& s : result.samples) {
    fmt::format_to(it, "{:.4f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f}", s.t, s.position[0],
                   s.position[1], s.position[2], s.rpy[0], s.rpy[1], s.rpy[2], s.velocity[0], s.velocity[1],
                   s.velocity[2]);
    fmt::format_to(it, ",{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{},{:.4f},{},{:.3f},{:.3f},{:.3f}", s.vbar_x,
                   s.vbar_y, s.step_vx, s.step_vy, s.command.vx, s.command.vy, s.command.heading,
                   s.stance == robot::kRight ? "R" : "L", s.phase, s.steps, s.push_force[0], s.push_force[1],
                   s.push_force[2]);
    for (size_t a = 0; a < s.q.size(); ++a) {
      fmt::format_to(it, ",{:.5f},{:.5f},{:.3f}", s.q[a], s.q_ref[a], s.torque[a]);
    }
    out += '\n';
  }
  return out;
}

std::string StepsCsv(const EvalResult& result) {
  std::string out = JoinRow(StepsColumns());
  auto it = std::back_inserter(out);
  // Enough digits that the errors recomputed from this file match the summary.
  for (const StepSample& p : result.step_samples) {
    fmt::format_to(it, "{:.4f},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{}\n", p.t, p.step, p.vx, p.vy,
                   p.command.vx, p.command.vy, p.command.heading, p.yaw, p.yaw_error, p.tracked ? 1 : 0);
  }
  return out;
}

bool WriteEvaluation(const EvalResult& result, const std::string& folder, std::string* error) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec || !std::filesystem::is_directory(folder, ec)) {
    *error = folder + ": cannot create the folder (" + ec.message() + ")";
    return false;
  }
  const std::string dir = folder + "/";
  // summary.json last: a folder holding it holds the whole evaluation (a full disk on the
  // way leaves the earlier summary, if any, and says which file failed).
  return io::WriteFileAtomically(dir + kTimeseriesFile, TimeseriesCsv(result), error) &&
         io::WriteFileAtomically(dir + kStepsFile, StepsCsv(result), error) &&
         io::WriteFileAtomically(dir + kSummaryFile, SummaryJson(result).dump(2) + "\n", error);
}

bool WritePlots(const EvalResult& result, const std::string& folder, std::string* error) {
  const Summary& s = result.summary;
  const std::vector<std::string> ts = TimeseriesColumns(result.joints);
  const std::vector<std::string>& st = StepsColumns();
  const std::string series = io::GnuplotQuote(kTimeseriesFile);
  const std::string steps = io::GnuplotQuote(kStepsFile);
  const bool have_steps = !result.step_samples.empty();
  std::string policy = std::filesystem::path(s.policy).filename().string();
  const std::string title = fmt::format("{}, scenario {}{}{}", s.robot, s.scenario, policy.empty() ? "" : ", policy ",
                                        policy);
  std::string gp = fmt::format(
      "# Written by cascade eval: the plots of this evaluation folder.\n"
      "# Redraw them with: cd <this folder> && gnuplot plots.gp  (then rename the .png.part files)\n"
      "set datafile separator ','\n"
      "set grid\n"
      "set xrange [0:{}]\n",
      std::max(s.duration_s, 1e-3));
  // Marks shared by every panel: pushes shaded, the start of tracking, the fall.
  int object = 1;
  for (const PushSpec& p : result.scenario.pushes) {
    if (p.start > s.time_survived_s) continue;
    gp += fmt::format("set object {} rect from {}, graph 0 to {}, graph 1 behind fc rgb '#fdd0a2' fs solid 0.7 "
                      "noborder\n",
                      object++, p.start, p.start + p.duration);
  }
  gp += fmt::format("set arrow 1 from {0}, graph 0 to {0}, graph 1 nohead lc rgb '#999999' dt 3\n",
                    result.summary.tracking_start_s);
  if (s.fell) {
    gp += fmt::format("set arrow 2 from {0}, graph 0 to {0}, graph 1 nohead lw 2 lc rgb '#cb181d'\n",
                      s.time_survived_s);
  }

  // Fig. 7: commanded against per-step average velocity.
  gp += io::GnuplotPngTerminal(1200, 700);
  gp += fmt::format("set output '{}.part'\n", kVelocityPlot);
  gp += fmt::format("set multiplot layout 2,1 title {} noenhanced\n", io::GnuplotQuote(fmt::format(
                                                               "{}: vx_rmse {:.3f} m/s, vy_rmse {:.3f} m/s{}", title,
                                                               s.vx_rmse, s.vy_rmse, s.fell ? ", FELL" : "")));
  // Fixed margins line the panels' time axes up whatever their key widths.
  gp += "set key outside right top vertical\nset lmargin 10\nset rmargin 24\n";
  for (const char* axis : {"x", "y"}) {
    gp += fmt::format("set ylabel 'v_{} (m/s)'\n", axis);
    gp += std::string(axis) == "y" ? "set xlabel 'time (s)'\n" : "unset xlabel\n";
    gp += fmt::format("plot {} skip 1 using 1:{} with lines lw 2 lc rgb '#252525' title 'commanded', \\\n", series,
                      Column(ts, fmt::format("v{}_cmd", axis)));
    gp += fmt::format("     {} skip 1 using 1:{} with lines lw 1 lc rgb '#9ecae1' title 'running average'", series,
                      Column(ts, fmt::format("vbar_{}", axis)));
    if (have_steps) {
      gp += fmt::format(", \\\n     {} skip 1 using 1:{} with fsteps lw 2 lc rgb '#2171b5' title 'per-step average', "
                        "\\\n     {} skip 1 using 1:{} with points pt 7 ps 0.5 lc rgb '#2171b5' notitle",
                        steps, Column(st, fmt::format("v{}", axis)), steps, Column(st, fmt::format("v{}", axis)));
    }
    gp += "\n";
  }
  gp += "unset multiplot\n";

  // Every actuated joint: angle and regulated reference.
  const size_t n = result.joints.size();
  const size_t cols = std::min<size_t>(5, std::max<size_t>(1, n));
  const size_t rows = (n + cols - 1) / cols;
  gp += io::GnuplotPngTerminal(static_cast<int>(320 * cols), static_cast<int>(60 + 230 * std::max<size_t>(1, rows)));
  gp += fmt::format("set output '{}.part'\n", kJointsPlot);
  gp += fmt::format("set multiplot layout {},{} title {} noenhanced\n", std::max<size_t>(1, rows), cols,
                    io::GnuplotQuote(title + ": joint angle q (solid) and reference (dashed), rad"));
  gp += "unset ylabel\nset xlabel 'time (s)'\nset key off\nunset lmargin\nunset rmargin\n";
  for (const std::string& j : result.joints) {
    gp += fmt::format("set title {} noenhanced\n", io::GnuplotQuote(j));
    gp += fmt::format("plot {0} skip 1 using 1:{1} with lines lw 1.5 lc rgb '#2171b5', {0} skip 1 using 1:{2} with "
                      "lines dt 2 lc rgb '#d94801'\n",
                      series, Column(ts, "q_" + j), Column(ts, "qref_" + j));
  }
  gp += "unset multiplot\nunset title\n";

  // The base: height, tilt, heading.
  gp += io::GnuplotPngTerminal(1200, 800);
  gp += fmt::format("set output '{}.part'\n", kBasePlot);
  gp += fmt::format("set multiplot layout 3,1 title {} noenhanced\n", io::GnuplotQuote(title + ": base"));
  gp += "set key outside right top vertical\nunset xlabel\nset lmargin 10\nset rmargin 24\n";
  gp += fmt::format("set ylabel 'z (m)'\nplot {} skip 1 using 1:{} with lines lw 2 lc rgb '#2171b5' title 'base "
                    "height (world)'\n",
                    series, Column(ts, "z"));
  gp += fmt::format("set ylabel 'rad'\nplot {0} skip 1 using 1:{1} with lines lw 1.5 lc rgb '#2171b5' title 'roll', "
                    "{0} skip 1 using 1:{2} with lines lw 1.5 lc rgb '#d94801' title 'pitch'\n",
                    series, Column(ts, "roll"), Column(ts, "pitch"));
  gp += fmt::format("set xlabel 'time (s)'\nplot {0} skip 1 using 1:{1} with lines lw 2 lc rgb '#252525' title "
                    "'commanded heading', {0} skip 1 using 1:{2} with lines lw 1.5 lc rgb '#2171b5' title 'yaw'\n",
                    series, Column(ts, "heading_cmd"), Column(ts, "yaw"));
  gp += "unset multiplot\n";

  const std::string dir = folder + "/";
  if (!io::WriteFileAtomically(dir + kPlotScriptFile, gp, error)) return false;
  return io::RunGnuplot(folder, kPlotScriptFile, {kVelocityPlot, kJointsPlot, kBasePlot}, error);
}

}  // namespace cascade::eval
