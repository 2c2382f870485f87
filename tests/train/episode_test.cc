// The episode's score beyond the nine terms of (13): reward.guard_hold charges the ticks the
// gait.min_phase guard held a step whose swing foot had landed, reward.short_step the ticks a
// step fell short of short_step_phase x T_step, reward.long_step pays a walking step's ticks
// by its pace, and nothing else changes;
// and the steps whose swing foot stayed down for most of the step are counted as standing;
// an episode's own min_phase guard (the gait search's) acts as the file's, for that episode.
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

// The shipped Cassie policy on a robot whose file says gait.min_phase = `min_phase`, with a
// pool of 2 states and 3000-step (1.5 s, several steps) episodes.
struct ShippedCassie {
  explicit ShippedCassie(double min_phase) {
    robot::RobotAsset asset = test::LoadAsset("cassie");
    asset.description.gait.min_phase = min_phase;
    world = test::MakeWorld(asset, "flat");
    EXPECT_TRUE(world);
    std::string error;
    EXPECT_TRUE(control::LoadPolicyForRobot(std::string(CASCADE_TEST_POLICIES_DIR) + "/cassie.json", asset.description,
                                            &policy, &error))
        << error;
    rollout::PoolOptions pool_options;
    pool_options.count = 2;
    EXPECT_TRUE(rollout::BuildPool(*world, pool_options, &pool, &error)) << error;
    config.steps = 3000;
    params = control::GetParameters(policy);
  }
  std::unique_ptr<sim::World> world;
  policy::Policy policy;
  rollout::StatePool pool;
  EpisodeConfig config;
  std::vector<double> params;
};

// Its episode from seed 7 with reward.guard_hold = `guard_hold` and reward.short_step =
// `short_step` at `short_step_phase`, reward.long_step = `long_step`, reward.velocity_steps
// = `velocity_steps` and regulator.velocity_steps = `regulator_steps`.
EpisodeResult RunShippedCassie(double min_phase, double guard_hold, double short_step = 0,
                               double short_step_phase = 0.75, double long_step = 0, double velocity_steps = 0,
                               double regulator_steps = 0) {
  const ShippedCassie cassie(min_phase);
  EpisodeSpecs specs = EpisodeSpecsOf(cassie.world->description());
  specs.reward.guard_hold = guard_hold;
  specs.reward.short_step = short_step;
  specs.reward.short_step_phase = short_step_phase;
  specs.reward.long_step = long_step;
  specs.reward.velocity_steps = velocity_steps;
  specs.regulation.velocity_steps = regulator_steps;
  EpisodeRunner runner(*cassie.world, cassie.pool, cassie.policy, specs, cassie.config);
  return runner.Run(cassie.params.data(), 7);
}

long CompletedSteps(const EpisodeResult& r) {
  long n = 0;
  for (long k : r.step_ends) n += k;
  return n;
}

TEST(EpisodeGuardHoldTest, ChargesTheTicksTheGuardHeldALandedFootAndNothingElse) {
  // The shipped policy lands its swing foot at tau ~0.47: a guard at 0.75 holds every step.
  const EpisodeResult a = RunShippedCassie(0.75, 0);
  const EpisodeResult b = RunShippedCassie(0.75, 0.5);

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

TEST(EpisodeShortStepTest, ChargesTheTicksAStepFellShortOfThePhaseAndNothingElse) {
  // With a guard at 0.3 the ground ends the shipped policy's steps at tau ~0.47 (0.19 s),
  // short of 0.75 x 0.4 s = 0.3 s by ~0.11 s: ~220 ticks of 0.5 ms each.
  const EpisodeResult a = RunShippedCassie(0.3, 0);
  const EpisodeResult b = RunShippedCassie(0.3, 0, 0.5);

  EXPECT_EQ(a.step_seconds, b.step_seconds);
  const long ground = b.step_ends[static_cast<size_t>(control::StepEnd::kGround)];
  ASSERT_GE(ground, 3) << "the ground ended too few steps";
  EXPECT_EQ(a.sim_steps, b.sim_steps);
  EXPECT_EQ(a.step_ends, b.step_ends);
  EXPECT_EQ(a.terms, b.terms);
  const double dt = test::MakeWorld(test::LoadAsset("cassie"), "flat")->model()->opt.timestep;
  // At least 0.05 s short per step; never more than 0.3 s.
  EXPECT_LE(b.short_step_penalty, -0.5 * 0.05 / dt * static_cast<double>(ground));
  EXPECT_GE(b.short_step_penalty, -0.5 * 0.3 / dt * static_cast<double>(ground + 1));
  EXPECT_NEAR(b.total, a.total + b.short_step_penalty, 1e-9 * std::abs(a.total) + 1e-9);
  // The steps' mean length is counted: the shipped policy's are near 0.19 s.
  const long completed = CompletedSteps(b);
  const double mean_step = b.step_seconds / static_cast<double>(completed);
  EXPECT_GT(mean_step, 0.12);
  EXPECT_LT(mean_step, 0.26);

  // At short_step_phase = max_phase (1.5 x 0.4 s) every completed step is short, by exactly
  // 0.6 s minus its length: the penalty is that sum in ticks, times the weight.
  const EpisodeResult c = RunShippedCassie(0.3, 0, 0.5, 1.5);
  const long c_completed = CompletedSteps(c);
  ASSERT_EQ(c_completed, completed);
  const double expected = -0.5 * (static_cast<double>(c_completed) * 1.5 * 0.4 - c.step_seconds) / dt;
  EXPECT_NEAR(c.short_step_penalty, expected, 1e-9 * std::abs(expected));
}

TEST(EpisodeLongStepTest, PaysAWalkingStepsTicksByItsPaceAndNothingElse) {
  // The ground ends the shipped policy's steps (guard at 0.3) near 0.19 s: each pays its
  // ticks times 0.19 / 0.3.
  const EpisodeResult a = RunShippedCassie(0.3, 0);
  const EpisodeResult b = RunShippedCassie(0.3, 0, 0, 0.75, 2.0);
  const long completed = CompletedSteps(b);
  ASSERT_GE(completed, 3);
  EXPECT_EQ(b.standing_steps, 0);
  EXPECT_EQ(a.sim_steps, b.sim_steps);
  EXPECT_EQ(a.step_ends, b.step_ends);
  EXPECT_EQ(a.terms, b.terms);
  EXPECT_EQ(a.long_step_bonus, 0);
  const double dt = test::MakeWorld(test::LoadAsset("cassie"), "flat")->model()->opt.timestep;
  // Every step lasts at least the guard's 0.3 x 0.4 s = 0.12 s, and (asserted below by the
  // exact halving at 0.6 s) less than 0.3 s: the bonus is 2 x sum(duration^2 / 0.3) / dt,
  // between the sum's values at 0.12 s and 0.3 s per step.
  EXPECT_GT(b.long_step_bonus, 2.0 * 0.12 / 0.3 * b.step_seconds / dt);
  EXPECT_LT(b.long_step_bonus, 2.0 * b.step_seconds / dt);
  EXPECT_NEAR(b.total, a.total + b.long_step_bonus, 1e-9 * std::abs(a.total) + 1e-9);
  // Against 1.5 x 0.4 s = 0.6 s, steps under 0.3 s are paid exactly half as much.
  const EpisodeResult c = RunShippedCassie(0.3, 0, 0, 1.5, 2.0);
  EXPECT_NEAR(c.long_step_bonus, 0.5 * b.long_step_bonus, 1e-9 * b.long_step_bonus);
  // Against 0.31 x 0.4 s = 0.124 s (below each step: they land near 0.19 s) the pace is
  // capped at 1: every tick of every step is paid 2.
  const EpisodeResult capped = RunShippedCassie(0.3, 0, 0, 0.31, 2.0);
  EXPECT_NEAR(capped.long_step_bonus, 2.0 * capped.step_seconds / dt, 1e-9 * capped.long_step_bonus);
  // A step the guard held standing pays nothing: at 0.95 every step stands.
  const EpisodeResult held = RunShippedCassie(0.95, 0, 0, 1.5, 2.0);
  ASSERT_GE(CompletedSteps(held), 2);
  ASSERT_EQ(held.standing_steps, CompletedSteps(held));
  EXPECT_EQ(held.long_step_bonus, 0);
}

TEST(EpisodeRewardVelocityTest, WholeStepsChangeOnlyTheVelocityTerms) {
  const EpisodeResult a = RunShippedCassie(0.5, 0);
  for (double steps : {1.0, 2.0}) {
    SCOPED_TRACE(steps);
    const EpisodeResult b = RunShippedCassie(0.5, 0, 0, 0.75, 0, steps);
    ASSERT_GE(CompletedSteps(b), 5);
    // The same motion; only r_vx and r_vy compare another average.
    EXPECT_EQ(a.sim_steps, b.sim_steps);
    EXPECT_EQ(a.step_ends, b.step_ends);
    for (int k = kRewardHeight; k < kRewardTerms; ++k) EXPECT_EQ(a.terms[k], b.terms[k]) << "term " << k;
    EXPECT_NE(a.terms[kRewardVx], b.terms[kRewardVx]);
    EXPECT_NE(a.terms[kRewardVy], b.terms[kRewardVy]);
  }
  // One step and a stride are different averages.
  EXPECT_NE(RunShippedCassie(0.5, 0, 0, 0.75, 0, 1).terms[kRewardVy],
            RunShippedCassie(0.5, 0, 0, 0.75, 0, 2).terms[kRewardVy]);
  // The reward's average is the controller's own whole-step average (regulator.velocity_steps
  // feeds it to the reward too), up to the rounding of rebuilding each step's sum.
  for (double steps : {1.0, 2.0}) {
    SCOPED_TRACE(steps);
    const EpisodeResult controller = RunShippedCassie(0.5, 0, 0, 0.75, 0, 0, steps);
    const EpisodeResult both = RunShippedCassie(0.5, 0, 0, 0.75, 0, steps, steps);
    ASSERT_EQ(controller.sim_steps, both.sim_steps);
    ASSERT_GE(CompletedSteps(both), 3);
    for (int k : {kRewardVx, kRewardVy}) {
      EXPECT_NEAR(both.terms[k], controller.terms[k], 1e-9 * std::abs(controller.terms[k])) << "term " << k;
    }
  }
}

TEST(EpisodeStandingStepsTest, AFootHeldDownForMostOfItsStepStands) {
  // The shipped policy lands its swing foot at tau ~0.47, and its own guard (0.5) holds it
  // for a few ms: it walks.
  const EpisodeResult walking = RunShippedCassie(0.5, 0);
  ASSERT_GE(CompletedSteps(walking), 5);
  EXPECT_EQ(walking.standing_steps, 0);
  // Guards at 0.75 and 0.95 hold the foot that landed at tau ~0.47 down until they end the
  // step: for less than half of it at 0.75, for more at 0.95 (a landing before tau 0.475;
  // longer guards make this policy fall within its first step).
  const EpisodeResult short_hold = RunShippedCassie(0.75, 0);
  ASSERT_GE(short_hold.step_ends[static_cast<size_t>(control::StepEnd::kMinPhase)], 2);
  EXPECT_EQ(short_hold.standing_steps, 0);
  const EpisodeResult held = RunShippedCassie(0.95, 0);
  ASSERT_GE(held.step_ends[static_cast<size_t>(control::StepEnd::kMinPhase)], 2);
  EXPECT_EQ(held.dragged_steps, 0);
  EXPECT_EQ(held.standing_steps, CompletedSteps(held)) << "a step held down for most of it was not counted";
}

// The shipped Cassie's episode of RunShippedCassie (no reward options) on a robot whose
// file says gait.min_phase = `file_min_phase`, once per entry of `overrides`
// (EpisodeRunner::Run's min_phase), one after the other on the same runner.
std::vector<EpisodeResult> RunWithGuards(double file_min_phase, const std::vector<double>& overrides) {
  const ShippedCassie cassie(file_min_phase);
  EpisodeRunner runner(*cassie.world, cassie.pool, cassie.policy, EpisodeSpecsOf(cassie.world->description()),
                       cassie.config);
  std::vector<EpisodeResult> results;
  for (double m : overrides) results.push_back(runner.Run(cassie.params.data(), 7, nullptr, 0, false, m));
  return results;
}

TEST(EpisodeMinPhaseTest, AnEpisodesGuardActsAsTheFilesAndOnlyForThatEpisode) {
  // The shipped policy lands at tau ~0.47: under a guard of 0.75 the steps last longer.
  const std::vector<EpisodeResult> file_half = RunWithGuards(0.5, {0, 0.75, 0});
  const std::vector<EpisodeResult> file_late = RunWithGuards(0.75, {0});
  const EpisodeResult& plain = file_half[0];
  const EpisodeResult& overridden = file_half[1];
  const EpisodeResult& after = file_half[2];
  ASSERT_GE(CompletedSteps(overridden), 2);
  // The override is the file's value for its episode, bit for bit...
  EXPECT_EQ(overridden.total, file_late[0].total);
  EXPECT_EQ(overridden.sim_steps, file_late[0].sim_steps);
  EXPECT_EQ(overridden.step_ends, file_late[0].step_ends);
  EXPECT_EQ(overridden.step_seconds, file_late[0].step_seconds);
  // ...every step of it lasts at least 0.75 T_step (0.3 s)...
  EXPECT_GE(overridden.step_seconds / static_cast<double>(CompletedSteps(overridden)), 0.75 * 0.4 - 1e-9);
  EXPECT_LT(plain.step_seconds / static_cast<double>(CompletedSteps(plain)), 0.75 * 0.4);
  // ...and the next episode is back on the file's guard.
  EXPECT_EQ(after.total, plain.total);
  EXPECT_EQ(after.step_ends, plain.step_ends);
  EXPECT_EQ(after.step_seconds, plain.step_seconds);
}

}  // namespace
}  // namespace cascade::train
