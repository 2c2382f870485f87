// Tests for the Section VI suites: the batch runner (results by index, the same with any
// thread count, progress, errors), the push sweep (grid shape, a tiny push survived and
// an absurd one not), the slope and rough-terrain suites (the requested terrains, the
// limits over a list of angles), limit cycles (the Poincare section), and the learning
// curve reader (the shipped Rabbit log; malformed files named in the error). Real, short
// runs of the shipped hand-made Cassie policy, which steps in place and walks slowly.
#include "cascade/eval/batch.h"
#include "cascade/eval/suites/command_grid.h"
#include "cascade/eval/suites/learning_curve.h"
#include "cascade/eval/suites/limit_cycle.h"
#include "cascade/eval/suites/push_recovery.h"
#include "cascade/eval/suites/rough_terrain.h"
#include "cascade/eval/suites/slopes.h"
#include "cascade/eval/suites/speed_tracking.h"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cascade/control/motion_policy.h"
#include "support/policies.h"
#include "support/robots.h"

namespace cascade::eval {
namespace {

using test::Cassie;
using test::StepInPlace;
const std::string kPoliciesDir = test::PoliciesDir();
const std::string kPolicyPath = test::StepInPlacePath();
const std::string kRabbitProgress = kPoliciesDir + "/rabbit_progress.csv";

Scenario Walk(const std::string& name, double duration, double vx) {
  Scenario s;
  s.name = name;
  s.duration = duration;
  s.command = {{.t = 0, .vx = vx}};
  return s;
}

// ---- RunBatch ----------------------------------------------------------------------------

// The results sit at their scenario's index and are the same bits with 1 or 3 threads,
// though the runs differ in length (so they finish out of order) and one has noise.
TEST(BatchTest, ResultsDoNotDependOnTheThreadCount) {
  std::vector<Scenario> scenarios = {Walk("a", 1.0, 0.0), Walk("b", 1.6, 0.1), Walk("c", 0.6, 0.2),
                                     Walk("d", 1.2, 0.0)};
  scenarios[3].noise.velocity = 0.02;
  scenarios[3].seed = 5;
  std::vector<std::vector<EvalResult>> results(2);
  for (int k = 0; k < 2; ++k) {
    BatchOptions options;
    options.threads = k == 0 ? 1 : 3;
    std::vector<BatchProgress> reports;
    std::mutex mutex;
    options.progress = [&](const BatchProgress& p) {
      const std::lock_guard<std::mutex> lock(mutex);  // The callback is serialized already; this checks nothing races.
      reports.push_back(p);
    };
    std::string error;
    ASSERT_TRUE(RunBatch(Cassie(), StepInPlace(), scenarios, options, &results[k], &error)) << error;
    ASSERT_EQ(reports.size(), scenarios.size());
    for (size_t i = 0; i < reports.size(); ++i) {
      EXPECT_EQ(reports[i].done, static_cast<int>(i + 1));
      EXPECT_EQ(reports[i].total, 4);
      EXPECT_GE(reports[i].elapsed_s, 0);
    }
    EXPECT_EQ(reports.back().eta_s, 0);
    // With one thread the longest run starts (and so ends) first.
    if (options.threads == 1) {
      EXPECT_EQ(reports.front().label, "b");
    }
  }
  for (size_t i = 0; i < scenarios.size(); ++i) {
    EXPECT_EQ(results[0][i].summary.scenario, scenarios[i].name);
    EXPECT_NEAR(results[0][i].summary.time_survived_s, scenarios[i].duration, 1e-9);
    EXPECT_EQ(SummaryJson(results[0][i]).dump(), SummaryJson(results[1][i]).dump()) << scenarios[i].name;
    EXPECT_EQ(StepsCsv(results[0][i]), StepsCsv(results[1][i])) << scenarios[i].name;
    EXPECT_TRUE(results[0][i].samples.empty()) << "a sweep keeps no time series unless asked";
  }
}

TEST(BatchTest, KeepsTheTimeSeriesOfTheRunsAskedFor) {
  BatchOptions options;
  options.threads = 2;
  options.keep_samples_of = {1};
  std::vector<EvalResult> results;
  std::string error;
  ASSERT_TRUE(RunBatch(Cassie(), StepInPlace(), {Walk("a", 0.3, 0), Walk("b", 0.3, 0)}, options, &results, &error))
      << error;
  EXPECT_TRUE(results[0].samples.empty());
  ASSERT_EQ(results[1].samples.size(), 31u);  // Every 10 ms and the end.
  EXPECT_EQ(results[1].samples.back().qd.size(), results[1].joints.size());
}

// A run that cannot be set up fails the batch with its own error, the first by index.
TEST(BatchTest, FailsWithTheFirstBrokenScenario) {
  std::vector<Scenario> scenarios = {Walk("ok", 0.2, 0), Walk("bad1", 0.2, 0), Walk("bad2", 0.2, 0)};
  for (const int i : {1, 2}) {
    scenarios[i].source = scenarios[i].name + ".toml";
    scenarios[i].pushes = {PushSpec{.start = 0.1, .duration = 0.05, .force = {1, 0, 0}, .body = "no_body"}};
  }
  std::vector<EvalResult> results;
  std::string error;
  BatchOptions options;
  options.threads = 3;
  EXPECT_FALSE(RunBatch(Cassie(), StepInPlace(), scenarios, options, &results, &error));
  EXPECT_EQ(error, "bad1.toml: push[0].body: robot cassie has no body 'no_body'");
}

// ---- Push recovery -----------------------------------------------------------------------

TEST(PushSweepTest, ScenariosPushInEveryDirectionOfTheHeadingFrame) {
  PushSweepOptions o;
  o.directions = 4;
  o.magnitudes = {10, 20, 30};
  const std::vector<Scenario> s = PushSweepScenarios(o);
  ASSERT_EQ(s.size(), 1u + 4 * 3);
  EXPECT_TRUE(s[0].pushes.empty()) << "index 0 is the baseline";
  EXPECT_NEAR(s[0].duration, o.settle + o.push_duration + o.observe, 1e-12);
  const std::vector<sim::Vec3> unit = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};  // Forward, left, back, right.
  for (int d = 0; d < 4; ++d) {
    for (int m = 0; m < 3; ++m) {
      const Scenario& run = s[1 + 3 * d + m];
      ASSERT_EQ(run.pushes.size(), 1u);
      const PushSpec& p = run.pushes[0];
      EXPECT_EQ(p.frame, PushFrame::kHeading);
      EXPECT_EQ(p.start, o.settle);
      EXPECT_EQ(p.duration, o.push_duration);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(p.force[k], o.magnitudes[m] * unit[d][k]) << run.name << " axis " << k;
      ASSERT_EQ(run.command.size(), 1u);
      EXPECT_EQ(run.command[0].vx, o.vx);
    }
  }
}

// The main check: the grid has the shape of the options, a push the robot cannot notice
// is survived in every direction, and 5000 N for 0.2 s (1000 N s, ~30 m/s of velocity
// change for Cassie's 33 kg) is not.
TEST(PushSweepTest, TinyPushesAreSurvivedAndAbsurdOnesAreNot) {
  PushSweepOptions o;
  o.vx = 0.1;
  o.settle = 1.0;
  o.push_duration = 0.2;
  o.observe = 1.5;
  o.directions = 4;
  o.magnitudes = {5, 5000};
  BatchOptions batch;
  batch.threads = 2;
  PushSweepResult r;
  std::string error;
  ASSERT_TRUE(RunPushSweep(Cassie(), StepInPlace(), o, batch, &r, &error)) << error;
  EXPECT_FALSE(r.baseline.fell);
  EXPECT_EQ(r.body, "pelvis");
  ASSERT_EQ(r.directions_deg, (std::vector<double>{0, 90, 180, 270}));
  ASSERT_EQ(r.cells.size(), 4u);
  EXPECT_EQ(r.cells_total, 8);
  EXPECT_EQ(r.survived, 4);
  for (size_t d = 0; d < 4; ++d) {
    ASSERT_EQ(r.cells[d].size(), 2u);
    const PushCell& tiny = r.cells[d][0];
    const PushCell& absurd = r.cells[d][1];
    EXPECT_EQ(tiny.direction_deg, r.directions_deg[d]);
    EXPECT_EQ(tiny.magnitude_n, 5);
    EXPECT_NEAR(tiny.impulse_ns, 1.0, 1e-12);
    EXPECT_NEAR(absurd.impulse_ns, 1000, 1e-9);
    EXPECT_TRUE(tiny.survived) << DirectionName(tiny.direction_deg);
    EXPECT_TRUE(std::isnan(tiny.fall_after_push_s));
    EXPECT_FALSE(absurd.survived) << DirectionName(absurd.direction_deg);
    EXPECT_FALSE(absurd.fell_before_push);
    EXPECT_GT(absurd.fall_after_push_s, 0);
    EXPECT_LT(absurd.fall_after_push_s, o.push_duration + o.observe);
    EXPECT_NEAR(r.max_survived_impulse_ns[d], 1.0, 1e-12);
    EXPECT_NEAR(r.robust_impulse_ns[d], 1.0, 1e-12);
  }
}

// The limits per direction from a grid that is not monotonic: the largest survived and
// the largest below which everything survived differ.
TEST(PushSweepTest, LimitsPerDirection) {
  PushSweepOptions o;
  o.directions = 2;
  o.magnitudes = {100, 200, 300};
  o.push_duration = 0.1;
  // Baseline, then direction 0: ok, fell, ok; direction 1: fell before the push, ...
  std::vector<EvalResult> runs(7);
  auto fall = [&](size_t i, double t) {
    runs[i].summary.fell = true;
    runs[i].summary.time_survived_s = t;
  };
  fall(2, o.settle + 0.5);
  fall(4, o.settle - 1);
  fall(5, o.settle + 0.3);
  fall(6, o.settle + 0.2);
  const PushSweepResult r = CollectPushSweep(o, runs);
  EXPECT_EQ(r.survived, 2);
  EXPECT_NEAR(r.max_survived_impulse_ns[0], 30, 1e-9);
  EXPECT_NEAR(r.robust_impulse_ns[0], 10, 1e-9);
  EXPECT_NEAR(r.cells[0][1].fall_after_push_s, 0.5, 1e-9);
  EXPECT_TRUE(r.cells[1][0].fell_before_push);
  EXPECT_TRUE(std::isnan(r.cells[1][0].fall_after_push_s));
  EXPECT_EQ(r.max_survived_impulse_ns[1], 0);
  EXPECT_EQ(r.robust_impulse_ns[1], 0);
}

TEST(PushSweepTest, RejectsBadOptions) {
  PushSweepOptions o;
  std::string error;
  EXPECT_TRUE(ValidatePushSweep(o, &error)) << error;
  o.magnitudes = {100, 50};
  EXPECT_FALSE(ValidatePushSweep(o, &error));
  EXPECT_EQ(error, "push sweep: magnitudes must be positive and increasing (got 50 N at index 1)");
  o.magnitudes = {};
  EXPECT_FALSE(ValidatePushSweep(o, &error));
  EXPECT_EQ(error, "push sweep: no force magnitudes");
  o = {};
  o.directions = 0;
  EXPECT_FALSE(ValidatePushSweep(o, &error));
  EXPECT_EQ(error, "push sweep: directions must be in [1, 360] (got 0)");
  PushSweepResult ignored;
  EXPECT_FALSE(RunPushSweep(Cassie(), StepInPlace(), o, {}, &ignored, &error));
}

TEST(PushSweepTest, NamesDirections) {
  EXPECT_EQ(DirectionName(0), "forward");
  EXPECT_EQ(DirectionName(45), "forward-left");
  EXPECT_EQ(DirectionName(90), "left");
  EXPECT_EQ(DirectionName(180), "backward");
  EXPECT_EQ(DirectionName(270), "right");
  EXPECT_EQ(DirectionName(315), "forward-right");
  EXPECT_EQ(DirectionName(-90), "right");
  EXPECT_EQ(DirectionName(30), "30 deg");
}

// ---- Slopes and rough terrain ------------------------------------------------------------

TEST(SlopeSuiteTest, RunsTheRequestedAngles) {
  SlopeSuiteOptions o;
  o.degrees = {0, 4, -7};
  o.duration = 1.0;
  o.vx = 0.1;
  BatchOptions batch;
  batch.threads = 2;
  SlopeSuiteResult r;
  std::string error;
  ASSERT_TRUE(RunSlopeSuite(Cassie(), StepInPlace(), o, batch, &r, &error)) << error;
  ASSERT_EQ(r.runs.size(), 3u);
  EXPECT_EQ(r.runs[0].label, "flat");
  EXPECT_EQ(r.runs[1].label, "up 4 deg");
  EXPECT_EQ(r.runs[2].label, "down 7 deg");
  EXPECT_EQ(r.runs[0].summary.terrain, "flat");
  EXPECT_EQ(r.runs[1].summary.terrain.rfind("slope 4 deg", 0), 0u) << r.runs[1].summary.terrain;
  EXPECT_EQ(r.runs[2].summary.terrain.rfind("slope -7 deg", 0), 0u) << r.runs[2].summary.terrain;
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.runs[i].parameter, o.degrees[i]);
    EXPECT_EQ(r.runs[i].summary.duration_s, 1.0);
    EXPECT_EQ(r.runs[i].survived, !r.runs[i].summary.fell);
    EXPECT_FALSE(r.runs[i].steps.empty());
  }
}

TEST(SlopeSuiteTest, LimitsNeedEveryGentlerAngle) {
  SlopeSuiteOptions o;
  o.degrees = {0, 3, 1, 2, 4, -1, -2};
  std::vector<EvalResult> runs(o.degrees.size());
  runs[4].summary.fell = true;  // Up 4 fails, so up to 3.
  runs[6].summary.fell = true;  // Down 2 fails, so down to 1.
  SlopeSuiteResult r = CollectSlopeSuite(o, runs);
  EXPECT_EQ(r.max_up_deg, 3);
  EXPECT_EQ(r.max_down_deg, 1);
  EXPECT_EQ(r.survived, 5);
  runs[2].summary.fell = true;  // Up 1 fails: up 2 and 3 do not count.
  EXPECT_EQ(CollectSlopeSuite(o, runs).max_up_deg, 0);
  runs[0].summary.fell = true;  // Flat fails: nothing counts.
  EXPECT_EQ(CollectSlopeSuite(o, runs).max_down_deg, 0);
  std::string error;
  o.degrees = {50};
  EXPECT_FALSE(ValidateSlopeSuite(o, &error));
  EXPECT_EQ(error, "slopes: angles must be within (-45, 45) degrees (got 50)");
}

TEST(RoughSuiteTest, RunsEveryAmplitude) {
  RoughSuiteOptions o;
  o.amplitudes = {0, 0.03};
  o.duration = 0.8;
  RoughSuiteResult r;
  std::string error;
  ASSERT_TRUE(RunRoughSuite(Cassie(), StepInPlace(), o, {}, &r, &error)) << error;
  ASSERT_EQ(r.runs.size(), 2u);
  EXPECT_EQ(r.runs[0].label, "flat");
  EXPECT_EQ(r.runs[0].summary.terrain, "flat");
  EXPECT_EQ(r.runs[1].label, "rough 0.03 m");
  EXPECT_EQ(r.runs[1].summary.terrain.rfind("rough", 0), 0u) << r.runs[1].summary.terrain;
  o.amplitudes = {0.7};
  EXPECT_FALSE(ValidateRoughSuite(o, &error));
  EXPECT_EQ(error, "rough terrain: amplitudes must be in [0, 0.5] m (got 0.7)");
}

// ---- Command grid ------------------------------------------------------------------------

TEST(CommandGridTest, OneConstantCommandPerCell) {
  CommandGridOptions o;
  o.vx = {-0.3, 0.5};
  o.vy = {-0.2, 0, 0.2};
  o.duration = 7;
  const std::vector<Scenario> s = CommandGridScenarios(o);
  ASSERT_EQ(s.size(), 6u);
  for (size_t i = 0; i < 2; ++i) {
    for (size_t k = 0; k < 3; ++k) {
      const Scenario& run = s[i * 3 + k];
      EXPECT_EQ(run.duration, 7) << run.name;
      EXPECT_EQ(run.source, "suite:command_grid");
      EXPECT_EQ(run.terrain.kind, sim::TerrainSpec::Kind::kFlat) << run.name;
      EXPECT_TRUE(run.pushes.empty()) << run.name;
      ASSERT_EQ(run.command.size(), 1u) << run.name;
      for (const double t : {0.0, 3.0, 7.0}) {
        EXPECT_EQ(CommandAt(run, t).vx, o.vx[i]) << run.name << " at " << t;
        EXPECT_EQ(CommandAt(run, t).vy, o.vy[k]) << run.name << " at " << t;
        EXPECT_EQ(CommandAt(run, t).heading, 0) << run.name;
      }
    }
  }
  EXPECT_EQ(s[0].name, "grid_vx-0.3_vy-0.2");
  EXPECT_EQ(s[4].name, "grid_vx0.5_vy0");
  // The defaults: 4 x 3 cells of 20 s, 0.1 m/s; a planar robot's grid is forward only.
  const CommandGridOptions d;
  EXPECT_EQ(d.vx, (std::vector<double>{-0.3, 0, 0.3, 0.5}));
  EXPECT_EQ(d.vy, (std::vector<double>{-0.2, 0, 0.2}));
  EXPECT_EQ(d.duration, 20);
  EXPECT_EQ(d.tolerance, 0.1);
  EXPECT_EQ(CommandGridScenarios(d).size(), 12u);
  const CommandGridOptions planar = PlanarCommandGrid();
  EXPECT_EQ(planar.vx, (std::vector<double>{0.2, 0.5, 0.8}));
  EXPECT_EQ(planar.vy, (std::vector<double>{0}));
  EXPECT_EQ(planar.duration, 20);
}

// A run's result from step samples made by hand, summarized as RunScenario does: the
// per-step average against the command, only the samples after the tracking start.
EvalResult GridRun(double vx, double vy, const std::vector<std::pair<double, double>>& errors, bool fell = false) {
  EvalResult r;
  r.summary.fell = fell;
  r.summary.time_survived_s = fell ? 3.5 : 10;
  // Before the tracking start: a large error that must not count.
  StepSample early;
  early.t = 1;
  early.vx = vx + 0.9;
  early.vy = vy - 0.9;
  early.command = {.vx = vx, .vy = vy};
  r.step_samples.push_back(early);
  for (size_t i = 0; i < errors.size(); ++i) {
    StepSample p;
    p.t = 2.5 + 0.4 * static_cast<double>(i);
    p.vx = vx + errors[i].first;
    p.vy = vy + errors[i].second;
    p.command = {.vx = vx, .vy = vy};
    p.tracked = true;
    r.step_samples.push_back(p);
  }
  for (size_t i = 0; i < r.step_samples.size(); ++i) r.step_samples[i].step = static_cast<long>(i + 1);
  r.summary.steps = static_cast<long>(r.step_samples.size());
  SummarizeTracking(r.step_samples, &r.summary);
  return r;
}

TEST(CommandGridTest, CollectsErrorsAndToleranceFromTheStepSamples) {
  CommandGridOptions o;
  o.vx = {0, 0.3};
  o.vy = {-0.2, 0.2};
  o.tolerance = 0.1;
  const std::vector<EvalResult> runs = {
      GridRun(0, -0.2, {{0.03, -0.04}, {-0.03, 0.04}, {0.03, 0.04}, {-0.03, -0.04}}),  // Within.
      GridRun(0, 0.2, {{0.02, 0.0}, {0.02, 0.0}, {0.02, 0.15}}),  // Small rms, one v_y sample outside.
      GridRun(0.3, -0.2, {{0.01, 0.01}}, true),                   // Fell at 3.5 s.
      GridRun(0.3, 0.2, {}),                                      // Walked, but no step after 2 s.
  };
  const CommandGridResult r = CollectCommandGrid(o, runs);
  ASSERT_EQ(r.cells.size(), 2u);
  ASSERT_EQ(r.cells[0].size(), 2u);
  EXPECT_EQ(r.cells_total, 4);
  EXPECT_EQ(r.walked, 3);
  EXPECT_EQ(r.within_tolerance, 1);

  const CommandCell& within = r.cells[0][0];
  EXPECT_EQ(within.vx, 0);
  EXPECT_EQ(within.vy, -0.2);
  EXPECT_TRUE(within.survived);
  EXPECT_EQ(within.steps, 5);
  EXPECT_EQ(within.tracked_steps, 4);
  EXPECT_EQ(within.time_survived_s, 10);
  EXPECT_NEAR(within.vx_rmse, 0.03, 1e-12);
  EXPECT_NEAR(within.vy_rmse, 0.04, 1e-12);
  EXPECT_NEAR(within.vx_max_error, 0.03, 1e-12);
  EXPECT_NEAR(within.vy_max_error, 0.04, 1e-12);
  EXPECT_TRUE(within.within_tolerance);

  const CommandCell& outside = r.cells[0][1];
  EXPECT_NEAR(outside.vx_rmse, 0.02, 1e-12);
  EXPECT_NEAR(outside.vy_rmse, std::sqrt(0.15 * 0.15 / 3), 1e-12);
  EXPECT_LT(outside.vy_rmse, o.tolerance) << "the rms alone would pass";
  EXPECT_NEAR(outside.vy_max_error, 0.15, 1e-12);
  EXPECT_FALSE(outside.within_tolerance);

  const CommandCell& fell = r.cells[1][0];
  EXPECT_EQ(fell.vx, 0.3);
  EXPECT_FALSE(fell.survived);
  EXPECT_EQ(fell.time_survived_s, 3.5);
  EXPECT_NEAR(fell.vx_max_error, 0.01, 1e-12);
  EXPECT_FALSE(fell.within_tolerance) << "small errors until a fall are not within tolerance";

  const CommandCell& untracked = r.cells[1][1];
  EXPECT_TRUE(untracked.survived);
  EXPECT_EQ(untracked.tracked_steps, 0);
  EXPECT_TRUE(std::isnan(untracked.vx_rmse));
  EXPECT_TRUE(std::isnan(untracked.vy_max_error));
  EXPECT_FALSE(untracked.within_tolerance);

  // The worst rms of the walked cells: v_y of (0, 0.2); the fallen cell does not count.
  EXPECT_NEAR(r.worst_rmse, std::sqrt(0.15 * 0.15 / 3), 1e-12);
  EXPECT_EQ(r.worst_vx, 0);
  EXPECT_EQ(r.worst_vy, 0.2);
  // A tolerance of 0.2 m/s takes the second cell in too.
  o.tolerance = 0.2;
  EXPECT_EQ(CollectCommandGrid(o, runs).within_tolerance, 2);
}

TEST(CommandGridTest, NoWalkedCellHasNoWorstRms) {
  CommandGridOptions o;
  o.vx = {0};
  o.vy = {0};
  const CommandGridResult r = CollectCommandGrid(o, {GridRun(0, 0, {{0.5, 0.5}}, true)});
  EXPECT_EQ(r.walked, 0);
  EXPECT_TRUE(std::isnan(r.worst_rmse));
  EXPECT_TRUE(std::isnan(r.worst_vx));
}

TEST(CommandGridTest, RejectsBadOptions) {
  std::string error;
  EXPECT_TRUE(ValidateCommandGrid({}, &error)) << error;
  EXPECT_TRUE(ValidateCommandGrid(PlanarCommandGrid(), &error)) << error;
  const std::vector<std::pair<CommandGridOptions, std::string>> bad = {
      {{.vx = {}}, "command grid: no vx commands"},
      {{.vy = {}}, "command grid: no vy commands"},
      {{.vx = {0, 0.3, 0.3}}, "command grid: vx commands must be finite and increasing (got 0.3 m/s at index 2)"},
      {{.vy = {0.2, -0.2}}, "command grid: vy commands must be finite and increasing (got -0.2 m/s at index 1)"},
      {{.vx = {0, NAN}}, "command grid: vx commands must be finite and increasing (got nan m/s at index 1)"},
      {{.duration = 0}, "command grid: duration must be in (0, 3600] s (got 0)"},
      {{.duration = -5}, "command grid: duration must be in (0, 3600] s (got -5)"},
      {{.tolerance = -0.1}, "command grid: tolerance must be >= 0 m/s (got -0.1)"},
      {{.tolerance = NAN}, "command grid: tolerance must be >= 0 m/s (got nan)"},
  };
  for (const auto& [options, message] : bad) {
    EXPECT_FALSE(ValidateCommandGrid(options, &error)) << message;
    EXPECT_EQ(error, message);
  }
  CommandGridResult ignored;
  EXPECT_FALSE(RunCommandGrid(Cassie(), StepInPlace(), {.vx = {}}, {}, &ignored, &error));
  EXPECT_EQ(error, "command grid: no vx commands");
}

// Real runs: each cell walks its own command, and the cell's numbers are its run's.
TEST(CommandGridTest, RunsEveryCell) {
  CommandGridOptions o;
  o.vx = {0, 0.1};
  o.vy = {0};
  o.duration = 2.6;
  BatchOptions batch;
  batch.threads = 2;
  CommandGridResult r;
  std::string error;
  ASSERT_TRUE(RunCommandGrid(Cassie(), StepInPlace(), o, batch, &r, &error)) << error;
  ASSERT_EQ(r.cells.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    ASSERT_EQ(r.cells[i].size(), 1u);
    const CommandCell& c = r.cells[i][0];
    EXPECT_EQ(c.vx, o.vx[i]);
    EXPECT_TRUE(c.survived) << c.vx;
    EXPECT_NEAR(c.time_survived_s, 2.6, 1e-9);
    EXPECT_GT(c.steps, c.tracked_steps);
    EXPECT_GT(c.tracked_steps, 0) << c.vx;
    EXPECT_TRUE(std::isfinite(c.vx_rmse)) << c.vx;
    EXPECT_LE(c.vx_rmse, c.vx_max_error + 1e-12);
    EXPECT_LE(c.vy_rmse, c.vy_max_error + 1e-12);
    EXPECT_EQ(c.within_tolerance, c.vx_max_error <= o.tolerance && c.vy_max_error <= o.tolerance);
  }
  EXPECT_EQ(r.walked, 2);
}

// ---- Speed tracking and limit cycles -----------------------------------------------------

TEST(SpeedTrackingTest, CutsTheProfile) {
  SpeedTrackingOptions o;
  o.max_duration = 8;
  Scenario s;
  std::string error;
  ASSERT_TRUE(SpeedTrackingScenario(o, &s, &error)) << error;
  EXPECT_EQ(s.name, "speed_profile");
  EXPECT_EQ(s.duration, 8);
  ASSERT_FALSE(s.command.empty());
  for (const CommandKeyframe& k : s.command) EXPECT_LE(k.t, 8);
  EXPECT_NEAR(CommandAt(s, 7.6).vx, 0.6, 1e-12) << "the profile up to the cut is kept";
  o.scenario = "no_such_profile";
  EXPECT_FALSE(SpeedTrackingScenario(o, &s, &error));
  EXPECT_NE(error.find("speed_profile"), std::string::npos) << "lists the built-ins: " << error;
}

// A synthetic perfectly periodic gait: the Poincare spread is zero; a drift shows in it.
TEST(LimitCycleTest, PoincareSectionOfAPeriodicGait) {
  LimitCycleOptions o;
  o.duration = 4;
  o.skip = 1;
  auto make = [](double drift) {
    EvalResult run;
    run.joints = {"a", "b"};
    for (int i = 0; i <= 400; ++i) {
      Sample s;
      s.t = 0.01 * i;
      const double phase = (i % 40) / 40.0;  // Steps of 0.2 s; right stance in the first half of the cycle.
      s.stance = i % 40 < 20 ? robot::kRight : robot::kLeft;
      s.q = {std::sin(2 * 3.14159265358979 * phase) + drift * s.t, 0.5};
      s.qd = {std::cos(2 * 3.14159265358979 * phase), 0};
      run.samples.push_back(s);
    }
    return run;
  };
  const LimitCycleResult periodic = CollectLimitCycle(o, make(0));
  EXPECT_EQ(periodic.section_crossings, 7);  // Right stances starting at 1.2, 1.6, ..., 3.6 s.
  ASSERT_EQ(periodic.joints.size(), 2u);
  EXPECT_NEAR(periodic.joints[0].section_q_std, 0, 1e-9);
  EXPECT_NEAR(periodic.joints[0].section_qd_std, 0, 1e-9);
  EXPECT_NEAR(periodic.joints[1].q_min, 0.5, 1e-12);
  EXPECT_NEAR(periodic.joints[0].qd_max, 1, 1e-3);
  const LimitCycleResult drifting = CollectLimitCycle(o, make(0.1));
  EXPECT_NEAR(drifting.joints[0].section_q_std, 0.1 * 0.4 * 2, 0.01);  // sd of 7 points 0.04 s apart x 0.1.
}

TEST(LimitCycleTest, RealWalkHasJointVelocitiesAndOrbits) {
  LimitCycleOptions o;
  o.vx = 0.1;
  o.duration = 3;
  o.skip = 1;
  LimitCycleResult r;
  std::string error;
  ASSERT_TRUE(RunLimitCycle(Cassie(), StepInPlace(), o, {}, &r, &error)) << error;
  EXPECT_FALSE(r.run.summary.fell);
  ASSERT_EQ(r.joints.size(), 10u);
  EXPECT_GE(r.section_crossings, 3);
  for (const JointCycle& j : r.joints) {
    EXPECT_LT(j.q_min, j.q_max) << j.joint;
    EXPECT_LT(j.qd_min, 0) << j.joint;
    EXPECT_GT(j.qd_max, 0) << j.joint;
    EXPECT_TRUE(std::isfinite(j.section_q_std)) << j.joint;
  }
  // qd is the joint velocity: on average it matches the finite difference of q (which
  // smooths over the impacts).
  const std::vector<Sample>& s = r.run.samples;
  double error_sum = 0, scale_sum = 0;
  for (size_t i = 101; i + 2 < s.size(); ++i) {
    const double fd = (s[i + 1].q[3] - s[i - 1].q[3]) / (s[i + 1].t - s[i - 1].t);
    error_sum += std::abs(fd - s[i].qd[3]);
    scale_sum += std::abs(s[i].qd[3]);
  }
  EXPECT_GT(scale_sum / static_cast<double>(s.size() - 103), 0.5) << "the knee swings";
  EXPECT_LT(error_sum, 0.2 * scale_sum);
  o.skip = 5;
  EXPECT_FALSE(RunLimitCycle(Cassie(), StepInPlace(), o, {}, &r, &error));
  EXPECT_EQ(error, "limit cycle: skip must be in [0, duration = 3) s (got 5)");
}

// ---- The learning curve ------------------------------------------------------------------

TEST(LearningCurveTest, ReadsTheShippedRabbitProgress) {
  LearningCurve c;
  std::string error;
  ASSERT_TRUE(ReadLearningCurve(kRabbitProgress, &c, &error)) << error;
  EXPECT_EQ(c.path, kRabbitProgress);
  ASSERT_EQ(c.update.size(), 934u);
  for (const std::vector<double>* column : {&c.episodes, &c.sim_steps, &c.wall_seconds, &c.return_mean,
                                            &c.return_max, &c.return_min, &c.eval_return}) {
    EXPECT_EQ(column->size(), c.update.size());
  }
  EXPECT_EQ(c.update.front(), 1);
  EXPECT_EQ(c.update.back(), 934);
  EXPECT_EQ(c.episodes.front(), 24);
  EXPECT_NEAR(c.wall_seconds.front(), 0.399269397, 1e-12);
  EXPECT_TRUE(std::is_sorted(c.wall_seconds.begin(), c.wall_seconds.end()));
  for (size_t i = 0; i < c.update.size(); ++i) {
    EXPECT_LE(c.return_min[i], c.return_mean[i]);
    EXPECT_LE(c.return_mean[i], c.return_max[i]);
  }
  // The shipped policy's metadata names the update and return of the best evaluation.
  const nlohmann::json policy = nlohmann::json::parse(test::ReadText(kPoliciesDir + "/rabbit.json"));
  const LearningCurveSummary s = SummarizeLearningCurve(c);
  EXPECT_EQ(s.updates, 934);
  EXPECT_EQ(s.best_eval_update, policy["metadata"]["update"].get<double>());
  EXPECT_DOUBLE_EQ(s.best_eval_return, policy["metadata"]["eval_return"].get<double>());
  EXPECT_EQ(s.wall_seconds, c.wall_seconds.back());
}

class MalformedProgressTest : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

// Each malformed file fails with one line that starts with the file (and line) and says
// what is wrong.
TEST_P(MalformedProgressTest, IsRejectedNamingTheFile) {
  test::TempDir dir;
  const std::string path = dir / "progress.csv";
  test::WriteText(path, GetParam().first);
  LearningCurve c;
  c.path = "untouched";
  std::string error;
  EXPECT_FALSE(ReadLearningCurve(path, &c, &error));
  EXPECT_EQ(error, path + GetParam().second);
  EXPECT_EQ(c.path, "untouched");
}

const char kHeader[] = "update,episodes,sim_steps,wall_seconds,return_mean,return_max,return_min,eval_return\n";

INSTANTIATE_TEST_SUITE_P(
    Files, MalformedProgressTest,
    ::testing::Values(
        std::pair<std::string, std::string>{"", ": empty (expected a progress.csv header line)"},
        std::pair<std::string, std::string>{kHeader, ": no update rows after the header"},
        std::pair<std::string, std::string>{"update,episodes\n1,2\n",
                                            ":1: no column 'sim_steps' (not a cascade train progress.csv?)"},
        std::pair<std::string, std::string>{std::string(kHeader) + "1,24,100,0.5,-3,1,-5,nan\n2,48,200,1.0,-2,1\n",
                                            ":3: 6 fields, the header has 8"},
        std::pair<std::string, std::string>{
            std::string(kHeader) + "1,24,100,0.5,-3,1,-5,nan\n2,48,200,1.0,-2,x1,-4,3\n",
            ":3: return_max: 'x1' is not a number"},
        std::pair<std::string, std::string>{std::string(kHeader) + "1,24,100,0.5,-3,1,-5,\n",
                                            ":2: eval_return: '' is not a number"},
        std::pair<std::string, std::string>{std::string(kHeader) + "2,24,100,0.5,-3,1,-5,1\n2,48,200,1,-2,1,-4,3\n",
                                            ":3: update 2 does not follow update 2"}),
    [](const ::testing::TestParamInfo<std::pair<std::string, std::string>>& p) {
      return std::to_string(p.index);
    });

TEST(LearningCurveTest, MissingFileIsNamed) {
  LearningCurve c;
  std::string error;
  EXPECT_FALSE(ReadLearningCurve("/no/such/progress.csv", &c, &error));
  EXPECT_EQ(error.rfind("/no/such/progress.csv: cannot open", 0), 0u) << error;
}

TEST(LearningCurveTest, FindsTheProgressOfAPolicy) {
  std::string searched;
  EXPECT_EQ(FindProgressCsv(kPoliciesDir + "/rabbit.json", &searched), kRabbitProgress);
  EXPECT_EQ(FindProgressCsv(kPolicyPath, &searched), "");
  EXPECT_EQ(searched, kPoliciesDir + "/cassie_step_in_place_progress.csv");

  test::TempDir dir;
  // Named by the metadata, relative to the policy's folder.
  std::filesystem::create_directories(dir / "logs");
  test::WriteText(dir / "logs/p.csv", kHeader);
  test::WriteText(dir / "named.json", R"({"metadata": {"progress": "logs/p.csv"}})");
  EXPECT_EQ(FindProgressCsv(dir / "named.json", &searched), dir / "logs/p.csv");
  // Named but missing: the next rule applies, and the note says what was named.
  test::WriteText(dir / "gone.json", R"({"metadata": {"progress": "logs/gone.csv"}})");
  test::WriteText(dir / "gone_progress.csv", kHeader);
  EXPECT_EQ(FindProgressCsv(dir / "gone.json", &searched), dir / "gone_progress.csv");
  test::WriteText(dir / "lost.json", R"({"metadata": {"progress": "logs/lost.csv"}})");
  EXPECT_EQ(FindProgressCsv(dir / "lost.json", &searched), "");
  EXPECT_EQ(searched, (dir / "logs/lost.csv") + " (named by the policy's metadata), " + (dir / "lost_progress.csv"));
  // A training run folder: best.json next to progress.csv.
  std::filesystem::create_directories(dir / "run");
  test::WriteText(dir / "run/best.json", "{}");
  test::WriteText(dir / "run/progress.csv", kHeader);
  EXPECT_EQ(FindProgressCsv(dir / "run/best.json", &searched), dir / "run/progress.csv");
}

}  // namespace
}  // namespace cascade::eval
