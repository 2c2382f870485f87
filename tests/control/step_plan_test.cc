// Tests for the step plan (III-C): the symmetry map T of (12) is the diagonal of mirror
// signs and an involution; Decode binds each gait role to the right joint for the stance
// leg, takes alpha[0] from the measured joint (impact invariance), alpha[M] from the mirror
// role's joint (continuity) and mirrors the action for the left stance (symmetry).
#include "cascade/control/step_plan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "cascade/control/motion_policy.h"
#include "support/robots.h"

namespace cascade::control {
namespace {

using robot::JointRole;
using robot::LegRole;

// The description's joint name for a role on one side (read from the TOML structs, not the
// resolved index, so the test does not reuse the code under test).
std::string JointName(const robot::SideJoints& s, JointRole role) {
  switch (role) {
    case JointRole::kHipRoll: return s.hip_roll;
    case JointRole::kHipYaw: return s.hip_yaw;
    case JointRole::kHipPitch: return s.hip_pitch;
    case JointRole::kKnee: return s.knee;
    case JointRole::kToePitch: return s.toe_pitch;
    case JointRole::kToeRoll: return s.toe_roll;
    case JointRole::kShoulderRoll: return s.shoulder_roll;
    case JointRole::kShoulderPitch: return s.shoulder_pitch;
    case JointRole::kShoulderYaw: return s.shoulder_yaw;
    case JointRole::kElbow: return s.elbow;
  }
  return "";
}

// Mirror sign of the pair holding `left_joint`, from the description's [[symmetry]] list.
double PairSign(const robot::RobotDescription& d, const std::string& left_joint) {
  for (const robot::MirrorPair& p : d.symmetry) {
    if (p.left == left_joint) return p.sign;
  }
  ADD_FAILURE() << "no symmetry pair for " << left_joint;
  return 0;
}

std::string NameOf(const mjModel* m, int joint) {
  const char* name = mj_id2name(m, mjOBJ_JOINT, joint);
  return name ? name : "";
}

struct Robot {
  explicit Robot(const std::string& name) : asset(test::LoadAsset(name)), world(test::MakeWorld(asset, "flat")) {}
  robot::RobotAsset asset;
  std::unique_ptr<sim::World> world;
};

class SymmetryTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SymmetryTest, IsTheDiagonalOfMirrorSignsAndAnInvolution) {
  Robot r(GetParam());
  ASSERT_NE(r.world, nullptr);
  const robot::RobotDescription& d = r.world->description();
  const std::vector<double> t = SymmetryMatrix(r.world->index());
  const size_t n = d.policy.joints.size();
  ASSERT_EQ(t.size(), n * n);
  for (size_t i = 0; i < n; ++i) {
    robot::GaitRole role;
    ASSERT_TRUE(robot::ParseGaitRole(d.policy.joints[i].role, &role));
    const double sign = PairSign(d, JointName(d.left, role.joint));
    for (size_t j = 0; j < n; ++j) {
      EXPECT_EQ(t[i * n + j], i == j ? sign : 0.0) << d.policy.joints[i].role << " row " << i << " col " << j;
    }
  }
  // T T = I.
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) {
      double s = 0;
      for (size_t k = 0; k < n; ++k) s += t[i * n + k] * t[k * n + j];
      EXPECT_EQ(s, i == j ? 1.0 : 0.0) << "(T T)[" << i << "][" << j << "]";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, SymmetryTest, ::testing::Values("rabbit", "cassie", "digit"), test::StringParamName());

TEST(SymmetryTest, CassieFlipsHipRollAndYaw) {
  Robot r("cassie");
  ASSERT_NE(r.world, nullptr);
  // Policy joints: swing hip roll, swing hip yaw, swing hip pitch, swing knee, stance hip yaw, stance knee.
  const std::vector<double> expected = {-1, -1, 1, 1, -1, 1};
  const std::vector<double> t = SymmetryMatrix(r.world->index());
  const size_t n = expected.size();
  ASSERT_EQ(t.size(), n * n);
  for (size_t i = 0; i < n; ++i) EXPECT_EQ(t[i * n + i], expected[i]) << r.world->description().policy.joints[i].role;
}

class DecodeTest : public ::testing::TestWithParam<const char*> {};

TEST_P(DecodeTest, BindsRolesAndAppliesInvarianceContinuityAndSymmetry) {
  Robot r(GetParam());
  ASSERT_NE(r.world, nullptr);
  const robot::RobotDescription& d = r.world->description();
  const mjModel* m = r.world->model();
  sim::Simulation sim(*r.world);
  sim.ResetToStand();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> noise(-0.3, 0.3);
  // Measured positions at the switch: the standing pose with every entry moved, so that no
  // two joints share a value and a wrong binding shows.
  std::vector<double> qpos = sim.Measure().qpos;
  for (double& q : qpos) q += noise(rng);
  const size_t n = d.policy.joints.size();
  std::vector<double> action(n * kFreeCoefficients);
  for (double& a : action) a = noise(rng);

  StepPlan plan(r.world->index());
  ASSERT_EQ(plan.size(), n);
  for (robot::Side stance : {robot::kRight, robot::kLeft}) {
    SCOPED_TRACE(stance == robot::kRight ? "right stance" : "left stance");
    plan.Decode(action.data(), stance, qpos.data());
    EXPECT_EQ(plan.stance(), stance);
    const robot::SideJoints& stance_side = stance == robot::kRight ? d.right : d.left;
    const robot::SideJoints& swing_side = stance == robot::kRight ? d.left : d.right;
    for (size_t i = 0; i < n; ++i) {
      SCOPED_TRACE(d.policy.joints[i].role);
      const PlannedJoint& j = plan.joint(i);
      robot::GaitRole role;
      ASSERT_TRUE(robot::ParseGaitRole(d.policy.joints[i].role, &role));
      const bool is_stance = role.leg == LegRole::kStance;
      const std::string own = JointName(is_stance ? stance_side : swing_side, role.joint);
      const std::string mirror = JointName(is_stance ? swing_side : stance_side, role.joint);
      ASSERT_EQ(NameOf(m, j.joint.joint), own);
      ASSERT_EQ(NameOf(m, j.mirror.joint), mirror);
      const double sign = PairSign(d, JointName(d.left, role.joint));
      EXPECT_EQ(j.sign, sign);
      const int own_qpos = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, own.c_str())];
      const int mirror_qpos = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, mirror.c_str())];
      EXPECT_EQ(j.alpha[0], qpos[own_qpos]);  // Impact invariance.
      for (int k = 1; k <= kFreeCoefficients; ++k) {
        const double a = action[i * kFreeCoefficients + (k - 1)];
        EXPECT_EQ(j.alpha[k], stance == robot::kRight ? a : sign * a) << "alpha[" << k << "]";
      }
      EXPECT_EQ(j.alpha[kBezierOrder], sign * qpos[mirror_qpos]);  // Continuity.
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, DecodeTest, ::testing::Values("rabbit", "cassie", "digit"), test::StringParamName());

TEST(DecodeTest, SwingKneeIsTheLeftKneeInRightStanceAndTheRightKneeInLeftStance) {
  Robot r("cassie");
  ASSERT_NE(r.world, nullptr);
  const mjModel* m = r.world->model();
  const robot::RobotDescription& d = r.world->description();
  size_t swing_knee = d.policy.joints.size();
  for (size_t i = 0; i < d.policy.joints.size(); ++i) {
    if (d.policy.joints[i].role == "swing_knee") swing_knee = i;
  }
  ASSERT_LT(swing_knee, d.policy.joints.size());
  std::vector<double> qpos(m->nq, 0.0), action(d.policy.joints.size() * kFreeCoefficients, 0.1);
  StepPlan plan(r.world->index());
  plan.Decode(action.data(), robot::kRight, qpos.data());
  EXPECT_EQ(NameOf(m, plan.joint(swing_knee).joint.joint), "left_knee");
  EXPECT_EQ(NameOf(m, plan.joint(swing_knee).mirror.joint), "right_knee");
  plan.Decode(action.data(), robot::kLeft, qpos.data());
  EXPECT_EQ(NameOf(m, plan.joint(swing_knee).joint.joint), "right_knee");
  EXPECT_EQ(NameOf(m, plan.joint(swing_knee).mirror.joint), "left_knee");
}

TEST(StepPlanTest, ReferenceFollowsTheBezierAndStopsAfterTheStep) {
  Robot r("cassie");
  ASSERT_NE(r.world, nullptr);
  const mjModel* m = r.world->model();
  const size_t n = r.world->description().policy.joints.size();
  std::vector<double> qpos(m->nq, 0.0), action(n * kFreeCoefficients);
  for (int i = 0; i < m->nq; ++i) qpos[i] = 0.01 * i;
  for (size_t i = 0; i < action.size(); ++i) action[i] = 0.05 * static_cast<double>(i) - 0.3;
  StepPlan plan(r.world->index());
  plan.Decode(action.data(), robot::kRight, qpos.data());
  const double t_step = 0.4;
  for (size_t i = 0; i < n; ++i) {
    double q = 0, qd = 0;
    plan.Reference(i, 0.3, t_step, &q, &qd);
    const BezierPoint p = EvaluateBezier(plan.joint(i).alpha, 0.3);
    EXPECT_EQ(q, p.value);
    EXPECT_EQ(qd, p.d_tau / t_step);
    plan.Reference(i, 1.3, t_step, &q, &qd);  // Overrunning step: hold alpha[M], at rest.
    EXPECT_EQ(q, plan.joint(i).alpha[kBezierOrder]);
    EXPECT_EQ(qd, 0.0);
  }
}

}  // namespace
}  // namespace cascade::control
