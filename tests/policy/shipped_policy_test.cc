// The shipped, trained policies walk: each runs briefly in a real simulation, driven as
// `cascade run` drives it, at the commands its robot was trained for.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cascade/control/cascade_controller.h"
#include "cascade/control/gait_statistics.h"
#include "cascade/control/motion_policy.h"
#include "cascade/rollout/rollout.h"
#include "cascade/train/episode.h"
#include "cascade/train/reward.h"
#include "cascade/train/train_config.h"
#include "support/robots.h"

namespace cascade::control {
namespace {

// Per-step speed RMS error bounds for the shipped Cassie policies over the command matrix
// (m/s), after the first 2 s. For the gait-prior policy (cassie_gait_prior.json) backward:
// the start overshoots to about -0.57 m/s and settles by 3 s; in these 10 s walks that start
// weighs twice what it does in the 20 s walks of the README (0.105-0.109 here against
// 0.074-0.097 there), hence 0.15. The from-scratch policy (cassie.json) keeps 0.1 everywhere.
constexpr double kCassieRmseBound = 0.1;
constexpr double kCassieBackwardRmseBound = 0.15;
// Digit: in these 10 s walks the lateral RMS reaches 0.097 m/s at (0.5, -0.2), where the
// per-step average alternates by about +-0.1 from one step to the next (0.071 over 20 s).
constexpr double kDigitRmseBound = 0.12;
// Digit from scratch (digit_scratch.json): in 10 s walks the lateral RMS reaches 0.107 m/s
// at (0.5, -0.2), most of it the first steps' sway (0.078 over 20 s).
constexpr double kDigitScratchRmseBound = 0.12;
// Digit with ground-ended steps (digit_ground_steps.json), 20 s walks: at most 0.046 / 0.040.
constexpr double kDigitGroundStepsRmseBound = 0.1;

struct WalkResult {
  bool fell = false;
  double seconds = 0;
  double max_velocity_error = 0;  // Per-step average against the command, after 2 s.
  double vx_rmse = 0, vy_rmse = 0;  // The same, RMS over the steps.
  GaitStats gait;                   // What ended the steps, how long they lasted.
};

// On the robot the policy was trained on: robot.toml with the policy's recorded robot_set.
WalkResult Walk(const std::string& robot, const std::string& policy_file, double vx, double vy, double seconds) {
  const std::string path = std::string(CASCADE_TEST_POLICIES_DIR) + "/" + policy_file;
  std::map<std::string, double> robot_set;
  robot::RobotAsset asset;
  std::string error;
  WalkResult r;
  if (!train::ReadPolicyRobotSet(path, &robot_set, &error) ||
      !train::LoadCheckedRobot(test::RobotDir(robot), robot_set, &asset, &error)) {
    ADD_FAILURE() << error;
    r.fell = true;
    return r;
  }
  std::unique_ptr<sim::World> world = test::MakeWorld(asset, "flat");
  sim::Simulation sim(*world);
  sim.ResetToStand();
  policy::Policy p;
  EXPECT_TRUE(LoadPolicyForRobot(path, asset.description, &p, &error)) << error;
  CascadeController controller(sim.model(), sim.index(), sim.description(), control::RegulatorSpecOf(sim.description()),
                               p);
  controller.SetCommand({vx, vy, 0});
  controller.Reset(sim.Measure());
  // The per-step average against the command, after 2 s.
  struct Tracking final : rollout::Observer {
    double vx = 0, vy = 0;
    WalkResult* r = nullptr;
    double sum_x2 = 0, sum_y2 = 0;
    long samples = 0;
    GaitStatistics gait;  // Flat ground: every ground height 0.
    void OnTick(rollout::Rollout& run) override {
      const control::ControllerStatus& s = run.walking()->status();
      gait.Tick(s, run.measured(), 0, 0);
      if (!s.switched || run.measured().time < 2.0) return;
      const double ex = s.step_average_x - vx, ey = s.step_average_y - vy;
      r->max_velocity_error = std::max({r->max_velocity_error, std::abs(ex), std::abs(ey)});
      sum_x2 += ex * ex;
      sum_y2 += ey * ey;
      ++samples;
    }
  };
  // Stricter than rollout::HasFallen (robot.fall_height): the base below (27)'s min_height or
  // |pitch| > 1 rad counts as a fall here.
  struct Crouch final : rollout::Observer {
    double min_height = 0;
    void OnTick(rollout::Rollout& run) override {
      const sim::Measurements& m = run.measured();
      if (m.base_position[2] < min_height || std::abs(m.rpy[1]) > 1.0) run.Stop();
    }
  } crouch;
  crouch.min_height = train::TerminationSpecOf(asset.description).min_height;
  Tracking tracking;
  tracking.vx = vx;
  tracking.vy = vy;
  tracking.r = &r;
  tracking.gait.Reset(sim.Measure(), 0, 0);
  rollout::FallTerminator fall;
  rollout::Rollout run(sim, controller);
  run.AddObserver(&fall);
  run.AddObserver(&crouch);
  run.AddObserver(&tracking);
  run.Start(std::lround(seconds / sim.model()->opt.timestep));
  r.fell = run.Run() != rollout::End::kDuration;
  r.seconds = run.tick_time();
  const double sum_x2 = tracking.sum_x2, sum_y2 = tracking.sum_y2;
  const long samples = tracking.samples;
  r.gait = tracking.gait.Result();
  if (samples > 0) {
    r.vx_rmse = std::sqrt(sum_x2 / static_cast<double>(samples));
    r.vy_rmse = std::sqrt(sum_y2 / static_cast<double>(samples));
  }
  return r;
}

// What a walk of the grid must show besides tracking (ExpectWalksTheGrid's `rmse`).
struct GridExpectations {
  std::optional<double> backward_rmse = std::nullopt;  // Per-step RMS bound where v_x < 0 (m/s); unset: `rmse`.
  double max_guard_fraction = 1.0;                     // Of the steps ended by a guard (min_phase or max_phase).
  double min_mean_step = 0.0;                          // s
  double min_pelvis = 0.0, max_pelvis = 10.0;  // Mean pelvis height above the ground (m).
  double seconds = 10.0;
};

// Walks the policy at every v_x of `vxs` x v_y in {-0.2, 0, 0.2}: no fall, the per-step RMS
// below `rmse` on both axes (m/s), and `expect` in each cell.
void ExpectWalksTheGrid(const std::string& robot, const std::string& policy_file, std::initializer_list<double> vxs,
                        double rmse, const GridExpectations& expect = {}) {
  for (double vx : vxs) {
    for (double vy : {-0.2, 0.0, 0.2}) {
      SCOPED_TRACE(policy_file + " vx " + std::to_string(vx) + " vy " + std::to_string(vy));
      const WalkResult r = Walk(robot, policy_file, vx, vy, expect.seconds);
      EXPECT_FALSE(r.fell) << "fell after " << r.seconds << " s";
      const double b = vx < 0 ? expect.backward_rmse.value_or(rmse) : rmse;
      EXPECT_LT(r.vx_rmse, b);
      EXPECT_LT(r.vy_rmse, b);
      EXPECT_LE(r.gait.GuardFraction(), expect.max_guard_fraction);
      EXPECT_GT(r.gait.mean_step_duration_s, expect.min_mean_step);
      EXPECT_GT(r.gait.mean_pelvis_height_m, expect.min_pelvis);
      EXPECT_LT(r.gait.mean_pelvis_height_m, expect.max_pelvis);
    }
  }
}

TEST(ShippedPolicyTest, RabbitWalks) {
  for (double vx : {0.2, 0.5, 0.8}) {
    const WalkResult r = Walk("rabbit", "rabbit.json", vx, 0, 10.0);
    EXPECT_FALSE(r.fell) << "vx " << vx << ": fell after " << r.seconds << " s";
    EXPECT_LT(r.max_velocity_error, 0.2) << "vx " << vx;
  }
}

// The command grid of the from-scratch issue, 10 s each (the closing note quotes 20 s
// runs): the policy learned without a gait prior.
TEST(ShippedPolicyTest, CassieFromScratchWalksAndTracksEveryCommand) {
  ExpectWalksTheGrid("cassie", "cassie.json", {-0.3, 0.0, 0.3, 0.6}, kCassieRmseBound);
}

// From scratch with a later guard (its robot_set: gait.min_phase 0.65, 0.26 s), the search's
// at 0.8: the ground reaction ends every step, 0.298-0.314 s in, in the README's 20 s walks.
// 20 s here too, as issue 12 asks: in 10 s walks the backward start weighs twice as much.
TEST(ShippedPolicyTest, CassieWithGroundEndedStepsWalksAndTracksEveryCommand) {
  ExpectWalksTheGrid("cassie", "cassie_ground_steps.json", {-0.3, 0.0, 0.3, 0.6}, kCassieRmseBound,
                     {.max_guard_fraction = 0.05, .min_mean_step = 0.29, .seconds = 20.0});
}

// The same grid for the policy trained from the hand-chosen stepping-in-place gait.
TEST(ShippedPolicyTest, CassieFromAGaitPriorWalksAndTracksEveryCommand) {
  ExpectWalksTheGrid("cassie", "cassie_gait_prior.json", {-0.3, 0.0, 0.3, 0.6}, kCassieRmseBound,
                     {.backward_rmse = kCassieBackwardRmseBound});
}

// The command matrix of the Digit issue, 10 s each (the closing note quotes 20 s runs).
TEST(ShippedPolicyTest, DigitWalksAndTracksEveryCommand) {
  ExpectWalksTheGrid("digit", "digit.json", {-0.3, 0.0, 0.3, 0.5}, kDigitRmseBound);
}

// The same matrix for the Digit policy learned from scratch (no gait prior), 10 s each.
TEST(ShippedPolicyTest, DigitFromScratchWalksAndTracksEveryCommand) {
  ExpectWalksTheGrid("digit", "digit_scratch.json", {-0.3, 0.0, 0.3, 0.5}, kDigitScratchRmseBound);
}

// Digit from scratch with later guards (its robot_set: gait.min_phase 0.55, 0.275 s; the
// search's 0.65): in the README's 20 s walks every step is ended by the ground reaction,
// 0.314-0.324 s in, with the pelvis at 0.965-0.992 m, inside Table 4's band (1.0 +- 0.04).
// The guard bound leaves slack, as for Cassie: a guard-held gait ends ~100 % there.
TEST(ShippedPolicyTest, DigitWithGroundEndedStepsWalksAndTracksEveryCommand) {
  ExpectWalksTheGrid(
      "digit", "digit_ground_steps.json", {-0.3, 0.0, 0.3, 0.5}, kDigitGroundStepsRmseBound,
      {.max_guard_fraction = 0.05, .min_mean_step = 0.3, .min_pelvis = 0.96, .max_pelvis = 1.04, .seconds = 20.0});
}

}  // namespace
}  // namespace cascade::control
