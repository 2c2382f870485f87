// The episode's score beyond the nine terms of (13): reward.guard_hold charges the ticks the
// gait.min_phase guard held a step whose swing foot had landed, and nothing else changes;
// and the steps whose swing foot stayed down for most of the step are counted as standing.
#include "cascade/train/episode.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cascade/control/motion_policy.h"
#include "support/robots.h"

namespace cascade::train {
namespace {

TEST(EpisodeGuardHoldTest, ChargesTheTicksTheGuardHeldALandedFootAndNothingElse) {
  robot::RobotAsset asset = test::LoadAsset("cassie");
  // The shipped policy lands its swing foot at tau ~0.47: a guard at 0.75 holds every step.
  asset.description.gait.min_phase = 0.75;
  const std::unique_ptr<sim::World> world = test::MakeWorld(asset, "flat");
  ASSERT_TRUE(world);
  std::string error;
  policy::Policy policy;
  ASSERT_TRUE(control::LoadPolicyForRobot(std::string(CASCADE_TEST_POLICIES_DIR) + "/cassie.json", asset.description,
                                          &policy, &error))
      << error;
  rollout::PoolOptions pool_options;
  pool_options.count = 2;
  rollout::StatePool pool;
  ASSERT_TRUE(rollout::BuildPool(*world, pool_options, &pool, &error)) << error;
  EpisodeConfig config;
  config.steps = 3000;  // 1.5 s: several steps.
  const EpisodeSpecs plain_specs = EpisodeSpecsOf(world->description());
  EpisodeSpecs charged_specs = plain_specs;
  charged_specs.reward.guard_hold = 0.5;
  EpisodeRunner plain(*world, pool, policy, plain_specs, config);
  EpisodeRunner charged(*world, pool, policy, charged_specs, config);
  const std::vector<double> params = control::GetParameters(policy);
  const EpisodeResult a = plain.Run(params.data(), 7);
  const EpisodeResult b = charged.Run(params.data(), 7);

  EXPECT_EQ(a.guard_hold_penalty, 0);
  const long held = b.step_ends[static_cast<size_t>(control::StepEnd::kMinPhase)];
  ASSERT_GE(held, 2) << "the guard held no step";
  // The same episode: the penalty changes the score, never the motion.
  EXPECT_EQ(a.sim_steps, b.sim_steps);
  EXPECT_EQ(a.step_ends, b.step_ends);
  EXPECT_EQ(a.terms, b.terms);
  // Each held step costs 0.5 per tick held: at least one tick, at most the whole episode.
  EXPECT_LE(b.guard_hold_penalty, -0.5 * static_cast<double>(held));
  EXPECT_GE(b.guard_hold_penalty, -0.5 * static_cast<double>(b.sim_steps));
  EXPECT_NEAR(b.total, a.total + b.guard_hold_penalty, 1e-9 * std::abs(a.total) + 1e-9);
}

// The shipped Cassie policy over 1.5 s with gait.min_phase = `min_phase`.
EpisodeResult RunCassieWithMinPhase(double min_phase) {
  robot::RobotAsset asset = test::LoadAsset("cassie");
  asset.description.gait.min_phase = min_phase;
  const std::unique_ptr<sim::World> world = test::MakeWorld(asset, "flat");
  EXPECT_TRUE(world);
  std::string error;
  policy::Policy policy;
  EXPECT_TRUE(control::LoadPolicyForRobot(std::string(CASCADE_TEST_POLICIES_DIR) + "/cassie.json", asset.description,
                                          &policy, &error))
      << error;
  rollout::PoolOptions pool_options;
  pool_options.count = 2;
  rollout::StatePool pool;
  EXPECT_TRUE(rollout::BuildPool(*world, pool_options, &pool, &error)) << error;
  EpisodeConfig config;
  config.steps = 3000;
  EpisodeRunner runner(*world, pool, policy, EpisodeSpecsOf(world->description()), config);
  const std::vector<double> params = control::GetParameters(policy);
  return runner.Run(params.data(), 7);
}

long CompletedSteps(const EpisodeResult& r) {
  long n = 0;
  for (long k : r.step_ends) n += k;
  return n;
}

TEST(EpisodeStandingStepsTest, AFootHeldDownForMostOfItsStepStands) {
  // The shipped policy lands its swing foot at tau ~0.47, and its own guard (0.5) holds it
  // for a few ms: it walks.
  const EpisodeResult walking = RunCassieWithMinPhase(0.5);
  ASSERT_GE(CompletedSteps(walking), 5);
  EXPECT_EQ(walking.standing_steps, 0);
  // Guards at 0.75 and 0.95 hold the foot that landed at tau ~0.47 down until they end the
  // step: for less than half of it at 0.75, for more at 0.95 (a landing before tau 0.475;
  // longer guards make this policy fall within its first step).
  const EpisodeResult short_hold = RunCassieWithMinPhase(0.75);
  ASSERT_GE(short_hold.step_ends[static_cast<size_t>(control::StepEnd::kMinPhase)], 2);
  EXPECT_EQ(short_hold.standing_steps, 0);
  const EpisodeResult held = RunCassieWithMinPhase(0.95);
  ASSERT_GE(held.step_ends[static_cast<size_t>(control::StepEnd::kMinPhase)], 2);
  EXPECT_EQ(held.dragged_steps, 0);
  EXPECT_EQ(held.standing_steps, CompletedSteps(held)) << "a step held down for most of it was not counted";
}

}  // namespace
}  // namespace cascade::train
