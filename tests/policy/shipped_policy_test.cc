// The shipped, trained policies walk: each runs briefly in a real simulation, driven as
// `cascade run` drives it, at the commands its robot was trained for.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cascade/control/cascade_controller.h"
#include "cascade/control/motion_policy.h"
#include "support/robots.h"

namespace cascade::control {
namespace {

struct WalkResult {
  bool fell = false;
  double seconds = 0;
  double max_velocity_error = 0;  // Per-step average against the command, after 2 s.
};

WalkResult Walk(const std::string& robot, const std::string& policy_file, double vx, double seconds) {
  robot::RobotAsset asset = test::LoadAsset(robot);
  std::unique_ptr<sim::World> world = test::MakeWorld(asset, "flat");
  sim::Simulation sim(*world);
  sim.ResetToStand();
  policy::Policy p;
  std::string error;
  EXPECT_TRUE(LoadPolicyForRobot(std::string(CASCADE_TEST_POLICIES_DIR) + "/" + policy_file, asset.description, &p,
                                 &error))
      << error;
  CascadeController controller(sim, p);
  controller.SetCommand({vx, 0, 0});
  controller.Reset(sim.Measure());
  std::vector<double> torques(sim.model()->nu);
  WalkResult r;
  const long ticks = std::lround(seconds / sim.model()->opt.timestep);
  for (long i = 0; i < ticks; ++i) {
    const sim::Measurements& m = sim.Measure();
    if (m.base_position[2] < asset.description.termination.min_height || std::abs(m.rpy[1]) > 1.0) {
      r.fell = true;
      break;
    }
    controller.Compute(m, torques.data());
    if (controller.status().switched && m.time >= 2.0) {
      r.max_velocity_error = std::max(r.max_velocity_error, std::abs(controller.status().velocity.last_x - vx));
    }
    sim.SetTorques(torques.data());
    sim.Step();
    r.seconds = sim.time();
  }
  return r;
}

TEST(ShippedPolicyTest, RabbitWalks) {
  for (double vx : {0.5, 0.8}) {
    const WalkResult r = Walk("rabbit", "rabbit.json", vx, 10.0);
    EXPECT_FALSE(r.fell) << "vx " << vx << ": fell after " << r.seconds << " s";
    EXPECT_LT(r.max_velocity_error, 0.2) << "vx " << vx;
  }
}

}  // namespace
}  // namespace cascade::control
