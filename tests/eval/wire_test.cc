// Evaluation runs as bytes (eval/wire.h), what an MPI job's ranks send the leader: a real
// run comes back with every field, and bytes that end early or run on are refused.
#include "cascade/eval/wire.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>

#include "support/policies.h"

namespace cascade::eval {
namespace {

Scenario PushedWalk() {
  Scenario s;
  s.name = "wire";
  s.source = "test";
  s.duration = 2.5;
  s.command = {{0, 0.2, 0, 0}, {1, 0.3, -0.1, 0.05}};
  s.pushes = {{.start = 1.2, .duration = 0.1, .force = {30, -10, 0}, .frame = PushFrame::kHeading, .body = ""}};
  s.terrain.kind = sim::TerrainSpec::Kind::kSlope;
  s.terrain.slope_deg = 2;
  s.mismatch.randomize = true;
  s.mismatch.randomize_seed = 7;
  s.noise.joint_pos = 1e-3;
  s.actuator_delay = 1;
  s.seed = 3;
  return s;
}

TEST(WireTest, ARealRunComesBackWhole) {
  EvalOptions options;
  options.policy_path = test::StepInPlacePath();
  EvalResult run;
  std::string error;
  ASSERT_TRUE(RunScenario(test::Cassie(), test::StepInPlace(), PushedWalk(), options, &run, &error)) << error;
  ASSERT_GT(run.samples.size(), 100u);
  ASSERT_GT(run.step_samples.size(), 3u);
  run.summary.robot_set = {{"gait.min_phase", 0.65}, {"termination.feet_min", 0.1}};  // As a robot_set policy's.

  std::string bytes = "x";  // Decoding starts where it is told.
  EncodeResult(run, &bytes);
  size_t at = 1;
  EvalResult back;
  ASSERT_TRUE(DecodeResult(bytes, &at, &back));
  EXPECT_EQ(at, bytes.size());
  // Every summary field, the scenario as run, the time series and the step samples.
  EXPECT_EQ(SummaryJson(back).dump(), SummaryJson(run).dump());
  EXPECT_EQ(TimeseriesCsv(back), TimeseriesCsv(run));
  EXPECT_EQ(StepsCsv(back), StepsCsv(run));
  EXPECT_EQ(back.joints, run.joints);
  ASSERT_EQ(back.samples.size(), run.samples.size());
  EXPECT_EQ(back.samples.back().qd, run.samples.back().qd);  // Not in timeseries.csv.
  EXPECT_EQ(back.scenario.pushes[0].body, run.scenario.pushes[0].body);
  EXPECT_EQ(back.scenario.terrain.half_size, run.scenario.terrain.half_size);
  EXPECT_EQ(back.summary.gait.ended_by, run.summary.gait.ended_by);
  EXPECT_EQ(back.summary.robot_set, run.summary.robot_set);
  EXPECT_EQ(SummaryJson(back)["robot_set"]["gait.min_phase"], 0.65);
}

TEST(WireTest, AScenarioComesBackWhole) {
  const Scenario s = PushedWalk();
  std::string bytes;
  EncodeScenario(s, &bytes);
  EncodeScenario(Scenario{}, &bytes);
  size_t at = 0;
  Scenario a, b;
  ASSERT_TRUE(DecodeScenario(bytes, &at, &a));
  ASSERT_TRUE(DecodeScenario(bytes, &at, &b));
  EXPECT_EQ(at, bytes.size());
  EXPECT_EQ(a.name, "wire");
  EXPECT_EQ(a.command.size(), 2u);
  EXPECT_EQ(a.command[1].vy, -0.1);
  EXPECT_EQ(a.pushes[0].frame, PushFrame::kHeading);
  EXPECT_EQ(a.pushes[0].force[1], -10);
  EXPECT_EQ(a.terrain.slope_deg, 2);
  EXPECT_EQ(a.mismatch.randomize_seed, 7u);
  EXPECT_EQ(a.noise.joint_pos, 1e-3);
  EXPECT_EQ(a.actuator_delay, 1);
  EXPECT_EQ(a.seed, 3u);
  EXPECT_EQ(b.name, Scenario{}.name);
}

TEST(WireTest, TruncatedOrCorruptBytesAreRefused) {
  std::string bytes;
  EncodeScenario(PushedWalk(), &bytes);
  for (size_t n : {size_t{0}, size_t{7}, bytes.size() / 2, bytes.size() - 1}) {
    size_t at = 0;
    Scenario s;
    s.name = "kept";
    EXPECT_FALSE(DecodeScenario(bytes.substr(0, n), &at, &s)) << n << " bytes";
    EXPECT_EQ(s.name, "kept");  // Untouched on failure.
    EXPECT_EQ(at, 0u);
  }
  // A starting point past the end.
  {
    size_t past = bytes.size() + 5;
    Scenario s;
    EXPECT_FALSE(DecodeScenario(bytes, &past, &s));
  }
  // A length that claims more than there is.
  std::string huge(8, '\xff');
  size_t at = 0;
  Scenario s;
  EXPECT_FALSE(DecodeScenario(huge, &at, &s));
  EvalResult r;
  EXPECT_FALSE(DecodeResult(huge, &at, &r));
}

// A result whose summary carries a robot_set: every strict prefix of its bytes is refused.
TEST(WireTest, EveryPrefixOfAResultWithARobotSetIsRefused) {
  EvalResult run;
  run.summary.robot = "cassie";
  run.summary.robot_set = {{"gait.min_phase", 0.65}, {"termination.feet_min", 0.1}};
  run.scenario = PushedWalk();
  std::string bytes;
  EncodeResult(run, &bytes);
  for (size_t n = 0; n < bytes.size(); ++n) {
    size_t at = 0;
    EvalResult back;
    EXPECT_FALSE(DecodeResult(bytes.substr(0, n), &at, &back)) << n << " of " << bytes.size() << " bytes";
  }
  size_t at = 0;
  EvalResult back;
  ASSERT_TRUE(DecodeResult(bytes, &at, &back));
  EXPECT_EQ(back.summary.robot_set, run.summary.robot_set);
}

}  // namespace
}  // namespace cascade::eval
