// Tests for the standing balance controller: every robot holds its nominal height and
// stays upright on flat ground, Cassie and Digit on a 5 degree slope, Cassie with Table 5
// randomization; and without torques every robot falls (so the checks can fail).
#include "cascade/control/balance.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "support/robots.h"
#include "support/stand.h"

namespace cascade::control {
namespace {

struct StandCase {
  const char* robot;
  const char* terrain;
};

std::string CaseName(const ::testing::TestParamInfo<StandCase>& p) {
  std::string name = std::string(p.param.robot) + "_" + p.param.terrain;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

class StandTest : public ::testing::TestWithParam<StandCase> {};

TEST_P(StandTest, HoldsNominalHeightAndStaysUpright) {
  const StandCase& c = GetParam();
  std::unique_ptr<sim::World> world = test::MakeWorld(test::LoadAsset(c.robot), c.terrain);
  ASSERT_NE(world, nullptr);
  sim::Simulation sim(*world);
  const test::StandStats stats = test::RunStanding(sim, 3.0);
  EXPECT_FALSE(stats.unstable);
  EXPECT_LT(stats.max_height_error, 0.03) << "nominal " << sim.description().nominal_height;
  EXPECT_LT(stats.max_tilt, 0.1);
  EXPECT_NEAR(sim.time(), 3.0, 1e-9);
  const sim::Measurements& m = sim.Measure();
  EXPECT_TRUE(m.foot[0].contact);
  EXPECT_TRUE(m.foot[1].contact);
}

INSTANTIATE_TEST_SUITE_P(Flat, StandTest,
                         ::testing::Values(StandCase{"rabbit", "flat"}, StandCase{"cassie", "flat"},
                                           StandCase{"digit", "flat"}),
                         CaseName);
INSTANTIATE_TEST_SUITE_P(Slope, StandTest,
                         ::testing::Values(StandCase{"cassie", "slope:5"}, StandCase{"digit", "slope:5"},
                                           StandCase{"cassie", "slope:-5"}, StandCase{"digit", "slope:-5"}),
                         CaseName);

TEST(StandTest, CassieHoldsWithTable5Randomization) {
  std::unique_ptr<sim::World> world = test::MakeWorld(test::LoadAsset("cassie"), "flat");
  ASSERT_NE(world, nullptr);
  sim::Simulation sim(*world, sim::SimOptions::Table5());
  sim.Randomize(7);
  ASSERT_NE(mj_getTotalmass(sim.model()), mj_getTotalmass(world->model()));
  sim.ResetToStand();
  const test::StandStats stats = test::RunStanding(sim, 3.0);
  EXPECT_FALSE(stats.unstable);
  EXPECT_LT(stats.max_height_error, 0.03);
  EXPECT_LT(stats.max_tilt, 0.1);
}

class FallTest : public ::testing::TestWithParam<const char*> {};

TEST_P(FallTest, ZeroTorquesFall) {
  std::unique_ptr<sim::World> world = test::MakeWorld(test::LoadAsset(GetParam()), "flat");
  ASSERT_NE(world, nullptr);
  sim::Simulation sim(*world);
  const test::StandStats stats = test::RunStanding(sim, 3.0, /*zero_torques=*/true);
  EXPECT_LT(stats.min_height, 0.8 * sim.description().nominal_height);
}

INSTANTIATE_TEST_SUITE_P(Robots, FallTest, ::testing::Values("rabbit", "cassie", "digit"),
                         test::StringParamName());

TEST(StandTargetTest, HeightOffsetLowersTheBase) {
  std::unique_ptr<sim::World> world = test::MakeWorld(test::LoadAsset("cassie"), "flat");
  ASSERT_NE(world, nullptr);
  sim::Simulation sim(*world);
  StandingController controller(sim.model(), sim.index(), sim.description(), control::StandSpecOf(sim.description()));
  StandTarget target;
  target.height_offset = -0.03;
  controller.SetTarget(target);
  EXPECT_EQ(controller.target().height_offset, -0.03);
  std::vector<double> torques(sim.model()->nu);
  for (int i = 0; i < 4000; ++i) {
    controller.Compute(sim.model(), sim.data(), sim.Measure(), torques.data());
    sim.SetTorques(torques.data());
    sim.Step();
  }
  const sim::Measurements& m = sim.Measure();
  const double h = test::PelvisHeight(sim, m);
  EXPECT_NEAR(h, sim.description().nominal_height - 0.03, 0.01);
  EXPECT_LT(std::abs(m.rpy[0]) + std::abs(m.rpy[1]), 0.1);
}

TEST(ComputeTest, TorquesAreFiniteAndOnePerActuator) {
  std::unique_ptr<sim::World> world = test::MakeWorld(test::LoadAsset("digit"), "flat");
  ASSERT_NE(world, nullptr);
  sim::Simulation sim(*world);
  StandingController controller(sim.model(), sim.index(), sim.description(), control::StandSpecOf(sim.description()));
  const int nu = sim.model()->nu;
  std::vector<double> torques(nu + 1, 12345.0);
  controller.Compute(sim.model(), sim.data(), sim.Measure(), torques.data());
  for (int a = 0; a < nu; ++a) EXPECT_TRUE(std::isfinite(torques[a])) << a;
  EXPECT_EQ(torques[nu], 12345.0) << "wrote past the last actuator";
}

}  // namespace
}  // namespace cascade::control
