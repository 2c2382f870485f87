// Helpers for tests that load the shipped robots and simulate them.
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include "cascade/robot/robot_model.h"
#include "cascade/sim/simulation.h"
#include "support/test_support.h"

namespace cascade::test {

/// Loads a shipped robot; fails the test when it does not load.
inline robot::RobotAsset LoadAsset(const std::string& robot) {
  robot::RobotAsset asset;
  std::string error;
  EXPECT_TRUE(robot::LoadRobot(RobotDir(robot), &asset, &error)) << error;
  return asset;
}

inline std::unique_ptr<sim::World> MakeWorld(const robot::RobotAsset& asset, const std::string& terrain) {
  sim::TerrainSpec spec;
  std::string error;
  EXPECT_TRUE(sim::ParseTerrain(terrain, &spec, &error)) << error;
  std::unique_ptr<sim::World> world = sim::World::Create(asset, spec, &error);
  EXPECT_NE(world, nullptr) << error;
  return world;
}

/// Pelvis height as the CLI reports it: base z above the ground under the feet midpoint.
inline double PelvisHeight(const sim::Simulation& sim, const sim::Measurements& m) {
  const double mid_x = 0.5 * (m.foot[0].position[0] + m.foot[1].position[0]);
  const double mid_y = 0.5 * (m.foot[0].position[1] + m.foot[1].position[1]);
  return m.base_position[2] - sim.world().height()(mid_x, mid_y);
}

/// Extremes over a standing run.
struct StandStats {
  double max_height_error = 0;
  double min_height = INFINITY;
  double max_tilt = 0;
  bool unstable = false;
};

}  // namespace cascade::test
