// The controllers need no simulation: this program links cascade_control (and what it
// needs: robot, mj, io) but not cascade_sim, builds both controllers from the robot's
// compiled MJCF, its index, its description and a policy, and computes torques from
// measurements filled by hand, as a hardware driver would fill them from its sensors.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <string>
#include <vector>

#include "cascade/control/balance.h"
#include "cascade/control/cascade_controller.h"
#include "cascade/control/features.h"
#include "cascade/control/measurements.h"
#include "cascade/control/motion_policy.h"
#include "cascade/math/angle.h"
#include "cascade/mj/handles.h"
#include "cascade/robot/robot_model.h"
#include "support/test_support.h"

namespace cascade::control {
namespace {

struct Robot {
  robot::RobotAsset asset;
  mj::ModelPtr model;
  mj::DataPtr data;
  robot::RobotIndex index;
};

// The robot alone (no terrain), at its stand keyframe.
void Load(const std::string& name, Robot* r) {
  std::string error;
  ASSERT_TRUE(robot::LoadRobot(test::RobotDir(name), &r->asset, &error)) << error;
  mj::LoadResult loaded = mj::LoadXmlString(r->asset.model_xml, r->asset.model_path);
  ASSERT_TRUE(loaded.error.empty()) << loaded.error;
  r->model = std::move(loaded.model);
  ASSERT_TRUE(robot::ResolveIndex(r->asset.description, r->model.get(), r->asset.model_path, &r->index, &error))
      << error;
  r->data = mj::MakeData(r->model.get());
  mj_resetDataKeyframe(r->model.get(), r->data.get(), r->index.stand_key);
  mj_forward(r->model.get(), r->data.get());
}

// What a state estimator would report for the robot standing still on both feet.
Measurements Standing(const Robot& r) {
  const mjModel* m = r.model.get();
  const mjData* d = r.data.get();
  Measurements s;
  s.time = 0;
  const int base = r.index.base_body;
  for (int i = 0; i < 3; ++i) s.base_position[i] = d->xpos[3 * base + i];
  for (int i = 0; i < 9; ++i) s.base_rotation[i] = d->xmat[9 * base + i];
  s.rpy = math::RollPitchYaw(s.base_rotation.data());
  for (int i = 0; i < 3; ++i) s.com[i] = d->subtree_com[3 * base + i];
  const double weight = r.index.total_mass * 9.81;
  for (int f = 0; f < 2; ++f) {
    const int site = r.index.side[f].foot_site;
    for (int i = 0; i < 3; ++i) s.foot[f].position[i] = d->site_xpos[3 * site + i];
    for (int i = 0; i < 9; ++i) s.foot[f].rotation[i] = d->site_xmat[9 * site + i];
    s.foot[f].grf = {0, 0, weight / 2};
    s.foot[f].contact = true;
  }
  s.qpos.assign(d->qpos, d->qpos + m->nq);
  s.qvel.assign(d->qvel, d->qvel + m->nv);
  return s;
}

// The mean over the last N whole steps, weighted by their ticks; the reset value until a
// step completes.
TEST(StepsAverageTest, WeighsTheLastStepsByTheirTicks) {
  StepsAverage a(2);
  a.Reset(0.5, -0.5);
  EXPECT_EQ(a.mean_x(), 0.5);
  EXPECT_EQ(a.mean_y(), -0.5);
  a.AddStep(10, 4, 10);  // Mean (1, 0.4) over 10 ticks.
  EXPECT_DOUBLE_EQ(a.mean_x(), 1.0);
  EXPECT_DOUBLE_EQ(a.mean_y(), 0.4);
  a.AddStep(90, 0, 30);  // (3, 0) over 30 ticks: (100, 4) / 40.
  EXPECT_DOUBLE_EQ(a.mean_x(), 2.5);
  EXPECT_DOUBLE_EQ(a.mean_y(), 0.1);
  a.AddStep(0, 0, 10);  // The first step leaves: (90, 0) / 40.
  EXPECT_DOUBLE_EQ(a.mean_x(), 2.25);
  EXPECT_DOUBLE_EQ(a.mean_y(), 0.0);
  a.Reset(0, 0);
  a.AddStep(-4, 2, 4);
  EXPECT_DOUBLE_EQ(a.mean_x(), -1.0);
  EXPECT_DOUBLE_EQ(a.mean_y(), 0.5);
}

TEST(ControllerWithoutSimTest, TheCascadeControllerComputesTorquesFromMeasurementsAlone) {
  Robot r;
  Load("cassie", &r);
  policy::Policy policy;
  std::string error;
  ASSERT_TRUE(LoadPolicyForRobot(std::string(CASCADE_TEST_POLICIES_DIR) + "/cassie.json", r.asset.description,
                                 &policy, &error))
      << error;
  CascadeController controller(r.model.get(), r.index, r.asset.description,
                               control::RegulatorSpecOf(r.asset.description), policy);
  const Measurements m = Standing(r);
  controller.SetCommand({0.3, 0, 0});
  controller.Reset(m);
  EXPECT_EQ(controller.status().policy_queries, 1) << "the first step's plan";
  std::vector<double> torques(r.model->nu, NAN);
  controller.Compute(m, torques.data());
  double largest = 0;
  for (int a = 0; a < r.model->nu; ++a) {
    ASSERT_TRUE(std::isfinite(torques[a])) << a;
    EXPECT_LE(std::abs(torques[a]), r.index.actuators[a].torque_limit + 1e-9) << a;
    largest = std::max(largest, std::abs(torques[a]));
  }
  EXPECT_GT(largest, 0) << "it holds the robot up";
  EXPECT_EQ(controller.status().stance, robot::kRight);
}

TEST(ControllerWithoutSimTest, TheStandingControllerComputesTorquesFromTheModelState) {
  Robot r;
  Load("digit", &r);
  StandingController controller(r.model.get(), r.index, r.asset.description, control::StandSpecOf(r.asset.description));
  std::vector<double> torques(r.model->nu, NAN);
  controller.ComputeTick(Standing(r), r.data.get(), torques.data());
  for (int a = 0; a < r.model->nu; ++a) ASSERT_TRUE(std::isfinite(torques[a])) << a;
}

}  // namespace
}  // namespace cascade::control
