// Integration tests of the cascade controller on Cassie with the hand-chosen step-in-place
// policy (policies/cassie_step_in_place.json), driven like `cascade run`: impact
// invariance at every stance switch, continuity and symmetry of the plans, one policy
// query per step, stepping in place for 10 s with the regulators (and falling without
// them), and bit-identical torques for identical inputs.
#include "cascade/control/cascade_controller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cascade/control/gait_statistics.h"
#include "cascade/control/motion_policy.h"
#include "support/robots.h"

namespace cascade::control {
namespace {

constexpr double kDt = 0.0005;

std::string CassiePolicyPath() { return std::string(CASCADE_TEST_POLICIES_DIR) + "/cassie_step_in_place.json"; }

policy::Policy LoadCassiePolicy(const robot::RobotDescription& d) {
  policy::Policy p;
  std::string error;
  EXPECT_TRUE(LoadPolicyForRobot(CassiePolicyPath(), d, &p, &error)) << error;
  return p;
}

// A robot standing on flat ground with a cascade controller, as `cascade run` sets it up.
struct Walker {
  explicit Walker(robot::RobotAsset asset_in) : asset(std::move(asset_in)) {
    world = test::MakeWorld(asset, "flat");
    sim = std::make_unique<sim::Simulation>(*world);
    sim->ResetToStand();
    controller =
        std::make_unique<CascadeController>(sim->model(), sim->index(), sim->description(),
                                            RegulatorSpecOf(sim->description()), LoadCassiePolicy(asset.description));
    controller->SetCommand({0, 0, 0});
    controller->Reset(sim->Measure());
    torques.assign(sim->model()->nu, 0.0);
  }
  // One control tick; returns the measurements the controller saw.
  const sim::Measurements& Tick() {
    const sim::Measurements& m = sim->Measure();
    controller->Compute(m, torques.data());
    return m;
  }
  void Apply() {
    sim->SetTorques(torques.data());
    sim->Step();
  }
  long Ticks(double seconds) const { return std::lround(seconds / kDt); }

  robot::RobotAsset asset;
  std::unique_ptr<sim::World> world;
  std::unique_ptr<sim::Simulation> sim;
  std::unique_ptr<CascadeController> controller;
  std::vector<double> torques;
};

TEST(CascadeControllerTest, UsesTheHalfMillisecondStep) {
  Walker w(test::LoadAsset("cassie"));
  EXPECT_EQ(w.sim->model()->opt.timestep, kDt);
  EXPECT_EQ(w.controller->policy().output_count(), 24);
}

TEST(CascadeControllerTest, ReferenceEqualsTheMeasuredPositionAtEverySwitch) {
  Walker w(test::LoadAsset("cassie"));
  const StepPlan& plan = w.controller->plan();
  ASSERT_EQ(plan.size(), 6u);
  int switches = 0;
  double worst = 0;
  for (long i = 0; i < w.Ticks(5.0); ++i) {
    const sim::Measurements& m = w.Tick();
    if (w.controller->status().switched) {
      ++switches;
      EXPECT_EQ(w.controller->status().phase, 0.0);
      for (size_t j = 0; j < plan.size(); ++j) {
        const PlannedJoint& pj = plan.joint(j);
        ASSERT_GE(pj.joint.actuator, 0) << j;
        const double ref = w.controller->reference()[pj.joint.actuator];
        const double q = m.qpos[pj.joint.qpos];
        worst = std::max(worst, std::abs(ref - q));
        EXPECT_NEAR(ref, q, 1e-12) << "t " << m.time << " planned joint " << j;
        EXPECT_EQ(pj.alpha[0], q);
      }
    }
    w.Apply();
  }
  EXPECT_GE(switches, 20) << "Cassie should take ~25 steps in 5 s";
  RecordProperty("worst_reference_error", std::to_string(worst));
}

TEST(CascadeControllerTest, PlansEndAtTheMirrorJointAndMirrorBetweenStances) {
  Walker w(test::LoadAsset("cassie"));
  const StepPlan& plan = w.controller->plan();
  const std::vector<double> t = SymmetryMatrix(w.world->index());
  const size_t n = plan.size();
  std::vector<PlannedJoint> previous(n), right_plan, left_plan;
  std::vector<double> q_at_last_switch = w.sim->Measure().qpos;  // Reset starts the first step.
  const std::vector<double> first_action = w.controller->action();
  int checked = 0, mirrored = 0;
  for (long i = 0; i < w.Ticks(5.0); ++i) {
    for (size_t j = 0; j < n; ++j) previous[j] = plan.joint(j);  // The plan just before this tick.
    const robot::Side previous_stance = plan.stance();
    const sim::Measurements& m = w.Tick();
    if (w.controller->status().switched) {
      // Continuity: the step that just ended was planned to end at the mirror role's joint
      // angle, measured at its own start, times the mirror sign.
      for (size_t j = 0; j < n; ++j) {
        EXPECT_EQ(previous[j].alpha[kBezierOrder], previous[j].sign * q_at_last_switch[previous[j].mirror.qpos])
            << "t " << m.time << " joint " << j;
      }
      ++checked;
      (previous_stance == robot::kRight ? right_plan : left_plan) = previous;
      // The fixed policy gives the same action every step.
      EXPECT_EQ(w.controller->action(), first_action);
      q_at_last_switch = m.qpos;
      if (!right_plan.empty() && !left_plan.empty()) {
        // Symmetry: alpha^L[1..4] = T alpha^R[1..4].
        for (size_t a = 0; a < n; ++a) {
          for (int k = 1; k <= kFreeCoefficients; ++k) {
            double mapped = 0;
            for (size_t b = 0; b < n; ++b) mapped += t[a * n + b] * right_plan[b].alpha[k];
            EXPECT_EQ(left_plan[a].alpha[k], mapped) << "joint " << a << " alpha[" << k << "]";
            EXPECT_EQ(left_plan[a].alpha[k], right_plan[a].sign * right_plan[a].alpha[k]);
          }
        }
        ++mirrored;
      }
    }
    w.Apply();
  }
  EXPECT_GE(checked, 20);
  EXPECT_GE(mirrored, 19);
  // The hip roll and yaw really flip: the check above compares different numbers.
  ASSERT_FALSE(right_plan.empty());
  EXPECT_EQ(right_plan[0].sign, -1.0);
  EXPECT_NE(right_plan[0].alpha[1], 0.0);
}

TEST(CascadeControllerTest, QueriesThePolicyOncePerStep) {
  Walker w(test::LoadAsset("cassie"));
  EXPECT_EQ(w.controller->status().steps, 1);  // Reset starts the first step.
  EXPECT_EQ(w.controller->status().policy_queries, 1);
  long switches = 0;
  for (long i = 0; i < w.Ticks(5.0); ++i) {
    w.Tick();
    const ControllerStatus& s = w.controller->status();
    if (s.switched) ++switches;
    ASSERT_EQ(s.steps, switches + 1) << "tick " << i;
    ASSERT_EQ(s.policy_queries, s.steps) << "tick " << i;
    w.Apply();
  }
  EXPECT_GE(switches, 20);
}

TEST(CascadeControllerTest, NewParametersTakeEffectOnlyAtTheNextStep) {
  Walker w(test::LoadAsset("cassie"));
  const robot::RobotDescription& d = w.world->description();
  // A second fixed set: stance knee -0.85 instead of -0.8 (outputs 20..23).
  std::vector<double> other = w.controller->action();
  for (int k = 20; k < 24; ++k) other[k] = -0.85;
  policy::Policy p;
  std::string error;
  ASSERT_TRUE(MakeFixedPolicy(d, other, &p, &error)) << error;
  const std::vector<double> params = GetParameters(p);
  const std::vector<double> before = w.controller->action();
  // Walk 1 s, up to the tick that starts a step; the new parameters arrive right after.
  for (long i = 0; i < w.Ticks(1.0) || !w.controller->status().switched; ++i) {
    w.Tick();
    w.Apply();
  }
  w.controller->SetPolicyParameters(params.data());
  bool switched = false;
  long mid_step_ticks = 0;
  for (long i = 0; i < w.Ticks(1.0) && !switched; ++i) {
    w.Tick();
    switched = w.controller->status().switched;
    if (!switched) {
      ASSERT_EQ(w.controller->action(), before) << "the policy was queried mid-step, tau " << w.controller->status().phase;
      ++mid_step_ticks;
    }
    w.Apply();
  }
  ASSERT_TRUE(switched);
  EXPECT_GT(mid_step_ticks, 200);
  for (size_t k = 0; k < other.size(); ++k) EXPECT_NEAR(w.controller->action()[k], other[k], 1e-12) << k;
}

struct WalkStats {
  bool fell = false;
  double fell_at = 0;
  double min_height = INFINITY;
  double max_tilt = 0;
  // Largest |per-step average velocity| (x or y) seen at the switches after 2 s.
  double max_step_velocity = 0;
  int steps_checked = 0;
};

// Steps in place for `seconds`; stops at the first tick that breaks the bounds
// (pelvis below 0.8 m, |roll| or |pitch| at 0.5 rad or more). The per-step average
// velocity is the paper's (and features.h's) vbar: the mean pelvis velocity in the heading
// frame over the last T_step, kept here with its own ring buffer. (The landings come every
// ~0.2 s, half of T_step; the mean over a single landing-to-landing interval also holds the
// side-to-side sway of that one step, which alternates sign from step to step.)
WalkStats StepInPlace(Walker& w, double seconds) {
  WalkStats s;
  const size_t window = static_cast<size_t>(std::lround(w.world->description().step_duration / kDt));
  std::vector<double> vx(window, 0.0), vy(window, 0.0);
  size_t filled = 0;
  for (long i = 0; i < w.Ticks(seconds); ++i) {
    const sim::Measurements& m = w.Tick();
    const double h = m.base_position[2] - w.world->height()(m.base_position[0], m.base_position[1]);
    const double tilt = std::max(std::abs(m.rpy[0]), std::abs(m.rpy[1]));
    s.min_height = std::min(s.min_height, h);
    s.max_tilt = std::max(s.max_tilt, tilt);
    if (w.sim->Unstable() || h <= 0.8 || tilt >= 0.5) {
      s.fell = true;
      s.fell_at = m.time;
      return s;
    }
    vx[filled % window] = m.base_velocity_heading[0];
    vy[filled % window] = m.base_velocity_heading[1];
    ++filled;
    if (w.controller->status().switched && m.time >= 2.0) {
      double sx = 0, sy = 0;
      for (size_t k = 0; k < window; ++k) {
        sx += vx[k];
        sy += vy[k];
      }
      const double n = static_cast<double>(window);
      s.max_step_velocity = std::max({s.max_step_velocity, std::abs(sx / n), std::abs(sy / n)});
      ++s.steps_checked;
    }
    w.Apply();
  }
  return s;
}

TEST(CascadeControllerTest, StepsInPlaceForTenSecondsWithTheRegulators) {
  Walker w(test::LoadAsset("cassie"));
  const WalkStats s = StepInPlace(w, 10.0);
  EXPECT_FALSE(s.fell) << "fell at " << s.fell_at << " s";
  EXPECT_GT(s.min_height, 0.8);
  EXPECT_LT(s.max_tilt, 0.5);
  EXPECT_GE(s.steps_checked, 30);
  EXPECT_LT(s.max_step_velocity, 0.1) << "worst per-step average velocity after 2 s";
  RecordProperty("min_height", std::to_string(s.min_height));
  RecordProperty("max_tilt", std::to_string(s.max_tilt));
  RecordProperty("max_step_velocity", std::to_string(s.max_step_velocity));
}

TEST(CascadeControllerTest, FallsWithinThreeSecondsWithoutTheRegulators) {
  robot::RobotAsset asset = test::LoadAsset("cassie");
  // As robot.toml's switches (or `cascade run --disable all`) would say it.
  for (const RegulationEntry& e : Regulations()) asset.description.file.Set(std::string("regulator.") + e.name, false);
  Walker w(asset);
  const RegulatorSpec g = RegulatorSpecOf(w.world->description());
  for (const RegulationEntry& e : Regulations()) ASSERT_FALSE(g.*e.enabled) << e.name;
  const WalkStats s = StepInPlace(w, 3.0);
  EXPECT_TRUE(s.fell) << "min height " << s.min_height << ", max tilt " << s.max_tilt;
  RecordProperty("fell_at", std::to_string(s.fell_at));
}

TEST(CascadeControllerTest, IdenticalInputsGiveBitIdenticalTorques) {
  Walker w(test::LoadAsset("cassie"));
  // A second controller fed the same measurements.
  CascadeController twin(w.sim->model(), w.sim->index(), w.sim->description(), RegulatorSpecOf(w.sim->description()),
                         LoadCassiePolicy(w.asset.description));
  twin.SetCommand({0, 0, 0});
  twin.Reset(w.sim->Measure());
  const size_t nu = w.torques.size();
  std::vector<double> twin_torques(nu), copy_a(nu), copy_b(nu);
  int switches = 0;
  for (long i = 0; i < w.Ticks(2.0); ++i) {
    if (i % 97 == 0) {
      // Compute on two copies of the controller state: the same result, and the same as
      // the original gives below.
      CascadeController a = *w.controller, b = *w.controller;
      const sim::Measurements& m = w.sim->Measure();
      a.Compute(m, copy_a.data());
      b.Compute(m, copy_b.data());
      ASSERT_EQ(std::memcmp(copy_a.data(), copy_b.data(), nu * sizeof(double)), 0) << "tick " << i;
    }
    const sim::Measurements& m = w.Tick();
    twin.Compute(m, twin_torques.data());
    ASSERT_EQ(std::memcmp(w.torques.data(), twin_torques.data(), nu * sizeof(double)), 0) << "tick " << i;
    if (i % 97 == 0) {
      ASSERT_EQ(std::memcmp(w.torques.data(), copy_a.data(), nu * sizeof(double)), 0) << "tick " << i;
    }
    ASSERT_EQ(twin.status().steps, w.controller->status().steps);
    if (w.controller->status().switched) ++switches;
    w.Apply();
  }
  EXPECT_GE(switches, 5);
}

TEST(CascadeControllerTest, ACopyReplaysTheSameMeasurementsBitIdentically) {
  Walker w(test::LoadAsset("cassie"));
  for (long i = 0; i < w.Ticks(1.0); ++i) {
    w.Tick();
    w.Apply();
  }
  // Copy the controller mid-gait, then record 1 s (several switches) of inputs and outputs.
  CascadeController replay = *w.controller;
  const long n = w.Ticks(1.0);
  std::vector<sim::Measurements> inputs;
  std::vector<std::vector<double>> outputs;
  const long steps_before = w.controller->status().steps;
  for (long i = 0; i < n; ++i) {
    inputs.push_back(w.Tick());
    outputs.push_back(w.torques);
    w.Apply();
  }
  EXPECT_GE(w.controller->status().steps - steps_before, 3);
  std::vector<double> torques(w.torques.size());
  for (long i = 0; i < n; ++i) {
    replay.Compute(inputs[i], torques.data());
    ASSERT_EQ(std::memcmp(torques.data(), outputs[i].data(), torques.size() * sizeof(double)), 0) << "tick " << i;
  }
  EXPECT_EQ(replay.status().steps, w.controller->status().steps);
}

// The velocity command the controller follows ramps at gait.command_acceleration toward the
// one it is given (the heading at once), and jumps when the acceleration is 0.
TEST(CascadeControllerTest, CommandRampsAtTheConfiguredAcceleration) {
  robot::RobotAsset asset = test::LoadAsset("cassie");
  asset.description.gait.command_acceleration = 0.5;
  Walker w(asset);
  w.controller->SetCommand({0.3, -0.1, 0.2});
  w.controller->Reset(w.sim->Measure());
  EXPECT_NEAR(w.controller->command().vx, w.sim->Measure().base_velocity_heading[0], 1e-12);
  EXPECT_EQ(w.controller->command().heading, 0.2);
  EXPECT_EQ(w.controller->target_command().vx, 0.3);
  const double vx0 = w.controller->command().vx, vy0 = w.controller->command().vy;
  for (long i = 0; i < w.Ticks(0.1); ++i) {
    w.Tick();
    w.Apply();
  }
  // 0.1 s at 0.5 m/s^2: 0.05 m/s closer on each axis (neither has arrived yet).
  EXPECT_NEAR(w.controller->command().vx, vx0 + 0.05, 1e-9);
  EXPECT_NEAR(w.controller->command().vy, std::max(vy0 - 0.05, -0.1), 1e-9);
  for (long i = 0; i < w.Ticks(0.6); ++i) {
    w.Tick();
    w.Apply();
  }
  EXPECT_EQ(w.controller->command().vx, 0.3);
  EXPECT_EQ(w.controller->command().vy, -0.1);

  robot::RobotAsset jump = test::LoadAsset("cassie");
  jump.description.gait.command_acceleration = 0;
  Walker j(jump);
  j.controller->SetCommand({0.3, -0.1, 0.2});
  j.controller->Reset(j.sim->Measure());
  j.Tick();
  EXPECT_EQ(j.controller->command().vx, 0.3);
  EXPECT_EQ(j.controller->command().vy, -0.1);
}


// At every switch, step_average is the mean measured heading-frame velocity over exactly
// the ticks of the step that just ended (the switching tick included).
TEST(CascadeControllerTest, StepAverageIsTheMeanOverTheWholeStep) {
  Walker w(test::LoadAsset("cassie"));
  w.controller->SetCommand({0.3, -0.1, 0});
  w.controller->Reset(w.sim->Measure());
  double sx = 0, sy = 0;
  long n = 0;
  int checked = 0;
  for (long i = 0; i < w.Ticks(3.0); ++i) {
    const sim::Measurements& m = w.Tick();
    sx += m.base_velocity_heading[0];
    sy += m.base_velocity_heading[1];
    ++n;
    const ControllerStatus& s = w.controller->status();
    if (s.switched) {
      EXPECT_NEAR(s.step_average_x, sx / static_cast<double>(n), 1e-12) << "step " << s.steps;
      EXPECT_NEAR(s.step_average_y, sy / static_cast<double>(n), 1e-12) << "step " << s.steps;
      EXPECT_NEAR(static_cast<double>(n) * kDt, s.last_step_duration, 1.5 * kDt) << "step " << s.steps;
      sx = sy = 0;
      n = 0;
      ++checked;
    }
    w.Apply();
  }
  EXPECT_GE(checked, 6);
}

// The regulations compare the running average over regulator.velocity_window (one T_step
// when 0), while the policy's features keep the T_step average.
TEST(CascadeControllerTest, RegulationsAverageTheSpeedOverTheVelocityWindow) {
  for (double window : {0.0, 0.1}) {
    SCOPED_TRACE(window);
    robot::RobotAsset asset = test::LoadAsset("cassie");
    asset.description.file.Set("regulator.velocity_window", window);
    const double span = window > 0 ? window : asset.description.step_duration;
    Walker w(asset);
    w.controller->SetCommand({0.3, 0.1, 0});
    w.controller->Reset(w.sim->Measure());
    std::vector<double> vx, vy;
    for (long i = 0; i < w.Ticks(1.0); ++i) {
      const sim::Measurements& m = w.Tick();
      vx.push_back(m.base_velocity_heading[0]);
      vy.push_back(m.base_velocity_heading[1]);
      w.Apply();
    }
    const long n = w.Ticks(span);
    double sx = 0, sy = 0;
    for (long i = static_cast<long>(vx.size()) - n; i < static_cast<long>(vx.size()); ++i) {
      sx += vx[static_cast<size_t>(i)];
      sy += vy[static_cast<size_t>(i)];
    }
    const VelocityState& v = w.controller->status().velocity;
    EXPECT_NEAR(v.vbar_x, sx / static_cast<double>(n), 1e-9);
    EXPECT_NEAR(v.vbar_y, sy / static_cast<double>(n), 1e-9);
    // A shorter window must differ from the T_step one while the robot speeds up.
    double tx = 0;
    const long t = w.Ticks(asset.description.step_duration);
    for (long i = static_cast<long>(vx.size()) - t; i < static_cast<long>(vx.size()); ++i) tx += vx[static_cast<size_t>(i)];
    if (window > 0) {
      EXPECT_GT(std::abs(v.vbar_x - tx / static_cast<double>(t)), 1e-4);
    }
  }
}

// regulator.velocity_steps = N: vbar is the tick-weighted mean over the last N completed
// steps, moves only at a stance switch (the regulations and the features see the same
// value; episode_test checks the reward's), the PI term sums its error, and v^ls is the
// value it replaced.
TEST(CascadeControllerTest, VelocityStepsAverageWholeStepsAndHoldThroughTheNext) {
  for (int steps : {1, 2}) {
    SCOPED_TRACE(steps);
    robot::RobotAsset asset = test::LoadAsset("cassie");
    asset.description.file.Set("regulator.velocity_steps", static_cast<double>(steps));
    Walker w(asset);
    w.controller->SetCommand({0.3, 0.1, 0});
    w.controller->Reset(w.sim->Measure());
    std::vector<double> sums_x, sums_y;  // Per completed step.
    std::vector<long> ticks;
    double sx = 0, sy = 0;
    long n = 0;
    double held_x = w.controller->status().velocity.vbar_x;
    double held_y = w.controller->status().velocity.vbar_y;
    const RegulatorSpec gains = RegulatorSpecOf(asset.description);
    const double limit = gains.beta_limit / gains.ki_hip_pitch_swing;
    double integral_x = 0;
    int switches = 0;
    for (long i = 0; i < w.Ticks(2.0); ++i) {
      const sim::Measurements& m = w.Tick();
      sx += m.base_velocity_heading[0];
      sy += m.base_velocity_heading[1];
      ++n;
      const ControllerStatus& st = w.controller->status();
      if (st.switched) {
        sums_x.push_back(sx);
        sums_y.push_back(sy);
        ticks.push_back(n);
        sx = sy = 0;
        n = 0;
        double ex = 0, ey = 0;
        long et = 0;
        for (size_t k = sums_x.size() - std::min(sums_x.size(), static_cast<size_t>(steps)); k < sums_x.size(); ++k) {
          ex += sums_x[k];
          ey += sums_y[k];
          et += ticks[k];
        }
        ASSERT_NEAR(st.velocity.vbar_x, ex / static_cast<double>(et), 1e-12);
        ASSERT_NEAR(st.velocity.vbar_y, ey / static_cast<double>(et), 1e-12);
        ASSERT_EQ(st.velocity.last_x, held_x);
        ASSERT_EQ(st.velocity.last_y, held_y);
        ASSERT_EQ(st.last_step_ticks, ticks.back());
        ASSERT_NEAR(w.controller->features()[2], st.velocity.vbar_x, 1e-12);
        // The PI term sums the new average's error, not the one it replaced.
        integral_x = std::clamp(integral_x + (st.velocity.vbar_x - w.controller->command().vx), -limit, limit);
        ASSERT_NEAR(st.regulation.beta_x, gains.ki_hip_pitch_swing * integral_x, 1e-12);
        held_x = st.velocity.vbar_x;
        held_y = st.velocity.vbar_y;
        ++switches;
      } else {
        ASSERT_EQ(st.velocity.vbar_x, held_x) << "vbar moved inside a step at tick " << i;
        ASSERT_EQ(st.velocity.vbar_y, held_y) << "vbar moved inside a step at tick " << i;
      }
      w.Apply();
    }
    EXPECT_GE(switches, 6);
  }
}

TEST(CascadeControllerTest, VelocityStepsMustBeAWholeNumberOfSteps) {
  for (double bad : {-1.0, 0.5, 17.0}) {
    robot::RobotAsset asset = test::LoadAsset("cassie");
    asset.description.file.Set("regulator.velocity_steps", bad);
    RegulatorSpec spec;
    std::string error;
    EXPECT_FALSE(ReadRegulatorSpec(asset.description, &spec, &error)) << bad;
    EXPECT_NE(error.find("regulator.velocity_steps: must be a whole number"), std::string::npos) << error;
  }
  for (double good : {0.0, 16.0}) {
    robot::RobotAsset asset = test::LoadAsset("cassie");
    asset.description.file.Set("regulator.velocity_steps", good);
    RegulatorSpec spec;
    std::string error;
    EXPECT_TRUE(ReadRegulatorSpec(asset.description, &spec, &error)) << error;
    EXPECT_EQ(spec.velocity_steps, good);
  }
}

// What ended each step: with the foot's load threshold out of reach every step runs to
// max_phase; otherwise a step that ends on a landing after min_phase is kGround, one the
// guard held back kMinPhase, and the gait statistics add them up to the steps taken.
TEST(StepEndTest, EveryStepIsClassifiedAndTheGuardsShowInTheDurations) {
  {
    robot::RobotAsset asset = test::LoadAsset("cassie");
    asset.description.gait.grf_threshold = 1e6;
    Walker w(asset);
    const double t_step = asset.description.step_duration;
    long steps = 0;
    for (long i = 0; i < w.Ticks(2.0); ++i) {
      w.Tick();
      const ControllerStatus& s = w.controller->status();
      if (s.switched) {
        ++steps;
        EXPECT_EQ(s.last_step_end, StepEnd::kMaxPhase);
        EXPECT_NEAR(s.last_step_duration, asset.description.gait.max_phase * t_step, 2 * kDt);
      }
      w.Apply();
    }
    EXPECT_GE(steps, 2);
  }
  const robot::RobotAsset asset = test::LoadAsset("cassie");
  Walker w(asset);
  const sim::TerrainHeight& ground = w.world->height();
  GaitStatistics gait;
  const sim::Measurements& m0 = w.sim->Measure();
  gait.Reset(m0, ground(m0.foot[0].position[0], m0.foot[0].position[1]),
             ground(m0.foot[1].position[0], m0.foot[1].position[1]));
  const double guard = asset.description.gait.min_phase * asset.description.step_duration;
  std::array<long, kStepEndKinds> ends{};
  for (long i = 0; i < w.Ticks(5.0); ++i) {
    const sim::Measurements& m = w.Tick();
    const ControllerStatus& s = w.controller->status();
    const sim::Vec3& swing = m.foot[s.stance == robot::kRight ? robot::kLeft : robot::kRight].position;
    gait.Tick(s, m, ground(m.base_position[0], m.base_position[1]), ground(swing[0], swing[1]));
    if (s.switched) {
      ++ends[static_cast<size_t>(s.last_step_end)];
      if (s.last_step_end == StepEnd::kMinPhase) {
        EXPECT_NEAR(s.last_step_duration, guard, 1.5 * kDt) << "a step the guard held ends when the guard opens";
        EXPECT_GT(s.last_step_guard_hold, 0);  // It touched down (or never lifted) before the guard opened.
        EXPECT_LE(s.last_step_guard_hold, s.last_step_duration + 0.5 * kDt);
      } else {
        EXPECT_GE(s.last_step_duration, guard - 0.5 * kDt);
        EXPECT_EQ(s.last_step_guard_hold, 0);
      }
    }
    w.Apply();
  }
  const GaitStats stats = gait.Result();
  EXPECT_EQ(stats.steps, ends[0] + ends[1] + ends[2]);
  for (int k = 0; k < kStepEndKinds; ++k) EXPECT_EQ(stats.ended_by[static_cast<size_t>(k)], ends[static_cast<size_t>(k)]);
  EXPECT_GT(stats.steps, 10);
  EXPECT_GT(stats.median_swing_clearance_m, 0.02) << "stepping in place lifts the feet";
  EXPECT_LT(stats.median_swing_clearance_m, 0.3);
  EXPECT_NEAR(stats.mean_pelvis_height_m, 0.98, 0.05);
  EXPECT_NEAR(stats.Fraction(StepEnd::kGround) + stats.GuardFraction(), 1.0, 1e-12);
}

TEST(GaitStatisticsTest, CountsStepsMedianClearanceAndMeanHeight) {
  GaitStatistics gait;
  sim::Measurements m;
  m.foot[robot::kLeft].position = {0, 0.1, 0.05};
  m.foot[robot::kRight].position = {0, -0.1, 0.05};
  gait.Reset(m, 0.0, 0.0);  // Feet rest 0.05 m above the ground: the clearance's zero.
  ControllerStatus s;
  s.stance = robot::kRight;
  s.steps = 1;
  const double peaks[] = {0.10, 0.02, 0.06};  // Swing-foot peaks above rest, one per step.
  const StepEnd ends[] = {StepEnd::kGround, StepEnd::kMinPhase, StepEnd::kGround};
  for (int step = 0; step < 3; ++step) {
    for (int tick = 0; tick < 4; ++tick) {
      s.switched = false;
      m.base_position = {0, 0, tick % 2 == 0 ? 0.9 : 1.0};
      m.foot[robot::kLeft].position[2] = 0.05 + peaks[step] * (tick == 2 ? 1.0 : 0.5);
      gait.Tick(s, m, 0.0, 0.0);
    }
    // The switch: the step's swing foot lands and becomes the stance foot.
    s.switched = true;
    s.steps += 1;
    s.last_step_end = ends[step];
    s.last_step_duration = 0.2 + 0.1 * step;
    s.last_step_guard_hold = ends[step] == StepEnd::kMinPhase ? 0.004 : 0.0;
    m.base_position = {0, 0, 0.95};
    gait.Tick(s, m, 0.0, 0.0);
  }
  const GaitStats r = gait.Result();
  EXPECT_EQ(r.steps, 3);
  EXPECT_EQ(r.ended_by[static_cast<size_t>(StepEnd::kGround)], 2);
  EXPECT_EQ(r.ended_by[static_cast<size_t>(StepEnd::kMinPhase)], 1);
  EXPECT_NEAR(r.Fraction(StepEnd::kMinPhase), 1.0 / 3, 1e-12);
  EXPECT_NEAR(r.mean_step_duration_s, 0.3, 1e-12);
  EXPECT_NEAR(r.median_swing_clearance_m, 0.06, 1e-12);
  EXPECT_NEAR(r.mean_pelvis_height_m, 0.95, 1e-12);
  EXPECT_NEAR(r.mean_guard_hold_s, 0.004, 1e-15);  // Over the one guard-ended step.
  EXPECT_NE(DescribeGait(r).find("33% by the min_phase guard (held 0.004 s after touchdown"), std::string::npos)
      << DescribeGait(r);
}

}  // namespace
}  // namespace cascade::control
