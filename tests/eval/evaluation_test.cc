// Tests for running scenarios: each scenario key reaches the simulation (pushes change the
// momentum by their impulse, slopes tilt the ground by their angle, the command profile
// reaches the controller, noise, delay and mismatch reach the Simulation), runs are
// deterministic, and the evaluation folder (summary.json, timeseries.csv, steps.csv, the
// plots) is complete and consistent. Real, short runs of the shipped hand-made Cassie
// policy, which steps in place.
#include "cascade/eval/evaluation.h"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cascade/control/motion_policy.h"
#include "cascade/math/angle.h"
#include "support/policies.h"
#include "support/robots.h"

namespace cascade::eval {
namespace {

using math::kPi;

using test::Cassie;
using test::StepInPlace;
const std::string kPolicyPath = test::StepInPlacePath();

Scenario Parse(const std::string& text) {
  Scenario s;
  std::string error;
  EXPECT_TRUE(ParseScenario(text, "test.toml", "test", &s, &error)) << error;
  return s;
}

// An observer made of two functions (either may be empty).
class Watch : public rollout::Observer {
 public:
  std::function<void(const sim::Simulation&)> begin;
  std::function<void(const sim::Simulation&, const control::CascadeController&)> after;
  bool OnStart(rollout::Rollout& run, std::string*) override {
    if (begin) begin(run.sim());
    return true;
  }
  void OnStep(rollout::Rollout& run) override {
    if (after) after(run.sim(), *run.walking());
  }
};

EvalResult Evaluate(const Scenario& scenario, rollout::Observer* observer = nullptr) {
  EvalOptions options;
  options.policy_path = kPolicyPath;
  if (observer) options.observers = {observer};
  EvalResult result;
  std::string error;
  EXPECT_TRUE(RunScenario(Cassie(), StepInPlace(), scenario, options, &result, &error)) << error;
  return result;
}

// A CSV file as a header and rows of fields.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  size_t Column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return i;
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double Number(size_t row, const std::string& name) const { return std::stod(rows[row][Column(name)]); }
};

Csv ReadCsv(const std::string& path) {
  Csv csv;
  std::istringstream in(test::ReadText(path));
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> fields;
    std::stringstream s(l);
    for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
    return fields;
  };
  if (std::getline(in, line)) csv.header = split(line);
  while (std::getline(in, line)) csv.rows.push_back(split(line));
  return csv;
}

bool IsPng(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in.good() && std::string(magic, 8) == "\x89PNG\r\n\x1a\n";
}

// Linear momentum of the robot, from MuJoCo's body COM velocities (the state the last
// mj_step started from).
sim::Vec3 Momentum(const sim::Simulation& sim) {
  const mjModel* m = sim.model();
  sim::Vec3 p{0, 0, 0};
  for (int b = 1; b < m->nbody; ++b) {
    double v[6];
    mj_objectVelocity(m, sim.data(), mjOBJ_BODY, b, v, 0);
    for (int k = 0; k < 3; ++k) p[k] += m->body_mass[b] * v[3 + k];
  }
  return p;
}

// The main check of the whole chain: a short real evaluation that does not fall, written
// to a folder whose files agree with each other and with the result.
TEST(EvaluationTest, StepInPlaceWritesAConsistentEvaluationFolder) {
  const Scenario scenario = Parse("name = \"short_in_place\"\nduration = 4\n");
  const EvalResult r = Evaluate(scenario);
  const Summary& s = r.summary;
  EXPECT_FALSE(s.fell);
  EXPECT_NEAR(s.time_survived_s, 4, 1e-9);
  EXPECT_GE(s.steps, 6) << "Cassie steps about every 0.4 s";
  EXPECT_EQ(s.policy_queries, s.steps + 1);  // One at the start, one per switch.
  EXPECT_GT(s.tracked_steps, 0);
  EXPECT_LT(s.vx_rmse, 0.2);
  EXPECT_LT(s.vy_rmse, 0.2);
  EXPECT_LT(s.yaw_rmse, 0.3);
  EXPECT_LT(s.distance_m, 0.5) << "stepping in place";

  test::TempDir dir;
  const std::string out = dir / "eval";  // Created by WriteEvaluation.
  std::string error;
  ASSERT_TRUE(WriteEvaluation(r, out, &error)) << error;
  ASSERT_TRUE(WritePlots(r, out, &error)) << error;

  const nlohmann::json j = nlohmann::json::parse(test::ReadText(out + "/summary.json"));
  for (const char* key : {"robot", "scenario", "scenario_source", "policy", "duration_s", "fell", "time_survived_s",
                          "steps", "policy_queries", "tracked_steps", "vx_rmse", "vy_rmse", "yaw_rmse", "vx_max_error",
                          "vy_max_error", "yaw_max_error", "mean_step_duration_s", "final_position", "distance_m",
                          "pushes", "terrain", "scenario_as_run"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["robot"], "cassie");
  EXPECT_EQ(j["scenario"], "short_in_place");
  EXPECT_EQ(j["policy"], kPolicyPath);
  EXPECT_EQ(j["fell"], false);
  EXPECT_EQ(j["steps"], s.steps);
  EXPECT_EQ(j["pushes"], 0);
  EXPECT_EQ(j["terrain"], "flat");
  EXPECT_EQ(j["scenario_as_run"]["terrain"]["half_size"], 10);
  // The gait: every completed step has a cause, and the numbers are the Summary's.
  const nlohmann::json& gait = j["gait"];
  EXPECT_EQ(gait["steps"], s.gait.steps);
  EXPECT_EQ(s.gait.steps, s.steps) << "every switch ends a step";
  EXPECT_EQ(gait["steps_ended_by_ground"].get<long>() + gait["steps_ended_by_min_phase"].get<long>() +
                gait["steps_ended_by_max_phase"].get<long>(),
            s.gait.steps);
  EXPECT_DOUBLE_EQ(gait["guard_fraction"].get<double>(), s.gait.GuardFraction());
  EXPECT_DOUBLE_EQ(gait["mean_guard_hold_s"].get<double>(), s.gait.mean_guard_hold_s);
  EXPECT_GE(s.gait.mean_guard_hold_s, 0.0);
  EXPECT_LE(s.gait.mean_guard_hold_s, s.gait.mean_step_duration_s);
  EXPECT_GT(gait["median_swing_clearance_m"].get<double>(), 0.0);
  EXPECT_NEAR(gait["mean_pelvis_height_m"].get<double>(), 0.97, 0.05);
  EXPECT_GT(gait["mean_step_duration_s"].get<double>(), 0.1);

  // The time series: every 10 ms, then the final state; it ends at the time survived.
  const Csv ts = ReadCsv(out + "/timeseries.csv");
  ASSERT_GE(ts.rows.size(), 2u);
  for (const std::string& joint : r.joints) {
    for (const char* prefix : {"q_", "qref_", "u_"}) ts.Column(prefix + joint);
  }
  for (const char* c : {"t", "x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vbar_x", "vbar_y", "step_vx",
                        "step_vy", "vx_cmd", "vy_cmd", "heading_cmd", "stance", "phase", "steps", "push_fx",
                        "push_fy", "push_fz"}) {
    ts.Column(c);
  }
  EXPECT_EQ(ts.header.size(), 23 + 3 * r.joints.size());
  EXPECT_EQ(ts.rows.size(), 401u);  // t = 0, 0.01, ..., 3.99 and the final 4.00.
  for (size_t i = 0; i < ts.rows.size(); ++i) {
    ASSERT_EQ(ts.rows[i].size(), ts.header.size()) << "row " << i;
    EXPECT_NEAR(ts.Number(i, "t"), 0.01 * static_cast<double>(i), 1e-9) << "row " << i;
  }
  const double last_t = ts.Number(ts.rows.size() - 1, "t");
  EXPECT_NEAR(last_t, j["time_survived_s"].get<double>(), 0.01);
  EXPECT_EQ(ts.Number(ts.rows.size() - 1, "steps"), static_cast<double>(s.steps));

  // The per-step samples: one per switch; the errors recomputed from them match.
  const Csv st = ReadCsv(out + "/steps.csv");
  ASSERT_EQ(static_cast<long>(st.rows.size()), j["steps"].get<long>());
  double ex2 = 0, ey2 = 0, eyaw2 = 0;
  long tracked = 0;
  for (size_t i = 0; i < st.rows.size(); ++i) {
    const double t = st.Number(i, "t");
    EXPECT_EQ(st.Number(i, "tracked") == 1, t >= 2.0) << "row " << i;
    EXPECT_EQ(st.Number(i, "step"), static_cast<double>(i + 1));
    if (i > 0) {
      EXPECT_GT(t, st.Number(i - 1, "t"));
    }
    // The first time series row after the switch shows this step's average.
    const size_t row = static_cast<size_t>(std::ceil(t / 0.01 - 1e-9));
    if (row < ts.rows.size() - 1 && (i + 1 == st.rows.size() || st.Number(i + 1, "t") > ts.Number(row, "t"))) {
      EXPECT_NEAR(ts.Number(row, "step_vx"), st.Number(i, "vx"), 1e-5) << "step " << i;
      EXPECT_NEAR(ts.Number(row, "step_vy"), st.Number(i, "vy"), 1e-5) << "step " << i;
    }
    if (st.Number(i, "tracked") != 1) continue;
    ex2 += std::pow(st.Number(i, "vx") - st.Number(i, "vx_cmd"), 2);
    ey2 += std::pow(st.Number(i, "vy") - st.Number(i, "vy_cmd"), 2);
    const double yaw_error = std::remainder(st.Number(i, "yaw") - st.Number(i, "heading_cmd"), 2 * kPi);
    EXPECT_NEAR(yaw_error, st.Number(i, "yaw_error"), 1e-7);
    eyaw2 += yaw_error * yaw_error;
    ++tracked;
  }
  ASSERT_GT(tracked, 0);
  EXPECT_EQ(j["tracked_steps"], tracked);
  const double n = static_cast<double>(tracked);
  EXPECT_NEAR(std::sqrt(ex2 / n), j["vx_rmse"].get<double>(), 1e-6);
  EXPECT_NEAR(std::sqrt(ey2 / n), j["vy_rmse"].get<double>(), 1e-6);
  EXPECT_NEAR(std::sqrt(eyaw2 / n), j["yaw_rmse"].get<double>(), 1e-6);

  for (const char* png : {kVelocityPlot, kJointsPlot, kBasePlot}) EXPECT_TRUE(IsPng(out + "/" + png)) << png;
  EXPECT_FALSE(test::ReadText(out + "/" + kPlotScriptFile).empty());
}

TEST(EvaluationTest, IsDeterministic) {
  const Scenario scenario = Parse(R"(
duration = 1.5
seed = 3
[[command]]
vx = 0.1
[noise]
joint_pos = 0.002
velocity = 0.02
)");
  const EvalResult a = Evaluate(scenario), b = Evaluate(scenario);
  EXPECT_EQ(TimeseriesCsv(a), TimeseriesCsv(b));
  EXPECT_EQ(StepsCsv(a), StepsCsv(b));
  EXPECT_EQ(SummaryJson(a).dump(), SummaryJson(b).dump());
}

// A hard shove falls the robot: the run ends there, the series ends at the fall, and no
// step counted in the errors (the fall is before the 2 s tracking start).
TEST(EvaluationTest, AFallEndsTheRunAtTheFall) {
  const Scenario scenario = Parse("duration = 5\n[[push]]\nstart = 0.5\nduration = 0.2\nforce = [600, 0, 0]\n");
  const EvalResult r = Evaluate(scenario);
  const Summary& s = r.summary;
  ASSERT_TRUE(s.fell);
  EXPECT_GT(s.time_survived_s, 0.5);
  EXPECT_LT(s.time_survived_s, 2.0);
  EXPECT_NEAR(r.samples.back().t, s.time_survived_s, 1e-6);
  EXPECT_EQ(s.tracked_steps, 0);
  EXPECT_TRUE(std::isnan(s.vx_rmse));
  const auto j = SummaryJson(r);
  EXPECT_EQ(j["fell"], true);
  EXPECT_TRUE(j["vx_rmse"].is_null());
  EXPECT_TRUE(j["yaw_rmse"].is_null());
  EXPECT_EQ(j["pushes"], 1);
}

// A push that blows the simulation up: MuJoCo resets the state (time too), and the run must
// end there, reported as unstable, with the time and place of the last sound state.
TEST(EvaluationTest, ADivergedSimulationEndsTheRunAndSaysSo) {
  // A file may not ask for it (push forces are bounded), so the struct is edited after parsing.
  Scenario scenario = Parse("duration = 3\n[[push]]\nstart = 1.0\nduration = 0.1\nforce = [1, 0, 0]\n");
  scenario.pushes[0].force[0] = 1e12;
  const EvalResult r = Evaluate(scenario);
  const Summary& s = r.summary;
  ASSERT_TRUE(s.fell);
  EXPECT_NE(s.unstable.find("MuJoCo: bad q"), std::string::npos) << s.unstable;
  EXPECT_NEAR(s.time_survived_s, 1.0, 0.01);
  EXPECT_LE(r.samples.back().t, s.time_survived_s + 1e-9);
  for (size_t i = 1; i < r.samples.size(); ++i) ASSERT_GT(r.samples[i].t, r.samples[i - 1].t) << "time went back";
  // The last sound state (within the sample period of the last sample), not MuJoCo's reset.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.final_position[i], r.samples.back().position[i], 0.01) << i;
  EXPECT_EQ(SummaryJson(r)["unstable"], s.unstable);
  // A run that does not diverge says so with null.
  EXPECT_TRUE(SummaryJson(Evaluate(Parse("duration = 0.2\n")))["unstable"].is_null());
}

// A push in the heading frame: the force is turned by the robot's yaw at the start, lasts
// its duration, and changes the robot's momentum by about force x duration (the ground
// also acts meanwhile).
TEST(EvaluationTest, PushChangesTheMomentumByItsImpulse) {
  const Scenario scenario = Parse(R"(
duration = 1.3
[[command]]
heading = 0.5
[[push]]
start = 1.0
duration = 0.01
force = [0, 2000, 0]
frame = "heading"
)");
  std::map<long, sim::Vec3> momentum;  // By the tick the state belongs to.
  std::vector<sim::Vec3> forces;
  double yaw_at_start = NAN;
  Watch watch;
  watch.after = [&](const sim::Simulation& sim, const control::CascadeController&) {
    const double dt = sim.model()->opt.timestep;
    const long tick = std::lround(sim.time() / dt) - 1;  // The derived quantities are of the step's start.
    momentum[tick] = Momentum(sim);
    if (tick == std::lround(1.0 / dt)) {
      yaw_at_start = sim::RollPitchYaw(sim.data()->xmat + 9 * sim.index().base_body)[2];
    }
    if (sim.data()->xfrc_applied[6 * sim.index().base_body + 1] != 0) {
      forces.push_back({sim.data()->xfrc_applied[6 * sim.index().base_body],
                        sim.data()->xfrc_applied[6 * sim.index().base_body + 1], 0});
    }
  };
  const EvalResult r = Evaluate(scenario, &watch);
  ASSERT_FALSE(r.summary.fell);
  EXPECT_EQ(r.summary.pushes, 1);
  ASSERT_EQ(forces.size(), 20u) << "0.01 s at 0.5 ms";
  const sim::Vec3 f = forces.front();
  EXPECT_NEAR(std::hypot(f[0], f[1]), 2000, 1e-9);
  // Heading-frame +y is the robot's left: yaw + 90 degrees (the yaw moved from 0.5 while
  // stepping, so compare with the yaw when the push started, to within what it turns in
  // a simulation step).
  EXPECT_NEAR(std::atan2(f[1], f[0]), yaw_at_start + kPi / 2, 1e-3);
  EXPECT_NEAR(yaw_at_start, 0.5, 0.2);
  const long start = 2000, end = 2020;
  ASSERT_TRUE(momentum.count(start) && momentum.count(end));
  for (int k = 0; k < 2; ++k) {
    const double impulse = f[k] * 0.01;
    EXPECT_NEAR(momentum[end][k] - momentum[start][k], impulse, 0.15 * 20.0) << "axis " << k;
  }
  // The time series shows the applied force in the row of the push, and only there.
  int rows_with_force = 0;
  for (const Sample& p : r.samples) {
    if (p.push_force[0] != 0 || p.push_force[1] != 0) {
      ++rows_with_force;
      EXPECT_NEAR(p.t, 1.0, 1e-9);
      EXPECT_NEAR(p.push_force[1], f[1], 1e-9);
    }
  }
  EXPECT_EQ(rows_with_force, 1);
}

TEST(EvaluationTest, PushActsOnTheNamedBody) {
  Scenario scenario = Parse("duration = 0.3\n[[push]]\nstart = 0.1\nduration = 0.05\nforce = [0, 0, 30]\n"
                            "body = \"left_tarsus\"\n");
  int pushed_ticks = 0;
  Watch watch;
  watch.after = [&](const sim::Simulation& sim, const control::CascadeController&) {
    const int tarsus = mj_name2id(sim.model(), mjOBJ_BODY, "left_tarsus");
    if (sim.data()->xfrc_applied[6 * tarsus + 2] == 30) ++pushed_ticks;
    EXPECT_EQ(sim.data()->xfrc_applied[6 * sim.index().base_body + 2], 0);
  };
  const EvalResult r = Evaluate(scenario, &watch);
  EXPECT_EQ(pushed_ticks, 100);
  EXPECT_EQ(SummaryJson(r)["scenario_as_run"]["push"][0]["body"], "left_tarsus");

  // A default body is recorded by name; an unknown one is an error naming the key.
  const EvalResult by_default = Evaluate(Parse("duration = 0.2\n[[push]]\nstart = 0.1\n"));
  EXPECT_EQ(SummaryJson(by_default)["scenario_as_run"]["push"][0]["body"], "pelvis");
  scenario.pushes[0].body = "no_such_body";
  EvalResult ignored;
  std::string error;
  EXPECT_FALSE(RunScenario(Cassie(), StepInPlace(), scenario, {}, &ignored, &error));
  EXPECT_EQ(error, "test.toml: push[0].body: robot cassie has no body 'no_such_body'");
  scenario.pushes[0].body = "world";  // MuJoCo's body 0: pushing it would move nothing.
  EXPECT_FALSE(RunScenario(Cassie(), StepInPlace(), scenario, {}, &ignored, &error));
  EXPECT_EQ(error, "test.toml: push[0].body: 'world' is not part of robot cassie (a push acts on one of its bodies)");
}

// Rays cast down at the terrain geom only (group 0; the robots' geoms are in groups 1, 3).
double RayHeight(const sim::Simulation& sim, double x, double y) {
  const mjtNum start[3] = {x, y, 5};
  const mjtNum down[3] = {0, 0, -1};
  const mjtByte groups[mjNGROUP] = {1, 0, 0, 0, 0, 0};
  int geom = -1;
  const mjtNum distance = mj_ray(sim.model(), sim.data(), start, down, groups, 1, -1, &geom);
  EXPECT_EQ(geom, mj_name2id(sim.model(), mjOBJ_GEOM, "terrain"));
  return 5 - distance;
}

class SlopeScenarioTest : public ::testing::TestWithParam<double> {};

// The ground tilts by the scenario's angle, rising (or, negative, falling) along the
// initial walking direction; the robot starts on it facing that way.
TEST_P(SlopeScenarioTest, TiltsTheGroundAlongTheWalkingDirection) {
  const double degrees = GetParam();
  const double heading = 0.6;
  const Scenario scenario =
      Parse(fmt::format("duration = 0.2\n[[command]]\nheading = {}\n[terrain]\nkind = \"slope\"\ndegrees = {}\n",
                        heading, degrees));
  bool checked = false;
  Watch watch;
  watch.begin = [&](const sim::Simulation& sim) {
    const double ux = std::cos(heading), uy = std::sin(heading);
    for (const double along : {-3.0, 0.0, 2.0}) {
      const double x = along * ux, y = along * uy;
      const double rise = (RayHeight(sim, x + ux, y + uy) - RayHeight(sim, x - ux, y - uy)) / 2;
      EXPECT_NEAR(std::atan(rise) * 180 / kPi, degrees, 1e-3) << "at " << along << " m";
      const double across = RayHeight(sim, x - uy, y + ux) - RayHeight(sim, x + uy, y - ux);
      EXPECT_NEAR(across, 0, 1e-6);
      EXPECT_NEAR(RayHeight(sim, x, y), sim.world().height()(x, y), 1e-3);
    }
    const sim::Vec3 rpy = sim::RollPitchYaw(sim.data()->xmat + 9 * sim.index().base_body);
    EXPECT_NEAR(rpy[2], heading, 1e-6) << "the robot faces the first commanded heading";
    checked = true;
  };
  const EvalResult r = Evaluate(scenario, &watch);
  EXPECT_TRUE(checked);
  EXPECT_EQ(r.summary.terrain.rfind(fmt::format("slope {} deg", degrees), 0), 0u) << r.summary.terrain;
}

INSTANTIATE_TEST_SUITE_P(UpAndDown, SlopeScenarioTest, ::testing::Values(8.0, -8.0),
                         [](const ::testing::TestParamInfo<double>& p) { return p.param > 0 ? "up" : "down"; });

TEST(EvaluationTest, RoughScenarioBuildsItsHeightField) {
  const Scenario scenario = Parse("duration = 0.1\n[terrain]\nkind = \"rough\"\namplitude = 0.03\nwavelength = 0.7\n"
                                  "seed = 4\nfriction = 0.9\n");
  bool checked = false;
  Watch watch;
  watch.begin = [&](const sim::Simulation& sim) {
    const int geom = mj_name2id(sim.model(), mjOBJ_GEOM, "terrain");
    ASSERT_GE(geom, 0);
    EXPECT_EQ(sim.model()->geom_type[geom], mjGEOM_HFIELD);
    EXPECT_DOUBLE_EQ(sim.model()->geom_friction[3 * geom], 0.9);
    double lo = INFINITY, hi = -INFINITY;
    // Off the 4 cm grid: a ray exactly on a grid line can slip between MuJoCo's triangles.
    for (double x = -1.987; x <= 2; x += 0.13) {
      for (double y = -1.993; y <= 2; y += 0.17) {
        const double z = RayHeight(sim, x, y);
        EXPECT_NEAR(z, sim.world().height()(x, y), 2e-3);
        lo = std::min(lo, z);
        hi = std::max(hi, z);
      }
    }
    EXPECT_LE(hi, 0.03 + 1e-3);
    EXPECT_GE(lo, -0.03 - 1e-3);
    EXPECT_GT(hi - lo, 0.02) << "it is rough";
    checked = true;
  };
  const EvalResult r = Evaluate(scenario, &watch);
  EXPECT_TRUE(checked);
  EXPECT_EQ(r.summary.terrain, "rough amplitude 0.03 m wavelength 0.7 m seed 4");
}

// The command the controller is given follows the profile at every tick, and the series
// records it. (A controller may ramp the velocity it follows toward a jump of the command,
// gait.command_acceleration; this profile changes slower than such a ramp, so after the
// first 0.3 s what the controller follows is the profile itself.)
TEST(EvaluationTest, CommandProfileReachesTheController) {
  const Scenario scenario = Parse(R"(
duration = 1.2
[[command]]
t = 0.2
vx = 0.1
[[command]]
t = 1.0
vx = -0.1
vy = 0.2
heading = 0.1
)");
  long ticks = 0;
  Watch watch;
  watch.after = [&](const sim::Simulation& sim, const control::CascadeController& controller) {
    const double t = sim.time() - sim.model()->opt.timestep;  // The tick's time, before the step.
    const control::VelocityCommand expected = CommandAt(scenario, t);
    ASSERT_NEAR(controller.command().heading, expected.heading, 1e-9) << t;
    if (t >= 0.3) {
      ASSERT_NEAR(controller.command().vx, expected.vx, 1e-9) << t;
      ASSERT_NEAR(controller.command().vy, expected.vy, 1e-9) << t;
    }
    ++ticks;
  };
  const EvalResult r = Evaluate(scenario, &watch);
  EXPECT_EQ(ticks, 2400);
  for (const Sample& p : r.samples) {
    const control::VelocityCommand expected = CommandAt(scenario, p.t);
    EXPECT_NEAR(p.command.vx, expected.vx, 1e-12) << p.t;
    EXPECT_NEAR(p.command.vy, expected.vy, 1e-12) << p.t;
    EXPECT_NEAR(p.command.heading, expected.heading, 1e-12) << p.t;
  }
  EXPECT_NEAR(r.samples[60].command.vx, 0.1 - 0.2 * 0.5, 1e-9);  // t = 0.6: halfway between the keyframes.
}

// The sim-to-real keys reach the Simulation: options, the mismatched model, and noise that
// changes what the controller sees (so the run) but not the deterministic physics.
TEST(EvaluationTest, NoiseDelayAndMismatchReachTheSimulation) {
  const Scenario scenario = Parse(R"(
duration = 1.0
seed = 9
actuator_delay = 3
[mismatch]
mass_scale = 1.1
com_scale = 1.05
friction_scale = 0.6
[noise]
joint_pos = 0.003
joint_vel = 0.03
orientation = 0.004
gyro = 0.02
velocity = 0.03
)");
  const std::unique_ptr<sim::World> nominal = test::MakeWorld(Cassie(), "flat");
  ASSERT_NE(nominal, nullptr);
  bool checked = false;
  Watch watch;
  watch.begin = [&](const sim::Simulation& sim) {
    const sim::SimOptions& o = sim.options();
    EXPECT_EQ(o.torque_delay_steps, 3);
    EXPECT_EQ(o.noise_seed, 9u);
    EXPECT_EQ(o.noise_joint_pos, 0.003);
    EXPECT_EQ(o.noise_joint_vel, 0.03);
    EXPECT_EQ(o.noise_orientation, 0.004);
    EXPECT_EQ(o.noise_gyro, 0.02);
    EXPECT_EQ(o.noise_velocity, 0.03);
    const mjModel* m = nominal->model();
    EXPECT_NEAR(mj_getTotalmass(sim.model()), 1.1 * mj_getTotalmass(m), 1e-9);
    for (int b = 1; b < m->nbody; ++b) {
      EXPECT_DOUBLE_EQ(sim.model()->body_ipos[3 * b], 1.05 * m->body_ipos[3 * b]) << b;
    }
    for (int g = 0; g < m->ngeom; ++g) {
      EXPECT_DOUBLE_EQ(sim.model()->geom_friction[3 * g], 0.6 * m->geom_friction[3 * g]) << g;
    }
    checked = true;
  };
  const EvalResult noisy = Evaluate(scenario, &watch);
  EXPECT_TRUE(checked);
  EXPECT_FALSE(noisy.summary.fell);
  const auto j = SummaryJson(noisy);
  EXPECT_EQ(j["scenario_as_run"]["actuator_delay"], 3);
  EXPECT_EQ(j["scenario_as_run"]["mismatch"]["mass_scale"], 1.1);
  EXPECT_EQ(j["scenario_as_run"]["noise"]["gyro"], 0.02);

  // Each key changes the run on its own.
  Scenario clean = scenario;
  clean.noise = {};
  clean.actuator_delay = 0;
  clean.mismatch = {};
  const std::string base = TimeseriesCsv(Evaluate(clean));
  Scenario only_noise = clean, only_delay = clean, only_mismatch = clean;
  only_noise.noise.velocity = 0.03;
  only_delay.actuator_delay = 3;
  only_mismatch.mismatch.mass_scale = 1.1;
  EXPECT_NE(TimeseriesCsv(Evaluate(only_noise)), base);
  EXPECT_NE(TimeseriesCsv(Evaluate(only_delay)), base);
  EXPECT_NE(TimeseriesCsv(Evaluate(only_mismatch)), base);
  EXPECT_EQ(TimeseriesCsv(Evaluate(clean)), base);
  EXPECT_FALSE(SummaryJson(Evaluate(clean))["scenario_as_run"]["mismatch"].contains("randomize"));
}

// Table 5 randomization in a scenario (what `cascade run --randomize SEED` sets): the masses
// drawn from the seed, the same seed the same run, another seed another run.
TEST(EvaluationTest, RandomizationDrawsTheMassesFromItsSeed) {
  Scenario scenario = Parse("duration = 0.5\n");
  const std::string base = TimeseriesCsv(Evaluate(scenario));
  scenario.mismatch.randomize = true;
  scenario.mismatch.randomize_seed = 4;
  double mass = 0;
  Watch watch;
  watch.begin = [&](const sim::Simulation& sim) { mass = mj_getTotalmass(sim.model()); };
  const EvalResult a = Evaluate(scenario, &watch);
  const std::unique_ptr<sim::World> nominal = test::MakeWorld(Cassie(), "flat");
  EXPECT_NE(mass, mj_getTotalmass(nominal->model()));
  EXPECT_NEAR(mass, mj_getTotalmass(nominal->model()), 0.15 * mj_getTotalmass(nominal->model()));
  EXPECT_NE(TimeseriesCsv(a), base);
  EXPECT_EQ(TimeseriesCsv(Evaluate(scenario)), TimeseriesCsv(a));
  const auto j = SummaryJson(a);
  EXPECT_EQ(j["scenario_as_run"]["mismatch"]["randomize"], true);
  EXPECT_EQ(j["scenario_as_run"]["mismatch"]["randomize_seed"], 4);
  scenario.mismatch.randomize_seed = 5;
  EXPECT_NE(TimeseriesCsv(Evaluate(scenario)), TimeseriesCsv(a));
}

}  // namespace
}  // namespace cascade::eval
