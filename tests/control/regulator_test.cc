// Tests for the feedback regulator pi_m (IV): every regulation term against a value
// computed by hand from Table 7's gains in the robot description, the PI term and its
// clamp, each switch in RegulatorSpec, the joint directions read off the models (checked
// against forward kinematics done here), and the slope estimate from a foot resting on a
// 5 degree slope.
#include "cascade/control/regulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "cascade/math/angle.h"
#include "cascade/mj/handles.h"
#include "support/robots.h"
#include "support/stand.h"

namespace cascade::control {
namespace {

constexpr double kDeg = math::kDegree;

double Sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

robot::Side Other(robot::Side s) { return s == robot::kRight ? robot::kLeft : robot::kRight; }

// A robot on flat ground at its standing keyframe, and hand-edited measurements.
struct Fixture {
  explicit Fixture(const std::string& robot, const std::string& terrain = "flat")
      : asset(test::LoadAsset(robot)), world(test::MakeWorld(asset, terrain)), sim(*world) {
    sim.ResetToStand();
    m = sim.Measure();
    m.base_velocity_heading = {0.12, -0.07, 0.0};  // Not read by the regulator; set for realism.
    m.base_velocity_world = m.base_velocity_heading;
    m.rpy = {0.03, -0.04, 0.1};
    m.angular_velocity_heading = {0.2, -0.3, 0.05};
    v.vbar_x = 0.12;
    v.vbar_y = -0.07;
    v.last_x = 0.05;
    v.last_y = 0.02;
    c.vx = 0.3;
    c.vy = 0.1;
    c.heading = -0.05;
  }
  // A regulator with the robot's [regulator] gains, or with edited ones.
  std::unique_ptr<FeedbackRegulator> Make(const RegulatorSpec* gains = nullptr) {
    return std::make_unique<FeedbackRegulator>(world->model(), world->index(), world->description(),
                                               gains ? *gains : RegulatorSpecOf(world->description()));
  }

  robot::RobotAsset asset;
  std::unique_ptr<sim::World> world;
  sim::Simulation sim;
  sim::Measurements m;
  VelocityState v;
  VelocityCommand c;
};

TEST(RegulatorTest, EveryTermMatchesItsHandComputedValueOnCassie) {
  Fixture f("cassie");
  const RegulatorSpec g = RegulatorSpecOf(f.world->description());
  // Table 7 as robot.toml gives it (torso gains scaled by Cassie's gear ratios).
  ASSERT_EQ(g.kp_hip_pitch_swing, 0.6);
  ASSERT_EQ(g.kd_hip_pitch_swing, 0.01);
  ASSERT_EQ(g.kp_hip_roll_swing, 1.0);
  ASSERT_EQ(g.kd_hip_roll_swing, 0.05);
  ASSERT_EQ(g.kp_torso_roll, 2500.0);
  ASSERT_EQ(g.kd_torso_roll, 500.0);
  ASSERT_EQ(g.kp_torso_pitch, 1600.0);
  ASSERT_EQ(g.kd_torso_pitch, 320.0);
  ASSERT_EQ(f.world->description().gait.smoothing_phase, 1.0);
  auto reg = f.Make();
  for (robot::Side stance : {robot::kRight, robot::kLeft}) {
    const robot::Side swing = Other(stance);
    const auto& dsw = reg->directions(swing);
    const auto& dst = reg->directions(stance);
    for (double tau : {1.0, 0.5}) {
      SCOPED_TRACE(std::string(stance == robot::kRight ? "right" : "left") + " stance, tau " + std::to_string(tau));
      Regulation r;
      reg->Compute(f.m, stance, tau, f.v, f.c, &r);
      const double ramp = tau;  // tau / smoothing_phase, smoothing_phase = 1.
      const double ex = 0.12 - 0.3, ex_ls = 0.12 - 0.05;
      const double ey = -0.07 - 0.1, ey_ls = -0.07 - 0.02;
      EXPECT_NEAR(r.delta[kSwingHipPitch], ramp * dsw.hip_pitch_forward * (0.6 * ex + 0.01 * ex_ls), 1e-12);
      EXPECT_NEAR(r.delta[kSwingHipRoll], ramp * dsw.hip_roll_left * (1.0 * ey + 0.05 * ey_ls), 1e-12);
      EXPECT_NEAR(r.delta[kSwingHipYaw], -ramp * dsw.hip_yaw_left * (0.1 - -0.05), 1e-12);
      EXPECT_NE(r.delta[kSwingHipPitch], 0.0);
      EXPECT_EQ(r.beta_x, 0.0);
      EXPECT_EQ(r.beta_y, 0.0);
      // Torso: not ramped.
      EXPECT_NEAR(r.torso_roll_torque, Sign(dst.hip_roll_tilt) * (2500 * 0.03 + 500 * 0.2), 1e-9);
      EXPECT_NEAR(r.torso_pitch_torque, Sign(dst.hip_pitch_tilt) * (1600 * -0.04 + 320 * -0.3), 1e-9);
      // Swing toe: the swing foot turned to the stance foot's inclination (decoupled IK).
      const robot::SideIndex& sw = f.world->index().side[swing];
      double slope_pitch = 0, slope_roll = 0, pitch = 0, roll = 0;
      reg->FootTilt(f.m, stance, &slope_pitch, &slope_roll);
      reg->FootTilt(f.m, swing, &pitch, &roll);
      EXPECT_EQ(r.slope_pitch, slope_pitch);
      EXPECT_EQ(r.slope_roll, slope_roll);
      EXPECT_NEAR(r.delta[kSwingToePitch], f.m.qpos[sw.toe_pitch.qpos] + (slope_pitch + 0 - pitch) / dsw.toe_pitch,
                  1e-12);
      EXPECT_EQ(r.delta[kSwingToeRoll], 0.0);  // Cassie has no toe roll.
      // Cassie's stance-foot gains are zero.
      EXPECT_EQ(r.delta[kStanceToePitch], 0.0);
      EXPECT_EQ(r.delta[kStanceToeRoll], 0.0);
    }
  }
}

TEST(RegulatorTest, TorsoTorquesOpposeTheTilt) {
  // The sign: a positive stance hip roll torque turns the pelvis against the foot's turn,
  // so a torso rolled by +0.1 rad gets a torque that rolls it back (and likewise pitch).
  Fixture f("cassie");
  auto reg = f.Make();
  f.m.angular_velocity_heading = {0, 0, 0};
  f.m.rpy = {0.1, 0.1, 0};
  Regulation r;
  reg->Compute(f.m, robot::kRight, 1.0, f.v, f.c, &r);
  const auto& d = reg->directions(robot::kRight);
  // Pelvis rotation per unit of positive joint torque (foot held): -tilt.
  EXPECT_LT(r.torso_roll_torque * -d.hip_roll_tilt, 0.0);
  EXPECT_LT(r.torso_pitch_torque * -d.hip_pitch_tilt, 0.0);
  EXPECT_NEAR(std::abs(r.torso_roll_torque), 2500 * 0.1, 1e-9);
  EXPECT_NEAR(std::abs(r.torso_pitch_torque), 1600 * 0.1, 1e-9);
}

TEST(RegulatorTest, DigitTorsoAndStanceFootTerms) {
  Fixture f("digit");
  const RegulatorSpec g = RegulatorSpecOf(f.world->description());
  ASSERT_EQ(g.kp_toe_pitch_stance, 0.1);
  ASSERT_EQ(g.kp_toe_roll_stance, 0.02);
  ASSERT_EQ(g.kp_torso_roll, 3500.0);
  ASSERT_EQ(g.kd_torso_roll, 500.0);
  ASSERT_EQ(g.kp_torso_pitch, 2000.0);
  ASSERT_EQ(g.kd_torso_pitch, 500.0);
  auto reg = f.Make();
  for (robot::Side stance : {robot::kRight, robot::kLeft}) {
    const auto& dst = reg->directions(stance);
    const auto& dsw = reg->directions(Other(stance));
    for (double tau : {1.0, 0.5}) {
      SCOPED_TRACE(std::string(stance == robot::kRight ? "right" : "left") + " stance, tau " + std::to_string(tau));
      Regulation r;
      reg->Compute(f.m, stance, tau, f.v, f.c, &r);
      const double ex = 0.12 - 0.3, ey = -0.07 - 0.1;
      ASSERT_NE(dst.toe_pitch, 0.0);
      ASSERT_NE(dst.toe_roll, 0.0);
      EXPECT_NEAR(r.delta[kStanceToePitch], 0.1 * ex / dst.toe_pitch, 1e-12);  // Not ramped.
      EXPECT_NEAR(r.delta[kStanceToeRoll], -0.02 * ey / dst.toe_roll, 1e-12);
      EXPECT_NEAR(r.delta[kSwingHipPitch], tau * dsw.hip_pitch_forward * (0.5 * ex + 0.1 * (0.12 - 0.05)), 1e-12);
      EXPECT_NEAR(r.delta[kSwingHipRoll], tau * dsw.hip_roll_left * (0.5 * ey + 0.03 * (-0.07 - 0.02)), 1e-12);
      EXPECT_NEAR(r.torso_roll_torque, Sign(dst.hip_roll_tilt) * (3500 * 0.03 + 500 * 0.2), 1e-9);
      EXPECT_NEAR(r.torso_pitch_torque, Sign(dst.hip_pitch_tilt) * (2000 * -0.04 + 500 * -0.3), 1e-9);
      // Digit has a toe roll: the swing foot's roll is regulated too.
      const robot::SideIndex& sw = f.world->index().side[Other(stance)];
      double sp = 0, sr = 0, p = 0, rl = 0;
      reg->FootTilt(f.m, stance, &sp, &sr);
      reg->FootTilt(f.m, Other(stance), &p, &rl);
      EXPECT_NEAR(r.delta[kSwingToeRoll], f.m.qpos[sw.toe_roll.qpos] + (sr - rl) / dsw.toe_roll, 1e-12);
      EXPECT_NEAR(r.delta[kSwingToePitch], f.m.qpos[sw.toe_pitch.qpos] + (sp - p) / dsw.toe_pitch, 1e-12);
    }
  }
}

TEST(RegulatorTest, IntegralTermSumsStepErrorsAndIsClamped) {
  Fixture f("cassie");
  const RegulatorSpec g = RegulatorSpecOf(f.world->description());
  ASSERT_GT(g.ki_hip_pitch_swing, 0);
  ASSERT_GT(g.ki_hip_roll_swing, 0);
  auto reg = f.Make();
  const double errors_x[] = {0.2, -0.05, 0.1};
  const double errors_y[] = {-0.1, 0.3, 0.05};
  double sum_x = 0, sum_y = 0;
  for (int k = 0; k < 3; ++k) {
    VelocityState step;
    step.vbar_x = f.c.vx + errors_x[k];
    step.vbar_y = f.c.vy + errors_y[k];
    reg->EndStep(step, f.c);
    sum_x += errors_x[k];
    sum_y += errors_y[k];
  }
  const double beta_x = g.ki_hip_pitch_swing * sum_x, beta_y = g.ki_hip_roll_swing * sum_y;
  ASSERT_LT(std::abs(beta_x), g.beta_limit);  // Not clamped yet.
  ASSERT_LT(std::abs(beta_y), g.beta_limit);
  const auto& dsw = reg->directions(robot::kLeft);
  for (double tau : {1.0, 0.5}) {
    Regulation r;
    reg->Compute(f.m, robot::kRight, tau, f.v, f.c, &r);
    EXPECT_NEAR(r.beta_x, beta_x, 1e-12);
    EXPECT_NEAR(r.beta_y, beta_y, 1e-12);
    const double ex = 0.12 - 0.3, ex_ls = 0.12 - 0.05, ey = -0.07 - 0.1, ey_ls = -0.07 - 0.02;
    EXPECT_NEAR(r.delta[kSwingHipPitch], tau * dsw.hip_pitch_forward * (0.6 * ex + 0.01 * ex_ls + beta_x), 1e-12);
    EXPECT_NEAR(r.delta[kSwingHipRoll], tau * dsw.hip_roll_left * (1.0 * ey + 0.05 * ey_ls + beta_y), 1e-12);
  }
  // Anti-windup: |beta| <= beta_limit however long the error lasts, in both directions.
  VelocityState fast;
  fast.vbar_x = f.c.vx + 1.0;
  fast.vbar_y = f.c.vy - 1.0;
  for (int k = 0; k < 100; ++k) reg->EndStep(fast, f.c);
  Regulation r;
  reg->Compute(f.m, robot::kRight, 1.0, f.v, f.c, &r);
  EXPECT_NEAR(r.beta_x, g.beta_limit, 1e-15);
  EXPECT_NEAR(r.beta_y, -g.beta_limit, 1e-15);
  // One step of opposite error leaves the clamp at once (no wound-up integral behind it).
  VelocityState back;
  back.vbar_x = f.c.vx - 0.5;
  back.vbar_y = f.c.vy + 0.5;
  reg->EndStep(back, f.c);
  reg->Compute(f.m, robot::kRight, 1.0, f.v, f.c, &r);
  EXPECT_NEAR(r.beta_x, g.beta_limit - g.ki_hip_pitch_swing * 0.5, 1e-12);
  EXPECT_NEAR(r.beta_y, -g.beta_limit + g.ki_hip_roll_swing * 0.5, 1e-12);
  reg->Reset();
  reg->Compute(f.m, robot::kRight, 1.0, f.v, f.c, &r);
  EXPECT_EQ(r.beta_x, 0.0);
  EXPECT_EQ(r.beta_y, 0.0);
}

TEST(RegulatorTest, RampsThePlacementTermsOverTheSmoothingPhase) {
  Fixture f("cassie");
  auto reg = f.Make();
  Regulation r0, r1, r2;
  reg->Compute(f.m, robot::kRight, 0.0, f.v, f.c, &r0);
  reg->Compute(f.m, robot::kRight, 1.0, f.v, f.c, &r1);
  reg->Compute(f.m, robot::kRight, 1.4, f.v, f.c, &r2);  // Past the ramp: full size.
  for (int term : {kSwingHipRoll, kSwingHipPitch, kSwingHipYaw}) {
    EXPECT_EQ(r0.delta[term], 0.0) << term;
    EXPECT_NE(r1.delta[term], 0.0) << term;
    EXPECT_EQ(r2.delta[term], r1.delta[term]) << term;
  }
  EXPECT_EQ(r0.torso_roll_torque, r1.torso_roll_torque);
}

// Each switch in RegulatorSpec zeroes its own terms and leaves the others alone.
class SwitchTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SwitchTest, TurnsItsTermsOff) {
  const std::string which = GetParam();
  Fixture f("digit");  // Digit has every term (stance-foot gains are non-zero).
  auto on = f.Make();
  RegulatorSpec g = RegulatorSpecOf(f.world->description());
  if (which == "foot_placement") g.foot_placement = false;
  if (which == "integral") g.integral = false;
  if (which == "placement_and_integral") g.foot_placement = g.integral = false;
  if (which == "heading") g.heading = false;
  if (which == "swing_foot") g.swing_foot = false;
  if (which == "stance_foot") g.stance_foot = false;
  if (which == "torso") g.torso = false;
  if (which == "slope_estimate") g.slope_estimate = false;
  auto off = f.Make(&g);
  // Give both an integral, and a slope (a tilted stance foot).
  VelocityState step;
  step.vbar_x = f.c.vx + 0.4;
  step.vbar_y = f.c.vy - 0.3;
  on->EndStep(step, f.c);
  off->EndStep(step, f.c);
  f.m.rpy[1] = 0.08;
  Regulation a, b;
  on->Compute(f.m, robot::kRight, 0.7, f.v, f.c, &a);
  off->Compute(f.m, robot::kRight, 0.7, f.v, f.c, &b);
  for (int t = 0; t < kRegulationTerms; ++t) EXPECT_NE(a.delta[t], 0.0) << "term " << t << " with all switches on";
  EXPECT_NE(a.beta_x, 0.0);
  EXPECT_NE(a.slope_pitch, 0.0);
  EXPECT_NE(a.torso_roll_torque, 0.0);
  EXPECT_NE(a.torso_pitch_torque, 0.0);

  const auto& dsw = on->directions(robot::kLeft);
  const double ramp = 0.7;
  bool swing_toe_changes = false, placement_changes = false;
  if (which == "foot_placement") {
    // Only the PI term remains.
    EXPECT_NEAR(b.delta[kSwingHipPitch], ramp * dsw.hip_pitch_forward * a.beta_x, 1e-12);
    EXPECT_NEAR(b.delta[kSwingHipRoll], ramp * dsw.hip_roll_left * a.beta_y, 1e-12);
    placement_changes = true;
  } else if (which == "integral") {
    EXPECT_EQ(b.beta_x, 0.0);
    EXPECT_EQ(b.beta_y, 0.0);
    EXPECT_NEAR(b.delta[kSwingHipPitch], a.delta[kSwingHipPitch] - ramp * dsw.hip_pitch_forward * a.beta_x, 1e-12);
    EXPECT_NEAR(b.delta[kSwingHipRoll], a.delta[kSwingHipRoll] - ramp * dsw.hip_roll_left * a.beta_y, 1e-12);
    placement_changes = true;
  } else if (which == "placement_and_integral") {
    EXPECT_EQ(b.delta[kSwingHipPitch], 0.0);
    EXPECT_EQ(b.delta[kSwingHipRoll], 0.0);
    placement_changes = true;
  } else if (which == "heading") {
    EXPECT_EQ(b.delta[kSwingHipYaw], 0.0);
  } else if (which == "swing_foot") {
    EXPECT_EQ(b.delta[kSwingToePitch], 0.0);
    EXPECT_EQ(b.delta[kSwingToeRoll], 0.0);
    swing_toe_changes = true;
  } else if (which == "stance_foot") {
    EXPECT_EQ(b.delta[kStanceToePitch], 0.0);
    EXPECT_EQ(b.delta[kStanceToeRoll], 0.0);
  } else if (which == "torso") {
    EXPECT_EQ(b.torso_roll_torque, 0.0);
    EXPECT_EQ(b.torso_pitch_torque, 0.0);
  } else if (which == "slope_estimate") {
    EXPECT_EQ(b.slope_pitch, 0.0);
    EXPECT_EQ(b.slope_roll, 0.0);
    // The swing foot is then levelled to flat ground instead of the stance foot's tilt.
    double p = 0, r = 0;
    off->FootTilt(f.m, robot::kLeft, &p, &r);
    const robot::SideIndex& sw = f.world->index().side[robot::kLeft];
    EXPECT_NEAR(b.delta[kSwingToePitch], f.m.qpos[sw.toe_pitch.qpos] - p / dsw.toe_pitch, 1e-12);
    swing_toe_changes = true;
  } else {
    FAIL() << "unknown switch " << which;
  }
  // Everything else is untouched.
  const bool heading = which == "heading", stance = which == "stance_foot";
  if (!placement_changes) {
    EXPECT_EQ(b.delta[kSwingHipPitch], a.delta[kSwingHipPitch]);
    EXPECT_EQ(b.delta[kSwingHipRoll], a.delta[kSwingHipRoll]);
  }
  if (!heading) {
    EXPECT_EQ(b.delta[kSwingHipYaw], a.delta[kSwingHipYaw]);
  }
  if (!swing_toe_changes) {
    EXPECT_EQ(b.delta[kSwingToePitch], a.delta[kSwingToePitch]);
    EXPECT_EQ(b.delta[kSwingToeRoll], a.delta[kSwingToeRoll]);
  }
  if (!stance) {
    EXPECT_EQ(b.delta[kStanceToePitch], a.delta[kStanceToePitch]);
    EXPECT_EQ(b.delta[kStanceToeRoll], a.delta[kStanceToeRoll]);
  }
  if (which != "torso") {
    EXPECT_EQ(b.torso_roll_torque, a.torso_roll_torque);
    EXPECT_EQ(b.torso_pitch_torque, a.torso_pitch_torque);
  }
}

INSTANTIATE_TEST_SUITE_P(Switches, SwitchTest,
                         ::testing::Values("foot_placement", "integral", "placement_and_integral", "heading",
                                           "swing_foot", "stance_foot", "torso", "slope_estimate"),
                         test::StringParamName());

// Forward kinematics done here: the foot site in the base frame, and the foot's rotation
// relative to the base, after moving one joint by dq from the standing keyframe.
struct FootPose {
  double pos[3];
  double rel[9];
};

FootPose FootInBase(const mjModel* m, mjData* d, const robot::RobotIndex& index, robot::Side side, int qpos,
                    double dq) {
  mj_resetDataKeyframe(m, d, index.stand_key);
  if (qpos >= 0) d->qpos[qpos] += dq;
  mj_kinematics(m, d);
  const double* rb = d->xmat + 9 * index.base_body;
  const double* rf = d->xmat + 9 * index.side[side].foot_body;
  const double* p = d->site_xpos + 3 * index.side[side].foot_site;
  const double* o = d->xpos + 3 * index.base_body;
  FootPose f;
  double diff[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
  mju_mulMatTVec(f.pos, rb, diff, 3, 3);  // Rb^T (p - o).
  mju_mulMatTMat(f.rel, rb, rf, 3, 3, 3);  // Rb^T Rf.
  return f;
}

struct Sensitivity {
  double dpos[3];  // d(foot position in base)/dq
  double drot[3];  // d(foot rotation relative to base)/dq, as a rotation vector in the base frame
};

Sensitivity Central(const mjModel* m, mjData* d, const robot::RobotIndex& index, robot::Side side, int qpos) {
  const double h = 1e-5;
  const FootPose plus = FootInBase(m, d, index, side, qpos, h);
  const FootPose minus = FootInBase(m, d, index, side, qpos, -h);
  Sensitivity s;
  for (int i = 0; i < 3; ++i) s.dpos[i] = (plus.pos[i] - minus.pos[i]) / (2 * h);
  // R+ R-^T ~ I + [w]x 2h.
  double rt[9], dr[9];
  mju_transpose(rt, minus.rel, 3, 3);
  mju_mulMatMat(dr, plus.rel, rt, 3, 3, 3);
  s.drot[0] = 0.5 * (dr[7] - dr[5]) / (2 * h);
  s.drot[1] = 0.5 * (dr[2] - dr[6]) / (2 * h);
  s.drot[2] = 0.5 * (dr[3] - dr[1]) / (2 * h);
  return s;
}

TEST(DirectionsTest, CassieHipsMoveTheFootForwardLeftAndTurnItLeft) {
  Fixture f("cassie");
  auto reg = f.Make();
  for (robot::Side side : {robot::kLeft, robot::kRight}) {
    SCOPED_TRACE(side == robot::kLeft ? "left" : "right");
    const auto& d = reg->directions(side);
    EXPECT_EQ(d.hip_pitch_forward, 1.0);
    EXPECT_EQ(d.hip_roll_left, 1.0);
    EXPECT_EQ(d.hip_yaw_left, 1.0);
    EXPECT_EQ(d.toe_roll, 0.0);  // No toe roll joint.
  }
}

TEST(DirectionsTest, DigitLeftHipPitchMovesTheFootBackAndRightForward) {
  Fixture f("digit");
  auto reg = f.Make();
  EXPECT_EQ(reg->directions(robot::kLeft).hip_pitch_forward, -1.0);
  EXPECT_EQ(reg->directions(robot::kRight).hip_pitch_forward, 1.0);
}

class DirectionsTest : public ::testing::TestWithParam<const char*> {};

TEST_P(DirectionsTest, AgreeWithForwardKinematics) {
  Fixture f(GetParam());
  auto reg = f.Make();
  const mjModel* m = f.world->model();
  mj::DataPtr data = mj::MakeData(m);
  const robot::RobotIndex& index = f.world->index();
  for (robot::Side side : {robot::kLeft, robot::kRight}) {
    SCOPED_TRACE(side == robot::kLeft ? "left" : "right");
    const robot::SideIndex& s = index.side[side];
    const auto& d = reg->directions(side);
    const Sensitivity hp = Central(m, data.get(), index, side, s.hip_pitch.qpos);
    EXPECT_EQ(d.hip_pitch_forward, Sign(hp.dpos[0]));
    EXPECT_GT(std::abs(hp.dpos[0]), 0.1) << "hip pitch barely moves the foot along x";
    EXPECT_NEAR(d.hip_pitch_tilt, hp.drot[1], 1e-3);
    const Sensitivity hr = Central(m, data.get(), index, side, s.hip_roll.qpos);
    EXPECT_EQ(d.hip_roll_left, Sign(hr.dpos[1]));
    EXPECT_GT(std::abs(hr.dpos[1]), 0.1);
    EXPECT_NEAR(d.hip_roll_tilt, hr.drot[0], 1e-3);
    const Sensitivity hy = Central(m, data.get(), index, side, s.hip_yaw.qpos);
    EXPECT_EQ(d.hip_yaw_left, Sign(hy.drot[2]));
    EXPECT_GT(std::abs(hy.drot[2]), 0.5);
    if (s.toe_pitch.present()) {
      EXPECT_NEAR(d.toe_pitch, Central(m, data.get(), index, side, s.toe_pitch.qpos).drot[1], 1e-3);
      EXPECT_GT(std::abs(d.toe_pitch), 0.5);
    }
    if (s.toe_roll.present()) {
      EXPECT_NEAR(d.toe_roll, Central(m, data.get(), index, side, s.toe_roll.qpos).drot[0], 1e-3);
      EXPECT_GT(std::abs(d.toe_roll), 0.5);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, DirectionsTest, ::testing::Values("cassie", "digit"), test::StringParamName());

// Cassie stands on a slope: after ResetToStand the feet start level (the robot is lowered
// until its lowest foot point touches), so it stands a second to let them settle on the
// ground. A foot resting on the slope then reads the slope's pitch, and the regulator's
// slope estimate is the stance foot's reading.
class SlopeTest : public ::testing::TestWithParam<double> {};

TEST_P(SlopeTest, AFootRestingOnTheSlopeReadsItsInclination) {
  const double degrees = GetParam();
  Fixture f("cassie", degrees == 0 ? "flat" : "slope:" + std::to_string(degrees));
  const test::StandStats stats = test::RunStanding(f.sim, 1.0);
  ASSERT_FALSE(stats.unstable);
  ASSERT_LT(stats.max_tilt, 0.1);
  const sim::Measurements& m = f.sim.Measure();
  ASSERT_TRUE(m.foot[0].contact && m.foot[1].contact);
  auto reg = f.Make();
  // The ground's pitch in the heading frame (ZYX: rising ahead is negative pitch).
  const auto& height = f.world->height();
  const double x = m.base_position[0], y = m.base_position[1];
  const double expected = -std::atan((height(x + 0.05, y) - height(x - 0.05, y)) / 0.1);
  EXPECT_NEAR(std::abs(expected), degrees == 0 ? 0.0 : std::abs(degrees) * kDeg, 1e-9);
  for (robot::Side side : {robot::kLeft, robot::kRight}) {
    SCOPED_TRACE(side == robot::kLeft ? "left foot" : "right foot");
    double pitch = 0, roll = 0;
    reg->FootTilt(m, side, &pitch, &roll);
    EXPECT_NEAR(pitch, expected, 1.0 * kDeg) << "pitch " << pitch / kDeg << " deg";
    EXPECT_NEAR(roll, 0.0, 1.0 * kDeg) << "roll " << roll / kDeg << " deg";
    // The slope estimate is the stance foot's tilt; with both feet on the slope the swing
    // toe target is close to the toe's own angle (the swing foot is already parallel).
    Regulation r;
    reg->Compute(m, side, 1.0, f.v, f.c, &r);
    EXPECT_EQ(r.slope_pitch, pitch);
    EXPECT_EQ(r.slope_roll, roll);
    const robot::SideIndex& sw = f.world->index().side[Other(side)];
    EXPECT_NEAR(r.delta[kSwingToePitch], m.qpos[sw.toe_pitch.qpos], 0.5 * kDeg);
  }
}

INSTANTIATE_TEST_SUITE_P(Slopes, SlopeTest, ::testing::Values(5.0, -5.0, 0.0),
                         [](const ::testing::TestParamInfo<double>& p) {
                           return p.param > 0 ? std::string("up5") : p.param < 0 ? std::string("down5")
                                                                                   : std::string("flat");
                         });

}  // namespace
}  // namespace cascade::control
