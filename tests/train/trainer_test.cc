// Tests for the training config (TOML round trip, unknown keys, bad values, --set) and the
// Trainer: bitwise-identical results with 1 and 2 threads, bitwise-identical resume from
// a checkpoint (also after rows past the checkpoint were written), rejection of a damaged
// checkpoint, and the contents of the run folder. All on Rabbit with short episodes.
#include "cascade/train/trainer.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cascade/control/motion_policy.h"
#include "cascade/io/files.h"
#include "support/robots.h"
#include "support/test_support.h"

namespace cascade::train {
namespace {

namespace fs = std::filesystem;

bool BitEqual(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// A run small enough for unit tests: Rabbit falls within about 0.7 s, so a 2000-step
// (1 s) episode costs about 1500 steps; 8 candidates + 4 evaluations per update, with
// Table 3's step sizes and random evaluation commands (the tests were written for them).
TrainConfig SmallConfig() {
  TrainConfig c;
  c.robot = test::RobotDir("rabbit");
  c.es.sigma = 0.1;
  c.es.learning_rate = 0.01;
  c.eval_every = 1;
  c.eval_episodes = 4;
  c.eval_commands = "random";
  c.episode.vx_min = -0.3;
  c.episode.vx_max = 0.6;
  c.episode.vy_min = -0.2;
  c.episode.vy_max = 0.2;
  c.updates = 4;
  c.threads = 1;
  c.episode.steps = 2000;
  c.es.population = 8;
  c.pool.count = 2;
  return c;
}

std::unique_ptr<Trainer> CreateRun(const std::string& folder, const TrainConfig& config) {
  std::string error;
  std::unique_ptr<Trainer> t = Trainer::Create(folder, config, test::LoadAsset("rabbit"), "cascade train (test)", &error);
  EXPECT_NE(t, nullptr) << error;
  return t;
}

// progress.csv's data rows with the wall_seconds column (the only one that may differ
// between equal runs) removed.
std::vector<std::string> RowsWithoutWallTime(const std::string& folder) {
  std::istringstream in(test::ReadText(folder + "/" + kProgressFile));
  std::string line;
  std::getline(in, line);  // Header.
  const size_t wall = 4;   // Column index of wall_seconds.
  EXPECT_EQ(ProgressColumns()[wall], "wall_seconds");
  std::vector<std::string> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream s(line);
    for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
    EXPECT_EQ(fields.size(), ProgressColumns().size()) << line;
    if (fields.size() > wall) fields.erase(fields.begin() + wall);
    std::string joined;
    for (const std::string& f : fields) joined += f + ",";
    rows.push_back(joined);
  }
  return rows;
}

// --- Config ---------------------------------------------------------------------------

TEST(TrainConfigTest, DefaultsAreTable3WithTheMeasuredStepSizes) {
  const TrainConfig c;
  EXPECT_EQ(c.seed, 1u);
  EXPECT_EQ(c.updates, 1500);
  EXPECT_EQ(c.es.population, 24);
  EXPECT_EQ(c.es.sigma, 0.05);  // Table 3: 0.1.
  EXPECT_EQ(c.es.sigma_decay, 0.9999);
  EXPECT_EQ(c.es.sigma_min, 1e-4);
  EXPECT_EQ(c.es.learning_rate, 0.005);  // Table 3: 0.01.
  EXPECT_EQ(c.es.learning_rate_decay, 0.9999);
  EXPECT_EQ(c.es.learning_rate_min, 1e-4);
  EXPECT_TRUE(c.es.antithetic);
  EXPECT_TRUE(c.es.centered_rank);
  EXPECT_EQ(c.es.optimizer, es::EsOptimizer::kAdam);
  EXPECT_EQ(c.episode.steps, 0);  // The robot's default.
  EXPECT_EQ(c.episode.vx_min, -0.35);
  EXPECT_EQ(c.episode.vx_max, 0.65);
  EXPECT_EQ(c.episode.vy_min, -0.25);
  EXPECT_EQ(c.episode.vy_max, 0.25);
  EXPECT_TRUE(c.episode.randomize);
  EXPECT_EQ(c.episodes_per_candidate, 1);
  EXPECT_EQ(c.pool.count, 16);
  EXPECT_EQ(c.pool.seed, 1u);
  EXPECT_EQ(c.checkpoint_every, 10);
  EXPECT_EQ(c.eval_episodes, 8);
  EXPECT_EQ(c.eval_every, 2);
  EXPECT_EQ(c.eval_commands, "stratified");
  EXPECT_EQ(c.gait_search.updates, 0);
  EXPECT_TRUE(c.init_gait.empty());
}

TEST(TrainConfigTest, DefaultEpisodeStepsFollowTheRobot) {
  for (const auto& [robot, steps] : {std::pair<std::string, int>{"rabbit", 10000}, {"cassie", 10000}, {"digit", 15000}}) {
    robot::RobotDescription d;
    std::string error;
    ASSERT_TRUE(robot::ReadDescription(test::RobotDir(robot) + "/robot.toml", &d, &error)) << error;
    EXPECT_EQ(DefaultEpisodeSteps(d), steps) << robot;
  }
}

TEST(TrainConfigTest, RobotTrainDefaultsTakeTheRobotsCommandRanges) {
  robot::RobotDescription d;
  std::string error;
  ASSERT_TRUE(robot::ReadDescription(test::RobotDir("rabbit") + "/robot.toml", &d, &error)) << error;
  TrainConfig c = RobotTrainDefaults(d);
  EXPECT_EQ(c.episode.vx_min, 0.1);  // Rabbit's [commands]: forward only.
  EXPECT_EQ(c.episode.vx_max, 0.9);
  EXPECT_EQ(c.episode.vy_min, TrainConfig{}.episode.vy_min);  // Not given: the default.
  d.commands = {};
  c = RobotTrainDefaults(d);
  EXPECT_EQ(WriteConfig(c), WriteConfig(TrainConfig{}));  // Planar: no gait search.
  EXPECT_EQ(c.gait_search.updates, 0);
  d.planar = false;
  c = RobotTrainDefaults(d);
  EXPECT_EQ(c.gait_search.updates, kDefaultGaitSearchUpdates);
  EXPECT_EQ(c.gait_search.tries, kDefaultGaitSearchTries);
  EXPECT_EQ(c.gait_search.score, "alternate");
  d.planar = true;
  d.commands.vy = {-0.1, 0.3};
  c = RobotTrainDefaults(d);
  EXPECT_EQ(c.episode.vy_min, -0.1);
  EXPECT_EQ(c.episode.vy_max, 0.3);
  EXPECT_EQ(c.episode.vx_min, TrainConfig{}.episode.vx_min);
}

TEST(TrainConfigTest, RoundTripKeepsEveryValueExactly) {
  TrainConfig c;
  c.robot = "some \"quoted\" robot\\path";
  c.seed = 9007199254740993ULL;  // Not representable as a double: must stay an integer.
  c.updates = 1234;
  c.threads = 3;
  c.episodes_per_candidate = 2;
  c.checkpoint_every = 7;
  c.eval_every = 3;
  c.eval_episodes = 5;
  c.eval_commands = "stratified";
  c.es.population = 30;
  c.es.sigma = 1.0 / 3.0;
  c.es.sigma_min = 1e-300;
  c.es.learning_rate = 0.1 + 0.2;  // 0.30000000000000004.
  c.es.antithetic = false;
  c.es.centered_rank = false;
  c.es.optimizer = es::EsOptimizer::kSgd;
  c.es.momentum = 0.9;
  c.es.weight_decay = 5e-3;
  c.episode.steps = 4321;
  c.episode.vx_min = -1;
  c.episode.vy_max = 0.25;
  c.episode.randomize = false;
  c.pool.count = 3;
  c.pool.seed = 77;
  c.pool.settle_seconds = 1.5;
  c.gait_search.commands = "random";
  c.gait_search.min_phase = 0.7 + 0.05;  // 0.75 in a sum's rounding.
  c.robot_set = {{"gait.min_phase", 0.1 + 0.2}, {"reward.guard_hold", 0.5}};
  const std::string text = WriteConfig(c);
  TrainConfig parsed;
  std::string error;
  ASSERT_TRUE(ParseConfig(text, "written.toml", &parsed, &error)) << error << "\n" << text;
  EXPECT_EQ(parsed.robot, c.robot);
  EXPECT_EQ(parsed.seed, c.seed);
  EXPECT_EQ(parsed.es.sigma, c.es.sigma);
  EXPECT_EQ(parsed.es.sigma_min, c.es.sigma_min);
  EXPECT_EQ(parsed.es.learning_rate, c.es.learning_rate);
  EXPECT_EQ(parsed.es.optimizer, es::EsOptimizer::kSgd);
  EXPECT_FALSE(parsed.es.antithetic);
  EXPECT_EQ(parsed.episode.steps, 4321);
  EXPECT_EQ(parsed.pool.seed, 77u);
  EXPECT_EQ(parsed.eval_commands, "stratified");
  EXPECT_EQ(parsed.robot_set, c.robot_set);
  EXPECT_EQ(parsed.gait_search.commands, "random");
  EXPECT_EQ(parsed.gait_search.min_phase, c.gait_search.min_phase);
  EXPECT_NE(text.find("[robot_set]\ngait.min_phase = 0.30000000000000004\nreward.guard_hold = 0.5\n"),
            std::string::npos)
      << text;
  // Every key goes through the same visitor, so equal text means every field is equal.
  EXPECT_EQ(WriteConfig(parsed), text);
  // And the defaults survive too.
  TrainConfig defaults;
  ASSERT_TRUE(ParseConfig(WriteConfig(TrainConfig{}), "defaults.toml", &defaults, &error)) << error;
  EXPECT_EQ(WriteConfig(defaults), WriteConfig(TrainConfig{}));
}

TEST(TrainConfigTest, AbsentKeysKeepTheirDefaults) {
  TrainConfig c;
  std::string error;
  ASSERT_TRUE(ParseConfig("robot = \"rabbit\"\n[es]\nsigma = 0.05\n", "small.toml", &c, &error)) << error;
  EXPECT_EQ(c.robot, "rabbit");
  EXPECT_EQ(c.es.sigma, 0.05);
  EXPECT_EQ(c.es.population, 24);
  EXPECT_EQ(c.updates, 1500);
}

TEST(TrainConfigTest, RejectsUnknownKeysNamingFileAndKey) {
  TrainConfig c;
  std::string error;
  EXPECT_FALSE(ParseConfig("[es]\nsigmaa = 0.1\n", "run.toml", &c, &error));
  EXPECT_EQ(error, "run.toml: es.sigmaa: unknown key");
  EXPECT_FALSE(ParseConfig("[reward]\nweight = 1\n", "run.toml", &c, &error));
  EXPECT_EQ(error, "run.toml: reward.weight: unknown key");
  EXPECT_FALSE(ParseConfig("upates = 5\n", "run.toml", &c, &error));
  EXPECT_EQ(error, "run.toml: upates: unknown key");
}

TEST(TrainConfigTest, RejectsValuesOfTheWrongType) {
  TrainConfig c;
  std::string error;
  EXPECT_FALSE(ParseConfig("updates = \"many\"\n", "run.toml", &c, &error));
  EXPECT_EQ(error, "run.toml: updates: expected an integer");
  EXPECT_FALSE(ParseConfig("updates = 2.5\n", "run.toml", &c, &error));
  EXPECT_EQ(error, "run.toml: updates: expected an integer (got the floating-point number 2.5; write whole numbers "
                   "without a decimal point or exponent)");
  EXPECT_FALSE(ParseConfig("[episode]\nsteps = 1e12\n", "run.toml", &c, &error));
  EXPECT_EQ(error, "run.toml: episode.steps: expected an integer (got the floating-point number 1e+12; write whole "
                   "numbers without a decimal point or exponent)");
  EXPECT_FALSE(ParseConfig("updates = 30000000000\n", "run.toml", &c, &error));
  EXPECT_EQ(error, "run.toml: updates: expected an integer within +-2147483647 (got 30000000000)");
  EXPECT_FALSE(ParseConfig("seed = -1\n", "run.toml", &c, &error));
  EXPECT_EQ(error, "run.toml: seed: expected an integer >= 0 (got -1)");
  EXPECT_FALSE(ParseConfig("[es]\noptimizer = \"rmsprop\"\n", "run.toml", &c, &error));
  EXPECT_EQ(error, "run.toml: es.optimizer: expected \"adam\" or \"sgd\"");
  EXPECT_FALSE(ParseConfig("[episode]\nrandomize = 1\n", "run.toml", &c, &error));
  EXPECT_EQ(error, "run.toml: episode.randomize: expected true or false");
  EXPECT_FALSE(ParseConfig("es = 3\n", "run.toml", &c, &error));
  EXPECT_EQ(error, "run.toml: es: unknown key");
  EXPECT_FALSE(ParseConfig("[es\n", "run.toml", &c, &error));
  EXPECT_NE(error.find("run.toml:1:"), std::string::npos) << error;
  EXPECT_EQ(c.updates, 1500) << "a failed parse must leave the config unchanged";
}

TEST(TrainConfigTest, RejectsOutOfRangeValuesNamingFileKeyAndValue) {
  test::TempDir dir;
  std::string error;
  TrainConfig c;
  test::WriteText(dir / "odd.toml", "robot = \"rabbit\"\n[es]\npopulation = 7\n");
  EXPECT_FALSE(ReadConfigFile(dir / "odd.toml", &c, &error));
  EXPECT_EQ(error, dir / "odd.toml" + ": es.population must be even when antithetic sampling is on (got 7)");
  test::WriteText(dir / "sigma.toml", "robot = \"rabbit\"\n[es]\nsigma = -0.1\n");
  EXPECT_FALSE(ReadConfigFile(dir / "sigma.toml", &c, &error));
  EXPECT_EQ(error, dir / "sigma.toml" + ": es.sigma must be finite and > 0 (got -0.1)");
  test::WriteText(dir / "big.toml", "robot = \"rabbit\"\n[es]\nlearning_rate = 1e308\n");
  EXPECT_FALSE(ReadConfigFile(dir / "big.toml", &c, &error));
  EXPECT_EQ(error, dir / "big.toml" + ": es.learning_rate must be <= 10 (got 1e+308)");
  test::WriteText(dir / "fast.toml", "robot = \"rabbit\"\n[episode]\nvx_max = 1e308\n");
  EXPECT_FALSE(ReadConfigFile(dir / "fast.toml", &c, &error));
  EXPECT_EQ(error, dir / "fast.toml" + ": episode.vx_max must be within +-10 m/s (got 1e+308)");
  test::WriteText(dir / "range.toml", "robot = \"rabbit\"\n[episode]\nvx_min = 1.0\nvx_max = 0.5\n");
  EXPECT_FALSE(ReadConfigFile(dir / "range.toml", &c, &error));
  EXPECT_EQ(error, dir / "range.toml" + ": episode.vx_max must be finite and >= episode.vx_min (got 0.5)");
  test::WriteText(dir / "norobot.toml", "updates = 3\n");
  EXPECT_FALSE(ReadConfigFile(dir / "norobot.toml", &c, &error));
  EXPECT_NE(error.find("robot: no robot given"), std::string::npos) << error;
  EXPECT_FALSE(ReadConfigFile(dir / "missing.toml", &c, &error));
  EXPECT_NE(error.find("missing.toml"), std::string::npos) << error;
  TrainConfig bad = SmallConfig();
  bad.updates = 0;
  EXPECT_FALSE(ValidateConfig(bad, &error));
  EXPECT_EQ(error, "updates must be >= 1 (got 0)");
  bad = SmallConfig();
  bad.episodes_per_candidate = 0;
  EXPECT_FALSE(ValidateConfig(bad, &error));
  EXPECT_EQ(error, "episodes_per_candidate must be >= 1 (got 0)");
  bad = SmallConfig();
  bad.es.population = 100000000;  // Bounded before the ES allocates population x parameters.
  EXPECT_FALSE(ValidateConfig(bad, &error));
  EXPECT_EQ(error, "es.population must be <= 10000 (got 100000000)");
  bad = SmallConfig();
  bad.threads = 100000;
  EXPECT_FALSE(ValidateConfig(bad, &error));
  EXPECT_EQ(error, "threads must be <= 256 (got 100000)");
  bad = SmallConfig();
  bad.pool.count = 100000000;
  EXPECT_FALSE(ValidateConfig(bad, &error));
  EXPECT_EQ(error, "pool.count must be <= 10000 (got 100000000)");
  bad = SmallConfig();
  bad.gait_search.min_phase = -0.5;
  EXPECT_FALSE(ValidateConfig(bad, &error));
  EXPECT_EQ(error, "gait_search.min_phase must be finite and >= 0 (0: the robot's gait.min_phase) (got -0.5)");
  bad = SmallConfig();
  bad.eval_commands = "grid";
  EXPECT_FALSE(ValidateConfig(bad, &error));
  EXPECT_EQ(error, "eval_commands must be \"random\" or \"stratified\" (got \"grid\")");
  EXPECT_TRUE(ValidateConfig(SmallConfig(), &error)) << error;
}

TEST(TrainConfigTest, OverridesSetAnyKey) {
  TrainConfig c;
  std::string error;
  ASSERT_TRUE(ApplyOverrides({"es.sigma=0.05", "updates=500", "es.optimizer=sgd", "robot=cassie",
                              "episode.randomize=false", " episode.steps = 4000 ", "seed=42"},
                             &c, &error))
      << error;
  EXPECT_EQ(c.es.sigma, 0.05);
  EXPECT_EQ(c.updates, 500);
  EXPECT_EQ(c.es.optimizer, es::EsOptimizer::kSgd);
  EXPECT_EQ(c.robot, "cassie");
  EXPECT_FALSE(c.episode.randomize);
  EXPECT_EQ(c.episode.steps, 4000);
  EXPECT_EQ(c.seed, 42u);
}

// robot_set takes robot.toml's dotted keys from the file and from --set, the two adding up;
// the run folder's config writes nothing for it when it is empty.
TEST(TrainConfigTest, RobotSetTakesDottedKeysFromTheFileAndTheCommandLine) {
  TrainConfig c;
  std::string error;
  ASSERT_TRUE(
      ParseConfig("[robot_set]\ngait.min_phase = 0.3\n\n[robot_set.reward]\nguard_hold = 1\n", "c.toml", &c, &error))
      << error;
  ASSERT_TRUE(ApplyOverride("robot_set.regulator.kp_torso_roll=2000", &c, &error)) << error;
  const std::map<std::string, double> expected{
      {"gait.min_phase", 0.3}, {"reward.guard_hold", 1.0}, {"regulator.kp_torso_roll", 2000.0}};
  EXPECT_EQ(c.robot_set, expected);
  EXPECT_FALSE(ApplyOverride("robot_set.gait.min_phase=fast", &c, &error));
  EXPECT_EQ(error, "--set robot_set.gait.min_phase=fast: robot_set.gait.min_phase: expected a number");
  EXPECT_EQ(WriteConfig(TrainConfig{}).find("robot_set"), std::string::npos);
}

// A policy's recorded config is read for its [robot_set] alone: keys another version had,
// of any type, do not stop it.
TEST(TrainConfigTest, ParseRobotSetReadsOnlyTheTable) {
  std::map<std::string, double> set{{"stale", 1.0}};
  std::string error;
  ASSERT_TRUE(
      ParseRobotSet("seed = \"one\"\ngait_search = 3\n[robot_set]\ngait.min_phase = 0.65\n\n"
                    "[robot_set.termination]\nfeet_min = 0.1\n",
                    "p.json: metadata.config", &set, &error))
      << error;
  EXPECT_EQ(set, (std::map<std::string, double>{{"gait.min_phase", 0.65}, {"termination.feet_min", 0.1}}));
  ASSERT_TRUE(ParseRobotSet("seed = 1\n", "p.json: metadata.config", &set, &error)) << error;
  EXPECT_TRUE(set.empty());
  EXPECT_FALSE(ParseRobotSet("[robot_set]\ngait.min_phase = \"late\"\n", "p.json: metadata.config", &set, &error));
  EXPECT_EQ(error, "p.json: metadata.config: robot_set.gait.min_phase: expected a number");
  EXPECT_FALSE(ParseRobotSet("= 1\n", "p.json: metadata.config", &set, &error));
  EXPECT_EQ(error.rfind("p.json: metadata.config:1: ", 0), 0u) << error;
}

// gait_search.min_phase without a search to use it is said, with the reason, before a run
// starts (and the same on the config ResolveStart leaves).
TEST(TrainConfigTest, SaysWhenTheSearchGuardHasNoSearch) {
  TrainConfig c;
  c.gait_search.updates = 40;
  EXPECT_EQ(UnusedSearchGuardWarning(c), "") << "no guard of its own";
  c.gait_search.min_phase = 0.8;
  EXPECT_EQ(UnusedSearchGuardWarning(c), "") << "a search uses it";
  c.init_policy = "p.json";
  const std::string expected =
      "gait_search.min_phase = 0.8 has no effect: the run has no gait search (it starts from init_policy)";
  EXPECT_EQ(UnusedSearchGuardWarning(c), expected);
  EXPECT_TRUE(ResolveStart(&c));
  EXPECT_EQ(UnusedSearchGuardWarning(c), expected);
  c.init_policy = "";
  c.init_gait = "g.json";
  EXPECT_EQ(UnusedSearchGuardWarning(c),
            "gait_search.min_phase = 0.8 has no effect: the run has no gait search (it starts from init_gait)");
  c.init_gait = "";
  EXPECT_EQ(UnusedSearchGuardWarning(c),
            "gait_search.min_phase = 0.8 has no effect: the run has no gait search (gait_search.updates is 0)");
}

TEST(TrainConfigTest, RejectsBadOverridesWithOneLine) {
  TrainConfig c;
  std::string error;
  EXPECT_FALSE(ApplyOverride("es.sigmaa=0.05", &c, &error));
  EXPECT_EQ(error, "--set es.sigmaa=0.05: es.sigmaa: unknown key");
  EXPECT_FALSE(ApplyOverride("updates=abc", &c, &error));
  EXPECT_EQ(error, "--set updates=abc: updates: expected an integer");
  EXPECT_FALSE(ApplyOverride("es.optimizer=rmsprop", &c, &error));
  EXPECT_EQ(error, "--set es.optimizer=rmsprop: es.optimizer: expected \"adam\" or \"sgd\"");
  EXPECT_FALSE(ApplyOverride("es.sigma", &c, &error));
  EXPECT_EQ(error, "--set es.sigma: expected key=value, e.g. --set es.sigma=0.05");
  EXPECT_FALSE(ApplyOverride("=3", &c, &error));
  EXPECT_NE(error.find("expected key=value"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_EQ(c.es.sigma, TrainConfig().es.sigma) << "a rejected override must leave the config unchanged";
  // Values in range are checked by ValidateConfig after all overrides.
  ASSERT_TRUE(ApplyOverride("es.population=5", &c, &error)) << error;
  c.robot = "rabbit";
  EXPECT_FALSE(ValidateConfig(c, &error));
  EXPECT_EQ(error, "es.population must be even when antithetic sampling is on (got 5)");
}

// --- Stratified evaluation commands ----------------------------------------------------

// Each axis visits every one of the n bin centres exactly once, and the pairing is not the
// diagonal (so backward walking is not only ever tried straight ahead).
TEST(StratifiedCommandTest, EveryBinOfBothAxesOnce) {
  EpisodeConfig e;
  e.vx_min = -0.35;
  e.vx_max = 0.65;
  e.vy_min = -0.25;
  e.vy_max = 0.25;
  for (int n : {1, 2, 3, 4, 6, 8, 10}) {
    std::set<int> x_bins, y_bins;
    int diagonal = 0;
    for (int k = 0; k < n; ++k) {
      const CommandOverride c = StratifiedCommand(e, k, n);
      const double bx = (c.vx - e.vx_min) / (e.vx_max - e.vx_min) * n - 0.5;
      const double by = (c.vy - e.vy_min) / (e.vy_max - e.vy_min) * n - 0.5;
      EXPECT_NEAR(bx, std::round(bx), 1e-9) << "n " << n << " k " << k;
      EXPECT_NEAR(by, std::round(by), 1e-9) << "n " << n << " k " << k;
      x_bins.insert(static_cast<int>(std::lround(bx)));
      y_bins.insert(static_cast<int>(std::lround(by)));
      if (std::lround(bx) == std::lround(by)) ++diagonal;
    }
    EXPECT_EQ(static_cast<int>(x_bins.size()), n) << "n " << n;
    EXPECT_EQ(static_cast<int>(y_bins.size()), n) << "n " << n;
    if (n >= 4) {
      EXPECT_LT(diagonal, n) << "n " << n;
    }
  }
  const CommandOverride first = StratifiedCommand(e, 0, 8);
  EXPECT_DOUBLE_EQ(first.vx, -0.35 + 1.0 / 16);
  EXPECT_DOUBLE_EQ(first.vy, -0.25 + 0.5 / 16);
  const CommandOverride only = StratifiedCommand(e, 0, 1);
  EXPECT_DOUBLE_EQ(only.vx, 0.15);
  EXPECT_DOUBLE_EQ(only.vy, 0.0);
}

// The evaluation episodes follow the stratified commands (and so score differently from
// random ones), training episodes are unchanged, and 1 and 2 threads still agree.
TEST(StratifiedCommandTest, EvaluationUsesThemAndStaysDeterministic) {
  test::TempDir dir;
  TrainConfig config = SmallConfig();
  config.updates = 2;
  config.episode.vx_min = 0.1;
  config.episode.vx_max = 0.9;
  std::unique_ptr<Trainer> random = CreateRun(dir / "random", config);
  config.eval_commands = "stratified";
  std::unique_ptr<Trainer> one = CreateRun(dir / "one", config);
  config.threads = 2;
  std::unique_ptr<Trainer> two = CreateRun(dir / "two", config);
  ASSERT_TRUE(random && one && two);
  std::string error;
  for (Trainer* t : {random.get(), one.get(), two.get()}) ASSERT_TRUE(t->RunUpdates(2, nullptr, nullptr, &error)) << error;
  EXPECT_TRUE(BitEqual(random->theta(), one->theta())) << "training episodes must not change";
  EXPECT_NE(random->best_eval_return(), one->best_eval_return());
  EXPECT_EQ(one->best_eval_return(), two->best_eval_return());
  EXPECT_EQ(RowsWithoutWallTime(dir / "one"), RowsWithoutWallTime(dir / "two"));
}

// --- Episode seeds ---------------------------------------------------------------------

TEST(EpisodeSeedTest, AntitheticPairsShareEpisodesAndOthersDiffer) {
  es::EsOptions o;
  EXPECT_EQ(CandidatePair(o, 0), CandidatePair(o, 1));
  EXPECT_EQ(CandidatePair(o, 6), CandidatePair(o, 7));
  EXPECT_NE(CandidatePair(o, 1), CandidatePair(o, 2));
  o.antithetic = false;
  EXPECT_NE(CandidatePair(o, 0), CandidatePair(o, 1));
  std::set<uint64_t> seeds;
  for (uint64_t update = 0; update < 20; ++update) {
    for (int pair = 0; pair < 12; ++pair) {
      for (int episode = 0; episode < 3; ++episode) seeds.insert(EpisodeSeed(1, update, pair, episode));
    }
  }
  for (int k = 0; k < 4; ++k) seeds.insert(EvaluationSeed(1, k));
  EXPECT_EQ(seeds.size(), 20u * 12u * 3u + 4u) << "every episode draws its own seed";
  EXPECT_EQ(EpisodeSeed(5, 3, 2, 1), EpisodeSeed(5, 3, 2, 1));
  EXPECT_NE(EpisodeSeed(5, 3, 2, 1), EpisodeSeed(6, 3, 2, 1));
  EXPECT_NE(EvaluationSeed(5, 0), EvaluationSeed(6, 0));
}

// --- Trainer ---------------------------------------------------------------------------

TEST(TrainerTest, OneAndTwoThreadsGiveIdenticalResults) {
  test::TempDir dir;
  TrainConfig config = SmallConfig();
  config.updates = 3;
  config.threads = 1;
  std::unique_ptr<Trainer> one = CreateRun(dir / "one", config);
  config.threads = 2;
  std::unique_ptr<Trainer> two = CreateRun(dir / "two", config);
  ASSERT_TRUE(one && two);
  EXPECT_EQ(one->threads(), 1);
  EXPECT_EQ(two->threads(), 2);
  two->SetTiming(true);  // Timing the episodes (cascade bench --training) changes no result either.
  std::string error;
  ASSERT_TRUE(one->RunUpdates(3, nullptr, nullptr, &error)) << error;
  ASSERT_TRUE(two->RunUpdates(3, nullptr, nullptr, &error)) << error;
  EXPECT_TRUE(BitEqual(one->theta(), two->theta()));
  EXPECT_FALSE(BitEqual(one->theta(), control::GetParameters(control::MakePolicy(one->description()))))
      << "theta must have moved";
  const std::vector<std::string> rows = RowsWithoutWallTime(dir / "one");
  EXPECT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows, RowsWithoutWallTime(dir / "two"));
  EXPECT_EQ(one->sim_steps(), two->sim_steps());
  EXPECT_EQ(one->best_eval_return(), two->best_eval_return());
  EXPECT_TRUE(BitEqual(one->best_theta(), two->best_theta()));
  EXPECT_EQ(one->timing().episode_seconds, 0.0);
  EXPECT_GT(two->timing().physics_seconds, 0.0);
  EXPECT_LT(two->timing().physics_seconds, two->timing().episode_seconds);
  EXPECT_LT(two->timing().episode_seconds, 2 * two->wall_seconds() + 1e-9);
}

// Within one RunUpdates call an update's evaluation runs in the next update's batch; a call
// of one update evaluates alone before it returns. Both give the same rows, in order, and
// best.json names the update whose theta scored best.
TEST(TrainerTest, EvaluationInTheNextBatchScoresTheSameTheta) {
  test::TempDir dir;
  TrainConfig config = SmallConfig();
  config.updates = 4;
  config.threads = 2;
  config.checkpoint_every = 100;
  std::unique_ptr<Trainer> folded = CreateRun(dir / "folded", config);
  std::unique_ptr<Trainer> alone = CreateRun(dir / "alone", config);
  ASSERT_TRUE(folded && alone);
  std::vector<uint64_t> reported;
  std::string error;
  ASSERT_TRUE(folded->RunUpdates(4, [&](const UpdateRow& r) { reported.push_back(r.update); }, nullptr, &error))
      << error;
  for (int k = 0; k < 4; ++k) ASSERT_TRUE(alone->RunUpdates(1, nullptr, nullptr, &error)) << error;
  EXPECT_EQ(reported, (std::vector<uint64_t>{1, 2, 3, 4}));
  const std::vector<std::string> rows = RowsWithoutWallTime(dir / "folded");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows, RowsWithoutWallTime(dir / "alone"));
  EXPECT_TRUE(BitEqual(folded->best_theta(), alone->best_theta()));
  EXPECT_EQ(folded->best_eval_update(), alone->best_eval_update());
  const nlohmann::json best = nlohmann::json::parse(test::ReadText(dir / "folded" + "/" + kBestPolicyFile));
  EXPECT_EQ(best["metadata"]["update"].get<uint64_t>(), folded->best_eval_update());
  EXPECT_EQ(best["metadata"]["eval_return"].get<double>(), folded->best_eval_return());
}

TEST(TrainerTest, ThreadsNeverExceedTheEpisodesOfAnUpdate) {
  test::TempDir dir;
  TrainConfig config = SmallConfig();  // 8 candidates x 1 episode, 4 evaluation episodes.
  config.threads = 200;
  std::unique_ptr<Trainer> t = CreateRun(dir / "run", config);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->threads(), 8);
}

TEST(TrainerTest, InitPolicyStartsFromAllOfItsWeightsAndIsKept) {
  test::TempDir dir;
  const std::string shipped = std::string(CASCADE_TEST_POLICIES_DIR) + "/rabbit.json";
  TrainConfig config = SmallConfig();
  config.init_policy = shipped;
  std::unique_ptr<Trainer> t = CreateRun(dir / "run", config);
  ASSERT_TRUE(t);
  policy::Policy p;
  std::string error;
  ASSERT_TRUE(policy::LoadPolicyFile(shipped, &p, &error)) << error;
  EXPECT_TRUE(BitEqual(t->theta(), control::GetParameters(p)));
  EXPECT_EQ(test::ReadText(dir / "run/" + kInitPolicyFile), test::ReadText(shipped));
  // A random start differs from it: the test would see a start that ignored the file.
  std::unique_ptr<Trainer> random = CreateRun(dir / "random", SmallConfig());
  ASSERT_TRUE(random);
  EXPECT_FALSE(BitEqual(random->theta(), t->theta()));
  // The run resumes from its own copy of the file.
  t.reset();
  ResumeOptions options;
  std::unique_ptr<Trainer> resumed = Trainer::Resume(dir / "run", options, &error);
  ASSERT_NE(resumed, nullptr) << error;
  EXPECT_TRUE(BitEqual(resumed->theta(), control::GetParameters(p)));
}

TEST(TrainerTest, InitPolicyForAnotherRobotOrWithInitGaitIsRefused) {
  test::TempDir dir;
  TrainConfig config = SmallConfig();
  config.init_policy = std::string(CASCADE_TEST_POLICIES_DIR) + "/cassie.json";
  std::string error;
  EXPECT_EQ(Trainer::Create(dir / "run", config, test::LoadAsset("rabbit"), "test", &error), nullptr);
  EXPECT_NE(error.find("init_policy: "), std::string::npos) << error;
  EXPECT_NE(error.find("cassie"), std::string::npos) << error;
  config.init_policy = std::string(CASCADE_TEST_POLICIES_DIR) + "/rabbit.json";
  config.init_gait = config.init_policy;
  EXPECT_FALSE(ValidateConfig(config, &error));
  EXPECT_NE(error.find("init_policy and init_gait"), std::string::npos) << error;
}

TEST(TrainerTest, ProgressRowsCountUpdatesAndEpisodes) {
  test::TempDir dir;
  std::unique_ptr<Trainer> t = CreateRun(dir / "run", SmallConfig());
  ASSERT_TRUE(t);
  std::vector<UpdateRow> rows;
  std::string error;
  ASSERT_TRUE(t->RunUpdates(2, [&](const UpdateRow& r) { rows.push_back(r); }, nullptr, &error)) << error;
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].update, 1u);
  EXPECT_EQ(rows[1].update, 2u);
  EXPECT_EQ(rows[1].episodes, 16);
  EXPECT_GT(rows[1].sim_steps, rows[0].sim_steps);
  EXPECT_LE(rows[0].sim_steps, 8 * 2000);
  EXPECT_LE(rows[0].return_min, rows[0].return_mean);
  EXPECT_LE(rows[0].return_mean, rows[0].return_max);
  EXPECT_EQ(rows[0].sigma, 0.1);
  EXPECT_EQ(rows[1].sigma, 0.1 * 0.9999);
  EXPECT_TRUE(std::isfinite(rows[1].eval_return));
  double terms = 0;
  for (double x : rows[0].terms) terms += x;
  EXPECT_NEAR(terms, rows[0].return_mean, 1e-9 * std::abs(rows[0].return_mean))
      << "the mean return is the sum of the mean weighted terms (one episode per candidate)";
  EXPECT_EQ(t->best_eval_return(), std::max(rows[0].eval_return, rows[1].eval_return));
  EXPECT_EQ(t->remaining_updates(), 2);
}

// The reference for the resume tests: 4 uninterrupted updates, computed once.
struct Reference {
  std::vector<double> theta;
  std::vector<std::string> rows;
  double best_eval_return = 0;
  std::vector<double> best_theta;
};

const Reference& Uninterrupted() {
  static test::TempDir dir;
  static Reference ref;
  if (ref.theta.empty()) {
    TrainConfig config = SmallConfig();
    config.checkpoint_every = 2;
    std::unique_ptr<Trainer> t = CreateRun(dir / "run", config);
    std::string error;
    EXPECT_TRUE(t && t->RunUpdates(4, nullptr, nullptr, &error)) << error;
    if (t) {
      ref.theta = t->theta();
      ref.best_eval_return = t->best_eval_return();
      ref.best_theta = t->best_theta();
    }
    ref.rows = RowsWithoutWallTime(dir / "run");
  }
  return ref;
}

void ExpectSameAsUninterrupted(const Trainer& t, const std::string& folder) {
  const Reference& ref = Uninterrupted();
  EXPECT_EQ(t.updates_done(), 4u);
  EXPECT_TRUE(BitEqual(t.theta(), ref.theta)) << "theta differs from the uninterrupted run";
  EXPECT_EQ(RowsWithoutWallTime(folder), ref.rows);
  EXPECT_EQ(t.best_eval_return(), ref.best_eval_return);
  EXPECT_TRUE(BitEqual(t.best_theta(), ref.best_theta));
}

TEST(TrainerResumeTest, AStartKilledWhileBuildingThePoolResumesBitIdentically) {
  test::TempDir dir;
  const std::string folder = dir / "run";
  {
    TrainConfig config = SmallConfig();
    config.checkpoint_every = 2;
    ASSERT_TRUE(CreateRun(folder, config));
  }
  // What kill -9 during the pool leaves: config and robot copies, a header-only
  // progress.csv, no pool and no checkpoint; and a half-written temporary.
  std::filesystem::remove(folder + "/" + kPoolFile);
  std::filesystem::remove(folder + "/" + kCheckpointFile);
  test::WriteText(folder + "/pool.json.tmp.99999", "{\"half");
  std::string error;
  std::unique_ptr<Trainer> t = Trainer::Resume(folder, {}, &error);
  ASSERT_NE(t, nullptr) << error;
  EXPECT_EQ(t->updates_done(), 0u);
  EXPECT_FALSE(std::filesystem::exists(folder + "/pool.json.tmp.99999")) << "stale temporaries are removed";
  ASSERT_TRUE(t->RunUpdates(4, nullptr, nullptr, &error)) << error;
  ExpectSameAsUninterrupted(*t, folder);
  // Without even the robot copies there is nothing to finish: a clear message.
  t.reset();
  std::string header = test::ReadText(folder + "/" + kProgressFile);
  header.resize(header.find('\n') + 1);  // As before the first update.
  test::WriteText(folder + "/" + kProgressFile, header);
  std::filesystem::remove(folder + "/" + kCheckpointFile);
  std::filesystem::remove(folder + "/" + kRobotFile);
  EXPECT_FALSE(Trainer::Resume(folder, {}, &error));
  EXPECT_NE(error.find("stopped before its start was written (no robot.toml)"), std::string::npos) << error;
}

TEST(TrainerResumeTest, StopAndResumeIsBitIdentical) {
  test::TempDir dir;
  const std::string folder = dir / "run";
  TrainConfig config = SmallConfig();
  config.checkpoint_every = 2;
  {
    std::unique_ptr<Trainer> t = CreateRun(folder, config);
    ASSERT_TRUE(t);
    std::atomic<bool> stop{false};
    std::string error;
    // The stop flag is raised during update 2, as Ctrl-C would: the update completes.
    ASSERT_TRUE(t->RunUpdates(4, [&](const UpdateRow& r) { stop = r.update == 2; }, &stop, &error)) << error;
    EXPECT_EQ(t->updates_done(), 2u);
  }
  std::string error;
  ResumeOptions options;
  options.threads = 2;  // A different thread count must not matter either.
  std::unique_ptr<Trainer> resumed = Trainer::Resume(folder, options, &error);
  ASSERT_NE(resumed, nullptr) << error;
  EXPECT_EQ(resumed->updates_done(), 2u);
  EXPECT_EQ(resumed->threads(), 2);
  EXPECT_EQ(resumed->remaining_updates(), 2);
  ASSERT_TRUE(resumed->RunUpdates(resumed->remaining_updates(), nullptr, nullptr, &error)) << error;
  ExpectSameAsUninterrupted(*resumed, folder);
  // The cumulative wall time continues across the resume.
  EXPECT_GT(resumed->wall_seconds(), 0);
}

TEST(TrainerResumeTest, RowsAfterTheCheckpointAreRecomputed) {
  test::TempDir dir;
  const std::string folder = dir / "run";
  TrainConfig config = SmallConfig();
  config.checkpoint_every = 2;
  std::string error;
  {
    std::unique_ptr<Trainer> t = CreateRun(folder, config);
    ASSERT_TRUE(t);
    ASSERT_TRUE(t->RunUpdates(2, nullptr, nullptr, &error)) << error;
    fs::copy_file(folder + "/" + kCheckpointFile, dir / "checkpoint2.json");
    ASSERT_TRUE(t->RunUpdates(1, nullptr, nullptr, &error)) << error;
  }
  // As if the process died after writing row 3 but before checkpointing it.
  fs::copy_file(dir / "checkpoint2.json", folder + "/" + kCheckpointFile, fs::copy_options::overwrite_existing);
  EXPECT_EQ(RowsWithoutWallTime(folder).size(), 3u);
  std::unique_ptr<Trainer> resumed = Trainer::Resume(folder, {}, &error);
  ASSERT_NE(resumed, nullptr) << error;
  EXPECT_EQ(RowsWithoutWallTime(folder).size(), 2u) << "rows after the checkpoint are dropped";
  EXPECT_EQ(resumed->dropped_rows(), 1u) << "and said so";
  ASSERT_TRUE(resumed->RunUpdates(2, nullptr, nullptr, &error)) << error;
  ExpectSameAsUninterrupted(*resumed, folder);
}

TEST(TrainerResumeTest, ResumeCanExtendTheRun) {
  test::TempDir dir;
  const std::string folder = dir / "run";
  TrainConfig config = SmallConfig();
  config.updates = 2;
  std::string error;
  {
    std::unique_ptr<Trainer> t = CreateRun(folder, config);
    ASSERT_TRUE(t && t->RunUpdates(t->remaining_updates(), nullptr, nullptr, &error)) << error;
  }
  ResumeOptions options;
  options.updates = 1;
  EXPECT_EQ(Trainer::Resume(folder, options, &error), nullptr);
  EXPECT_EQ(error, "updates 1 is fewer than the 2 updates the run has done");
  options.updates = 4;
  std::unique_ptr<Trainer> t = Trainer::Resume(folder, options, &error);
  ASSERT_NE(t, nullptr) << error;
  EXPECT_EQ(t->remaining_updates(), 2);
  TrainConfig written;
  ASSERT_TRUE(ReadConfigFile(folder + "/" + kConfigFile, &written, &error)) << error;
  EXPECT_EQ(written.updates, 4);
}

class DamagedCheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = dir_ / "run";
    TrainConfig config = SmallConfig();
    std::unique_ptr<Trainer> t = CreateRun(folder_, config);
    ASSERT_TRUE(t);
    std::string error;
    ASSERT_TRUE(t->RunUpdates(1, nullptr, nullptr, &error)) << error;
    checkpoint_ = folder_ + "/" + kCheckpointFile;
    text_ = test::ReadText(checkpoint_);
  }
  // Resumes and returns the error (empty if it resumed).
  std::string ResumeError() {
    std::string error;
    std::unique_ptr<Trainer> t = Trainer::Resume(folder_, {}, &error);
    EXPECT_EQ(error.find('\n'), std::string::npos) << "errors are one line: " << error;
    return t ? "" : error;
  }
  test::TempDir dir_;
  std::string folder_;
  std::string checkpoint_;
  std::string text_;
};

TEST_F(DamagedCheckpointTest, TruncatedFileIsRejectedNamingIt) {
  test::WriteText(checkpoint_, text_.substr(0, text_.size() / 2));
  const std::string error = ResumeError();
  EXPECT_NE(error.find(checkpoint_), std::string::npos) << error;
  EXPECT_NE(error.find("truncated or corrupt"), std::string::npos) << error;
}

TEST_F(DamagedCheckpointTest, EmptyOrMissingFileIsRejected) {
  test::WriteText(checkpoint_, "");
  EXPECT_NE(ResumeError().find(checkpoint_), std::string::npos);
  fs::remove(checkpoint_);
  EXPECT_NE(ResumeError().find(checkpoint_), std::string::npos);
}

TEST_F(DamagedCheckpointTest, WrongVersionOrSizeIsRejected) {
  nlohmann::json j = nlohmann::json::parse(text_);
  j["version"] = kCheckpointVersion + 1;
  j.erase("checksum");  // As a checkpoint from before checksums: the content checks still apply.
  test::WriteText(checkpoint_, j.dump());
  std::string error = ResumeError();
  EXPECT_NE(error.find(checkpoint_), std::string::npos) << error;
  EXPECT_NE(error.find("version"), std::string::npos) << error;
  j = nlohmann::json::parse(text_);
  j["es"]["theta"].erase(0);
  j.erase("checksum");
  test::WriteText(checkpoint_, j.dump());
  error = ResumeError();
  EXPECT_NE(error.find(checkpoint_), std::string::npos) << error;
  EXPECT_NE(error.find("theta"), std::string::npos) << error;
  j = nlohmann::json::parse(text_);
  j.erase("sim_steps");
  j.erase("checksum");
  test::WriteText(checkpoint_, j.dump());
  error = ResumeError();
  EXPECT_NE(error.find(checkpoint_), std::string::npos) << error;
  EXPECT_NE(error.find("sim_steps"), std::string::npos) << error;
}

TEST_F(DamagedCheckpointTest, AHandEditIsDetectedAndCanBeAccepted) {
  nlohmann::json j = nlohmann::json::parse(text_);
  j["episodes"] = j["episodes"].get<long>() + 1;  // Still valid JSON, still plausible.
  test::WriteText(checkpoint_, j.dump());
  const std::string error = ResumeError();
  EXPECT_NE(error.find(checkpoint_ + ": its checksum does not match its content"), std::string::npos) << error;
  EXPECT_NE(error.find("--accept-edited"), std::string::npos) << error;
  ResumeOptions accept;
  accept.accept_edited = true;
  std::string ignored;
  EXPECT_TRUE(Trainer::Resume(folder_, accept, &ignored)) << ignored;
}

TEST_F(DamagedCheckpointTest, AConfigOtherThanTheCheckpointsIsDetected) {
  const std::string path = folder_ + "/" + kConfigFile;
  const std::string good = test::ReadText(path);
  // A changed number, and the file's first half (valid TOML: the rest would be defaults).
  const size_t at = good.find("sigma = 0.1");
  ASSERT_NE(at, std::string::npos) << good;
  std::string edited = good;
  edited.replace(at, 11, "sigma = 0.2");
  test::WriteText(path, edited);
  std::string error = ResumeError();
  EXPECT_NE(error.find(path + ": has `es.sigma = 0.2` where checkpoint.json recorded `es.sigma = 0.1`"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("--accept-edited"), std::string::npos) << error;
  ResumeOptions accept;
  accept.accept_edited = true;
  std::string ignored;
  EXPECT_TRUE(Trainer::Resume(folder_, accept, &ignored)) << ignored;
  test::WriteText(path, good.substr(0, good.find("[pool]")));
  error = ResumeError();
  EXPECT_NE(error.find(path + ": has `pool."), std::string::npos) << error;
  // What a resume may change is not a difference.
  std::string every = good;
  const size_t e = every.find("checkpoint_every = 10");
  ASSERT_NE(e, std::string::npos) << every;
  every.replace(e, 21, "checkpoint_every = 5");
  test::WriteText(path, every);
  EXPECT_EQ(ResumeError(), "");
  test::WriteText(path, good);
  ResumeOptions more;
  more.updates = 40;
  more.threads = 2;
  EXPECT_TRUE(Trainer::Resume(folder_, more, &ignored)) << ignored;
}

TEST_F(DamagedCheckpointTest, ProgressRowsFromElsewhereAreDetected) {
  const std::string path = folder_ + "/" + kProgressFile;
  std::string rows = test::ReadText(path);
  const size_t digit = rows.find_first_of("123456789", rows.find('\n') + 3);  // Inside row 1, after "1,".
  rows[digit] = rows[digit] == '9' ? '8' : static_cast<char>(rows[digit] + 1);
  test::WriteText(path, rows);
  const std::string error = ResumeError();
  EXPECT_NE(error.find(path + ": its first 1 rows are not the ones checkpoint.json recorded"), std::string::npos)
      << error;
}

TEST_F(DamagedCheckpointTest, MissingProgressRowsAreRejected) {
  test::WriteText(folder_ + "/" + kProgressFile, test::ReadText(folder_ + "/" + kProgressFile).substr(0, 30));
  const std::string error = ResumeError();
  EXPECT_NE(error.find(kProgressFile), std::string::npos) << error;
}

TEST(TrainerFolderTest, HoldsEveryFileAndThePoliciesLoad) {
  test::TempDir dir;
  const std::string folder = dir / "run";
  std::unique_ptr<Trainer> t = CreateRun(folder, SmallConfig());
  ASSERT_TRUE(t);
  std::string error;
  ASSERT_TRUE(t->RunUpdates(2, nullptr, nullptr, &error)) << error;
  for (const char* file : {kConfigFile, kRobotFile, kRobotModelFile, kPoolFile, kProgressFile, kCheckpointFile,
                           kBestPolicyFile, kLatestPolicyFile, kPlotScriptFile, kLogFile}) {
    EXPECT_TRUE(fs::exists(folder + "/" + file)) << file;
  }
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::exists(folder + "/" + kPlotFile));
    EXPECT_FALSE(fs::exists(folder + "/" + kPlotFile + ".part"));
  }
  robot::RobotAsset asset = test::LoadAsset("rabbit");
  policy::Policy best;
  ASSERT_TRUE(control::LoadPolicyForRobot(folder + "/" + kBestPolicyFile, asset.description, &best, &error)) << error;
  EXPECT_EQ(best.ParameterCount(), t->parameter_count());
  policy::Policy latest;
  ASSERT_TRUE(control::LoadPolicyForRobot(folder + "/" + kLatestPolicyFile, asset.description, &latest, &error))
      << error;
  EXPECT_TRUE(BitEqual(control::GetParameters(latest), t->theta()));
  EXPECT_TRUE(BitEqual(control::GetParameters(best), t->best_theta()));
  const nlohmann::json meta = nlohmann::json::parse(test::ReadText(folder + "/" + kBestPolicyFile))["metadata"];
  EXPECT_EQ(meta["robot"], "rabbit");
  EXPECT_EQ(meta["command"], "cascade train (test)");
  EXPECT_EQ(meta["seed"], 1);
  EXPECT_EQ(meta["update"], t->best_eval_update());
  EXPECT_EQ(meta["eval_return"].get<double>(), t->best_eval_return());
  EXPECT_EQ(meta["config"], test::ReadText(folder + "/" + kConfigFile));
  // config.toml is the resolved config; robot.toml reads back as the robot.
  TrainConfig written;
  ASSERT_TRUE(ReadConfigFile(folder + "/" + kConfigFile, &written, &error)) << error;
  EXPECT_EQ(WriteConfig(written), WriteConfig(t->config()));
  robot::RobotDescription d;
  ASSERT_TRUE(robot::ReadDescription(folder + "/" + kRobotFile, &d, &error)) << error;
  EXPECT_EQ(d.name, "rabbit");
  rollout::StatePool pool;
  ASSERT_TRUE(rollout::LoadPool(folder + "/" + kPoolFile, &pool, &error)) << error;
  EXPECT_EQ(pool.states.size(), 2u);
  std::istringstream progress(test::ReadText(folder + "/" + kProgressFile));
  std::string header;
  std::getline(progress, header);
  std::string expected;
  for (const std::string& c : ProgressColumns()) expected += (expected.empty() ? "" : ",") + c;
  EXPECT_EQ(header, expected);
  EXPECT_EQ(ProgressColumns().size(), 22u);
  EXPECT_EQ(ProgressColumns().back(), "stage");
}

TEST(TrainerFolderTest, ASecondTrainerOnTheFolderIsRefusedNamingTheHolder) {
  test::TempDir dir;
  std::unique_ptr<Trainer> first = CreateRun(dir / "run", SmallConfig());
  ASSERT_TRUE(first);
  std::string error;
  EXPECT_FALSE(Trainer::Resume(dir / "run", {}, &error));
  EXPECT_NE(error.find("run: in use by another cascade train (pid " + std::to_string(::getpid()) + ")"),
            std::string::npos)
      << error;
  error.clear();
  EXPECT_FALSE(Trainer::Create(dir / "run", SmallConfig(), test::LoadAsset("rabbit"), "second", &error));
  EXPECT_FALSE(error.empty());
  first.reset();  // The lock goes with the trainer (or with the process, however it ends).
  EXPECT_TRUE(Trainer::Resume(dir / "run", {}, &error)) << error;
  // A folder holding only a lock file left by an earlier holder counts as empty.
  std::filesystem::create_directories(dir / "stale");
  test::WriteText(dir / "stale/.lock", "12345\n");
  EXPECT_TRUE(CreateRun(dir / "stale", SmallConfig()));
}

TEST(TrainerFolderTest, EpisodeStepsDefaultToTheRobots) {
  test::TempDir dir;
  TrainConfig config = SmallConfig();
  config.episode.steps = 0;
  std::unique_ptr<Trainer> t = CreateRun(dir / "run", config);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->config().episode.steps, 10000);
  TrainConfig written;
  std::string error;
  ASSERT_TRUE(ReadConfigFile(dir / "run/config.toml", &written, &error)) << error;
  EXPECT_EQ(written.episode.steps, 10000) << "config.toml records the resolved value";
}

TEST(TrainerFolderTest, RefusesANonEmptyFolderAndBadConfigs) {
  test::TempDir dir;
  test::WriteText(dir / "something.txt", "keep me");
  std::string error;
  EXPECT_EQ(Trainer::Create(dir.path().string(), SmallConfig(), test::LoadAsset("rabbit"), "", &error), nullptr);
  EXPECT_NE(error.find("not empty"), std::string::npos) << error;
  EXPECT_NE(error.find("--resume"), std::string::npos) << error;
  EXPECT_TRUE(fs::exists(dir / "something.txt"));
  TrainConfig bad = SmallConfig();
  bad.es.population = 3;
  EXPECT_EQ(Trainer::Create(dir / "new", bad, test::LoadAsset("rabbit"), "", &error), nullptr);
  EXPECT_EQ(error, "es.population must be even when antithetic sampling is on (got 3)");
  EXPECT_FALSE(fs::exists(dir / "new"));
  EXPECT_EQ(Trainer::Resume(dir / "nothing-here", {}, &error), nullptr);
  EXPECT_NE(error.find("nothing-here"), std::string::npos) << error;
}

TEST(TrainerFolderTest, MissingGnuplotWarnsAndTrainingGoesOn) {
  test::TempDir dir;
  const std::string folder = dir / "run";
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ::setenv("PATH", (dir / "empty-bin").c_str(), 1);
  std::unique_ptr<Trainer> t = CreateRun(folder, SmallConfig());
  std::string error;
  const bool ok = t && t->RunUpdates(1, nullptr, nullptr, &error);
  ::setenv("PATH", saved.c_str(), 1);
  ASSERT_TRUE(ok) << error;
  EXPECT_FALSE(fs::exists(folder + "/" + kPlotFile));
  const std::string log = test::ReadText(folder + "/" + kLogFile);
  EXPECT_NE(log.find("warning: learning curve not drawn: "), std::string::npos) << log;
  EXPECT_NE(log.find("learning_curve.gp: gnuplot not found on PATH (install gnuplot-nox)"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(folder + "/" + kCheckpointFile));
}

// --- Gait search ------------------------------------------------------------------------

TrainConfig GaitSearchConfig() {
  TrainConfig c = SmallConfig();
  c.gait_search.updates = 2;
  c.gait_search.steps = 3000;  // Rabbit falls within about 0.7 s: the candidates differ.
  c.gait_search.episodes = 1;
  c.checkpoint_every = 1;
  return c;
}

// One column of progress.csv's data rows, by name.
std::vector<std::string> ProgressColumn(const std::string& folder, const std::string& name) {
  std::istringstream in(test::ReadText(folder + "/" + kProgressFile));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> columns = ProgressColumns();
  const size_t at = static_cast<size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  std::vector<std::string> values;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string field;
    for (size_t k = 0; k <= at && std::getline(fields, field, ','); ++k) {
    }
    values.push_back(field);
  }
  return values;
}

std::vector<std::string> Stages(const std::string& folder) { return ProgressColumn(folder, "stage"); }

TEST(GaitSearchTest, TheFirstUpdatesMoveOnlyTheOutputBiases) {
  test::TempDir dir;
  const std::string folder = dir / "run";
  std::unique_ptr<Trainer> t = CreateRun(folder, GaitSearchConfig());
  ASSERT_TRUE(t);
  const std::vector<double> theta0 = t->theta();
  EXPECT_TRUE(t->in_gait_search());
  std::vector<UpdateRow> rows;
  std::string error;
  ASSERT_TRUE(t->RunUpdates(2, [&](const UpdateRow& r) { rows.push_back(r); }, nullptr, &error)) << error;
  EXPECT_FALSE(t->in_gait_search());
  const policy::Policy structure = control::MakePolicy(t->description());
  const size_t biases = theta0.size() - static_cast<size_t>(structure.output_count());
  const std::vector<double>& theta = t->theta();
  ASSERT_EQ(theta.size(), theta0.size());
  EXPECT_TRUE(std::equal(theta.begin(), theta.begin() + static_cast<std::ptrdiff_t>(biases), theta0.begin()))
      << "the gait search changed a weight";
  EXPECT_FALSE(std::equal(theta.begin() + static_cast<std::ptrdiff_t>(biases), theta.end(),
                          theta0.begin() + static_cast<std::ptrdiff_t>(biases)))
      << "the gait search did not move the biases";
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(rows[0].gait_search);
  EXPECT_EQ(rows[0].sigma, GaitSearchConfig().gait_search.sigma);
  // Gait-search episodes are the short ones, and their fitness is steps survived.
  EXPECT_LE(rows[0].sim_steps, 8 * 3000);
  EXPECT_LE(rows[0].return_max, 2 * 3000);
  ASSERT_TRUE(t->RunUpdates(2, nullptr, nullptr, &error)) << error;
  EXPECT_EQ(Stages(folder), (std::vector<std::string>{"gait", "gait", "es", "es"}));
  // The whole network's ES starts from the biases found and now moves the weights too.
  EXPECT_FALSE(std::equal(t->theta().begin(), t->theta().begin() + static_cast<std::ptrdiff_t>(biases),
                          theta0.begin()));
}

TEST(GaitSearchTest, TheSearchStepsUnderItsOwnGuardAndTheWholeNetworkUnderTheRobots) {
  // Rabbit's gait.min_phase is 0.5 of its 0.4 s T_step; the search's guard here is 0.9.
  TrainConfig c = GaitSearchConfig();
  c.gait_search.min_phase = 0.9;
  TrainConfig plain = GaitSearchConfig();
  std::vector<UpdateRow> late_rows, plain_rows;
  test::TempDir dir;
  std::string error;
  std::unique_ptr<Trainer> late = CreateRun(dir / "late", c);
  std::unique_ptr<Trainer> as_file = CreateRun(dir / "plain", plain);
  ASSERT_TRUE(late && as_file);
  ASSERT_TRUE(late->RunUpdates(
      3, [&](const UpdateRow& r) { late_rows.push_back(r); }, nullptr, &error))
      << error;
  ASSERT_TRUE(as_file->RunUpdates(
      3, [&](const UpdateRow& r) { plain_rows.push_back(r); }, nullptr, &error))
      << error;
  const auto mean_step = [](const UpdateRow& r) {
    long n = 0;
    for (long k : r.step_ends) n += k;
    return n > 0 ? r.step_seconds / static_cast<double>(n) : 0.0;
  };
  ASSERT_EQ(late_rows.size(), 3u);
  for (int u = 0; u < 2; ++u) {
    ASSERT_TRUE(late_rows[u].gait_search);
    EXPECT_GE(mean_step(late_rows[u]), 0.9 * 0.4 - 1e-9) << "search update " << u + 1;
    EXPECT_LT(mean_step(plain_rows[u]), 0.9 * 0.4) << "search update " << u + 1 << " without the search guard";
  }
  // The whole network's episodes are back on the robot's guard: shorter steps again.
  ASSERT_FALSE(late_rows[2].gait_search);
  EXPECT_LT(mean_step(late_rows[2]), 0.9 * 0.4);
  const std::string log = test::ReadText(dir / "late" + "/" + kLogFile);
  EXPECT_NE(log.find("the gait search's episodes step under a min_phase guard of 0.9 (gait_search.min_phase), the "
                     "whole network's under the robot's gait.min_phase = 0.5"),
            std::string::npos)
      << log;
  // The search's rows are those of a run whose robot has that guard: its training episodes,
  // its gaits' evaluations and the initial network's evaluation (the log line) alike.
  TrainConfig as_robot = GaitSearchConfig();
  as_robot.robot_set = {{"gait.min_phase", 0.9}};
  robot::RobotAsset late_robot;
  ASSERT_TRUE(LoadCheckedRobot(test::RobotDir("rabbit"), as_robot.robot_set, &late_robot, &error)) << error;
  std::unique_ptr<Trainer> robot_guard =
      Trainer::Create(dir / "robot", as_robot, late_robot, "cascade train (test)", &error);
  ASSERT_TRUE(robot_guard) << error;
  ASSERT_TRUE(robot_guard->RunUpdates(3, nullptr, nullptr, &error)) << error;
  const std::vector<std::string> late_csv = RowsWithoutWallTime(dir / "late");
  const std::vector<std::string> robot_csv = RowsWithoutWallTime(dir / "robot");
  ASSERT_EQ(late_csv.size(), 3u);
  ASSERT_EQ(robot_csv.size(), 3u);
  EXPECT_EQ(late_csv[0], robot_csv[0]);
  EXPECT_EQ(late_csv[1], robot_csv[1]);
  EXPECT_NE(late_csv[2], robot_csv[2]) << "the whole network's ES stepped under the search's guard";
  // best.json is the whole network's, scored under the robot's guard, not a search gait's.
  EXPECT_EQ(late->best_eval_update(), 3u);
  EXPECT_EQ(late->best_eval_return(), late_rows[2].eval_return);
  const auto initial_line = [](const std::string& text) {
    const size_t at = text.find("the initial network's evaluation: ");
    return at == std::string::npos ? std::string() : text.substr(at, text.find('\n', at) - at);
  };
  EXPECT_FALSE(initial_line(log).empty());
  EXPECT_EQ(initial_line(log), initial_line(test::ReadText(dir / "robot" + "/" + kLogFile)));
  // A guard no step could pass is refused before the run folder is made.
  TrainConfig never = GaitSearchConfig();
  never.gait_search.min_phase = 1.5;
  EXPECT_EQ(Trainer::Create(dir / "never", never, test::LoadAsset("rabbit"), "", &error), nullptr);
  EXPECT_EQ(error,
            "gait_search.min_phase = 1.5 must be below the robot's gait.max_phase (1.5): no step could end "
            "on the ground reaction");
  EXPECT_FALSE(fs::exists(dir / "never"));
  // So is one past reward.short_step_phase while (13)'s step terms are on: no step of the
  // search could be short.
  robot::RobotAsset stepping;
  ASSERT_TRUE(
      LoadCheckedRobot("rabbit", {{"reward.short_step", 1}, {"reward.short_step_phase", 0.8}}, &stepping, &error))
      << error;
  TrainConfig past = GaitSearchConfig();
  past.gait_search.min_phase = 0.8;
  EXPECT_EQ(Trainer::Create(dir / "past", past, stepping, "", &error), nullptr);
  EXPECT_EQ(error,
            "gait_search.min_phase = 0.8 must be below the robot's reward.short_step_phase (0.8) when "
            "reward.short_step or reward.long_step is on: no step of the search could be short");
  EXPECT_FALSE(fs::exists(dir / "past"));
  past.gait_search.min_phase = 0.75;
  std::unique_ptr<Trainer> below = Trainer::Create(dir / "below", past, stepping, "", &error);
  EXPECT_NE(below, nullptr) << error;
}

TEST(GaitSearchTest, TheLearningCurveMarksWhereTheSearchEnds) {
  test::TempDir dir;
  std::string error;
  std::unique_ptr<Trainer> with = CreateRun(dir / "with", GaitSearchConfig());
  ASSERT_TRUE(with && with->RunUpdates(1, nullptr, nullptr, &error)) << error;
  // Inside the search: no line yet.
  const std::string inside = test::ReadText(dir / "with" + "/" + kPlotScriptFile);
  EXPECT_EQ(inside.find("set arrow"), std::string::npos) << inside;
  EXPECT_NE(inside.find("every update so far: gait search (sigma 0.3, learning rate 0.2)"), std::string::npos)
      << inside;
  ASSERT_TRUE(with->RunUpdates(1, nullptr, nullptr, &error)) << error;
  const std::string script = test::ReadText(dir / "with" + "/" + kPlotScriptFile);
  EXPECT_NE(script.find("set arrow from first 2.5, graph 0 to first 2.5, graph 1 nohead"), std::string::npos) << script;
  EXPECT_NE(script.find("left of the dashed line: gait search (sigma 0.3, learning rate 0.2), candidates scored in steps survived"),
            std::string::npos)
      << script;
  TrainConfig termination = GaitSearchConfig();
  termination.gait_search.score = "termination";
  std::unique_ptr<Trainer> scored = CreateRun(dir / "termination", termination);
  ASSERT_TRUE(scored && scored->RunUpdates(1, nullptr, nullptr, &error)) << error;
  const std::string termination_script = test::ReadText(dir / "termination" + "/" + kPlotScriptFile);
  EXPECT_NE(termination_script.find("candidates scored in steps within (27)"), std::string::npos)
      << termination_script;
  EXPECT_EQ(termination_script.find("steps survived"), std::string::npos) << termination_script;
  TrainConfig plain = GaitSearchConfig();
  plain.gait_search.updates = 0;
  std::unique_ptr<Trainer> without = CreateRun(dir / "without", plain);
  ASSERT_TRUE(without && without->RunUpdates(1, nullptr, nullptr, &error)) << error;
  const std::string plain_script = test::ReadText(dir / "without" + "/" + kPlotScriptFile);
  EXPECT_EQ(plain_script.find("gait search"), std::string::npos) << plain_script;
  EXPECT_EQ(plain_script.find("set arrow"), std::string::npos) << plain_script;
}

using RunFactory = std::function<std::unique_ptr<Trainer>(const std::string&, const TrainConfig&)>;

// Runs `config` to its end once whole, and once stopped after each update of `stops` and
// resumed (on 2 threads): every resumed run ends with the whole run's numbers. `check` sees
// each resumed trainer before it goes on.
void ExpectResumesBitIdentically(const TrainConfig& config, const RunFactory& create,
                                 std::initializer_list<uint64_t> stops,
                                 const std::function<void(const Trainer&, uint64_t)>& check) {
  test::TempDir dir;
  std::string error;
  std::unique_ptr<Trainer> whole = create(dir / "whole", config);
  ASSERT_TRUE(whole && whole->RunUpdates(config.updates, nullptr, nullptr, &error)) << error;
  for (const uint64_t stop_at : stops) {
    const std::string folder = dir / ("stopped" + std::to_string(stop_at));
    {
      std::unique_ptr<Trainer> t = create(folder, config);
      ASSERT_TRUE(t);
      std::atomic<bool> stop{false};
      ASSERT_TRUE(t->RunUpdates(config.updates, [&](const UpdateRow& r) { stop = r.update == stop_at; }, &stop,
                                &error))
          << error;
      ASSERT_EQ(t->updates_done(), stop_at);
    }
    ResumeOptions options;
    options.threads = 2;
    std::unique_ptr<Trainer> resumed = Trainer::Resume(folder, options, &error);
    ASSERT_NE(resumed, nullptr) << error;
    check(*resumed, stop_at);
    ASSERT_TRUE(resumed->RunUpdates(resumed->remaining_updates(), nullptr, nullptr, &error)) << error;
    EXPECT_TRUE(BitEqual(resumed->theta(), whole->theta())) << "stopped at " << stop_at;
    EXPECT_EQ(RowsWithoutWallTime(folder), RowsWithoutWallTime(dir / "whole")) << "stopped at " << stop_at;
    EXPECT_TRUE(BitEqual(resumed->best_theta(), whole->best_theta())) << "stopped at " << stop_at;
  }
}

TEST(GaitSearchTest, ResumeInsideAndAfterTheSearchIsBitIdentical) {
  ExpectResumesBitIdentically(GaitSearchConfig(), CreateRun, {1, 2, 3}, [](const Trainer& t, uint64_t stop_at) {
    EXPECT_EQ(t.in_gait_search(), stop_at < 2) << stop_at;
  });
}

TEST(GaitSearchTest, KeepBestStartsTheWholeNetworkFromTheBestEvaluatedGait) {
  TrainConfig c = GaitSearchConfig();
  c.updates = 6;
  c.gait_search.updates = 4;
  c.eval_every = 1;
  c.gait_search.keep = "best";
  c.gait_search.accept = 0;  // Whichever gait is best, it is the start.
  TrainConfig last = c;
  last.gait_search.keep = "last";
  test::TempDir dir;
  std::string error;
  std::unique_ptr<Trainer> best_run = CreateRun(dir / "best", c);
  std::unique_ptr<Trainer> last_run = CreateRun(dir / "last", last);
  ASSERT_TRUE(best_run && last_run);
  ASSERT_TRUE(best_run->RunUpdates(4, nullptr, nullptr, &error)) << error;
  ASSERT_TRUE(last_run->RunUpdates(4, nullptr, nullptr, &error)) << error;
  // The same search; in this run its best evaluation is not its last.
  EXPECT_EQ(RowsWithoutWallTime(dir / "best"), RowsWithoutWallTime(dir / "last"));
  const uint64_t best_gait = best_run->best_eval_update();
  ASSERT_GE(best_gait, 1u);
  ASSERT_LT(best_gait, 4u);
  EXPECT_TRUE(BitEqual(best_run->theta(), best_run->best_theta()));
  EXPECT_FALSE(BitEqual(last_run->theta(), last_run->best_theta()));
  // A stop inside the search resumes to the same start.
  const std::string folder = dir / "stopped";
  {
    std::unique_ptr<Trainer> t = CreateRun(folder, c);
    ASSERT_TRUE(t);
    std::atomic<bool> stop{false};
    ASSERT_TRUE(t->RunUpdates(6, [&](const UpdateRow& r) { stop = r.update == 3; }, &stop, &error)) << error;
  }
  std::unique_ptr<Trainer> resumed = Trainer::Resume(folder, ResumeOptions{}, &error);
  ASSERT_NE(resumed, nullptr) << error;
  ASSERT_TRUE(resumed->RunUpdates(resumed->remaining_updates(), nullptr, nullptr, &error)) << error;
  ASSERT_TRUE(best_run->RunUpdates(2, nullptr, nullptr, &error)) << error;
  EXPECT_TRUE(BitEqual(resumed->theta(), best_run->theta()));
  EXPECT_EQ(RowsWithoutWallTime(folder), RowsWithoutWallTime(dir / "best"));
  const std::string log = test::ReadText(dir / "best" + "/" + kLogFile);
  EXPECT_NE(log.find("gait search try 1 of 1 accepted its best gait (update " + std::to_string(best_gait) + ","),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("the whole network's ES starts from it after update 4"), std::string::npos) << log;
  EXPECT_EQ(log.find("the initial network's evaluation"), std::string::npos) << "accept 0 needs no floor";
}

TEST(GaitSearchTest, TheSearchsLastEvaluationScoresItsLastGait) {
  // The same search, 2 or 3 updates long: its first 2 updates are the same, so the gait
  // after update 2 is too, and so is its evaluation, whether or not the search ends there.
  TrainConfig two = GaitSearchConfig();
  two.updates = 3;
  TrainConfig three = two;
  three.gait_search.updates = 3;
  test::TempDir dir;
  std::string error;
  std::unique_ptr<Trainer> a = CreateRun(dir / "two", two);
  std::unique_ptr<Trainer> b = CreateRun(dir / "three", three);
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(a->RunUpdates(2, nullptr, nullptr, &error)) << error;
  ASSERT_TRUE(b->RunUpdates(2, nullptr, nullptr, &error)) << error;
  ASSERT_TRUE(a->RunUpdates(1, nullptr, nullptr, &error)) << error;
  ASSERT_TRUE(b->RunUpdates(1, nullptr, nullptr, &error)) << error;
  const std::vector<std::string> ea = ProgressColumn(dir / "two", "eval_return");
  const std::vector<std::string> eb = ProgressColumn(dir / "three", "eval_return");
  ASSERT_EQ(ea.size(), 3u);
  ASSERT_EQ(eb.size(), 3u);
  EXPECT_EQ(ea[1], eb[1]) << "the evaluation after the search's last update scored another theta";
}

TrainConfig TriesConfig() {
  TrainConfig c = GaitSearchConfig();
  c.updates = 6;
  c.gait_search.updates = 2;
  c.gait_search.tries = 2;
  c.gait_search.keep = "best";
  // A pitch-rate bound that ends every evaluation episode early: no try is accepted at any
  // accept > 0, and every one is at 0.
  c.robot_set = {{"termination.max_pitch_rate", 0.2}};
  c.gait_search.accept = 0.25;
  return c;
}

// CreateRun for a config with a robot_set.
std::unique_ptr<Trainer> CreateVariantRun(const std::string& folder, const TrainConfig& config) {
  robot::RobotAsset asset;
  std::string error;
  EXPECT_TRUE(LoadCheckedRobot(config.robot, config.robot_set, &asset, &error)) << error;
  std::unique_ptr<Trainer> t = Trainer::Create(folder, config, asset, "cascade train (test)", &error);
  EXPECT_NE(t, nullptr) << error;
  return t;
}

TEST(GaitSearchTest, AnUnacceptedTrySearchesAgainWithNewNoise) {
  test::TempDir dir;
  std::string error;
  std::unique_ptr<Trainer> t = CreateVariantRun(dir / "tries", TriesConfig());
  ASSERT_TRUE(t);
  const std::vector<double> theta0 = t->theta();
  std::vector<UpdateRow> rows;
  const auto keep = [&](const UpdateRow& r) { rows.push_back(r); };
  ASSERT_TRUE(t->RunUpdates(2, keep, nullptr, &error)) << error;
  EXPECT_EQ(t->gait_try(), 1);
  EXPECT_TRUE(BitEqual(t->theta(), theta0)) << "the second try does not start from the initial biases";
  ASSERT_TRUE(t->RunUpdates(2, keep, nullptr, &error)) << error;
  EXPECT_FALSE(t->in_gait_search());
  EXPECT_TRUE(BitEqual(t->theta(), theta0)) << "with no try accepted, the ES does not start from the initial network";
  // best.json starts again there too: never a gait the search refused.
  EXPECT_EQ(t->best_eval_update(), 0u);
  EXPECT_TRUE(BitEqual(t->best_theta(), theta0));
  ASSERT_TRUE(t->RunUpdates(2, keep, nullptr, &error)) << error;
  EXPECT_EQ(Stages(dir / "tries"), (std::vector<std::string>{"gait", "gait", "gait", "gait", "es", "es"}));
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[1].gait_try, 0);
  EXPECT_EQ(rows[2].gait_try, 1);
  // The second try starts again from the initial biases, at the search's first sigma, with
  // other noise: its first update is not the first try's.
  EXPECT_EQ(rows[2].sigma, rows[0].sigma);
  EXPECT_NE(rows[2].return_mean, rows[0].return_mean);
  const std::string log = test::ReadText(dir / "tries" + "/" + kLogFile);
  EXPECT_NE(log.find("gait search try 1 of 2 ended after update 2: its best gait (update "), std::string::npos) << log;
  EXPECT_NE(log.find("searching again from the initial biases with new noise"), std::string::npos) << log;
  EXPECT_NE(log.find("gait search try 2 update 3:"), std::string::npos) << log;
  // Neither try was accepted: the whole network's ES starts from the initial network.
  EXPECT_NE(log.find("the initial network's evaluation: return "), std::string::npos) << log;
  EXPECT_NE(log.find("gait search try 2 of 2 ended after update 4: its best gait (update "), std::string::npos) << log;
  EXPECT_NE(log.find("0 of 4 evaluation episodes walked to their end) is refused (gait_search.accept 0.25 asks 1 "
                     "walked and a return above the initial network's "),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("; no try of 2 found a gait: the whole network's ES starts from the initial network (as "
                     "without a search"),
            std::string::npos)
      << log;
  const std::string script = test::ReadText(dir / "tries" + "/" + kPlotScriptFile);
  EXPECT_NE(script.find("set arrow from first 2.5,"), std::string::npos) << script;
  EXPECT_NE(script.find("set arrow from first 4.5,"), std::string::npos) << script;
  EXPECT_NE(script.find("'gait search left of the last dashed line, 2 tries (sigma 0.3, learning rate 0.2)'"),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("'candidates scored in steps survived + within (27)'"), std::string::npos) << script;

  // accept 0 takes the first try's gait: one try, whatever `tries` says.
  TrainConfig once = TriesConfig();
  once.gait_search.accept = 0;
  std::unique_ptr<Trainer> o = CreateVariantRun(dir / "once", once);
  ASSERT_TRUE(o && o->RunUpdates(4, nullptr, nullptr, &error)) << error;
  EXPECT_EQ(Stages(dir / "once"), (std::vector<std::string>{"gait", "gait", "es", "es"}));
  const std::string once_log = test::ReadText(dir / "once" + "/" + kLogFile);
  EXPECT_NE(once_log.find("gait search try 1 of 2 accepted"), std::string::npos) << once_log;
}

TEST(GaitSearchTest, AGaitIsAcceptedWhenItWalksEnoughAndBeatsTheInitialNetwork) {
  // Rabbit's standing gait ran 8 of 8 to their end but walked none; its backward walker
  // walked 8 with a return of -1,690 against the initial network's 510.
  EXPECT_FALSE(AcceptsGait({0, 653}, 3, 510));
  EXPECT_FALSE(AcceptsGait({8, -1690}, 3, 510));
  EXPECT_FALSE(AcceptsGait({2, 5000}, 3, 510));
  EXPECT_TRUE(AcceptsGait({3, 511}, 3, 510));
  EXPECT_TRUE(AcceptsGait({0, -1e9}, 0, 510)) << "accept 0 takes any gait";
  // Accepted first, then walked, then the return.
  EXPECT_TRUE(GaitRanksAbove({3, 600}, {8, 400}, 3, 510));
  EXPECT_FALSE(GaitRanksAbove({8, 400}, {3, 600}, 3, 510));
  EXPECT_TRUE(GaitRanksAbove({2, 100}, {1, 9000}, 3, 510));
  EXPECT_TRUE(GaitRanksAbove({4, 3000}, {4, 2000}, 3, 510));
  EXPECT_FALSE(GaitRanksAbove({4, 2000}, {4, 2000}, 3, 510));
}

TEST(GaitSearchTest, ResumeInsideALaterTryIsBitIdentical) {
  ExpectResumesBitIdentically(TriesConfig(), CreateVariantRun, {1, 2, 3, 4, 5}, [](const Trainer& t, uint64_t stop_at) {
    EXPECT_EQ(t.gait_try(), stop_at < 2 ? 0 : 1) << stop_at;
    EXPECT_EQ(t.in_gait_search(), stop_at < 4) << stop_at;
  });
}

TEST(GaitSearchTest, AKnownGaitNeedsNoSearch) {
  // init_gait and init_policy start from a gait: the search is dropped, and the run
  // folder's config.toml says so.
  TrainConfig c = GaitSearchConfig();
  c.init_policy = std::string(CASCADE_TEST_POLICIES_DIR) + "/rabbit.json";
  TrainConfig resolved = c;
  EXPECT_TRUE(ResolveStart(&resolved));
  EXPECT_EQ(resolved.gait_search.updates, 0);
  EXPECT_FALSE(ResolveStart(&resolved)) << "a second resolve changes nothing";
  TrainConfig random_start = GaitSearchConfig();
  EXPECT_FALSE(ResolveStart(&random_start));
  EXPECT_EQ(random_start.gait_search.updates, GaitSearchConfig().gait_search.updates);
  test::TempDir dir;
  std::string error;
  std::unique_ptr<Trainer> t = CreateRun(dir / "known", c);
  ASSERT_TRUE(t);
  EXPECT_FALSE(t->in_gait_search());
  TrainConfig written;
  ASSERT_TRUE(ReadConfigFile(dir / "known" + "/" + kConfigFile, &written, &error)) << error;
  EXPECT_EQ(written.gait_search.updates, 0);
  const std::string log = test::ReadText(dir / "known" + "/" + kLogFile);
  EXPECT_NE(log.find("init_policy starts from a known gait: no gait search (gait_search.updates 0)"),
            std::string::npos)
      << log;
}

TEST(GaitSearchTest, ARunMayEndInsideALaterTryAndBeExtended) {
  // The first 3 updates of a 6-update run (what --updates 3 remakes), then extended to 6.
  TrainConfig short_run = TriesConfig();
  short_run.updates = 3;
  test::TempDir dir;
  std::string error;
  std::unique_ptr<Trainer> whole = CreateVariantRun(dir / "whole", TriesConfig());
  ASSERT_TRUE(whole && whole->RunUpdates(6, nullptr, nullptr, &error)) << error;
  {
    std::unique_ptr<Trainer> t = CreateVariantRun(dir / "short", short_run);
    ASSERT_TRUE(t && t->RunUpdates(t->remaining_updates(), nullptr, nullptr, &error)) << error;
    EXPECT_EQ(t->gait_try(), 1);
    EXPECT_TRUE(t->in_gait_search());
  }
  ResumeOptions more;
  more.updates = 6;
  std::unique_ptr<Trainer> extended = Trainer::Resume(dir / "short", more, &error);
  ASSERT_NE(extended, nullptr) << error;
  ASSERT_TRUE(extended->RunUpdates(extended->remaining_updates(), nullptr, nullptr, &error)) << error;
  EXPECT_EQ(RowsWithoutWallTime(dir / "short"), RowsWithoutWallTime(dir / "whole"));
  EXPECT_TRUE(BitEqual(extended->theta(), whole->theta()));
}

TEST(GaitSearchTest, ScoredByTerminationTheEpisodesEndOnTwentySeven) {
  // A pitch-rate bound Rabbit's falls cross well before the fall itself.
  TrainConfig both = GaitSearchConfig();
  both.robot_set = {{"termination.max_pitch_rate", 0.5}};
  TrainConfig termination = both;
  termination.gait_search.score = "termination";
  const auto first_row = [](const TrainConfig& c) {
    test::TempDir dir;
    robot::RobotAsset asset;
    std::string error;
    EXPECT_TRUE(LoadCheckedRobot(c.robot, c.robot_set, &asset, &error)) << error;
    std::unique_ptr<Trainer> t = Trainer::Create(dir / "run", c, asset, "cascade train (test)", &error);
    UpdateRow row;
    EXPECT_TRUE(t && t->RunUpdates(1, [&](const UpdateRow& r) { row = r; }, nullptr, &error)) << error;
    return row;
  };
  const UpdateRow b = first_row(both);
  const UpdateRow t = first_row(termination);
  // The episodes end where (27) does, and each scores its steps once: its length.
  EXPECT_LT(t.sim_steps, b.sim_steps);
  EXPECT_EQ(t.return_mean * both.es.population, static_cast<double>(t.sim_steps));
  EXPECT_LE(t.return_max, termination.gait_search.steps);
  EXPECT_GT(b.return_max, t.return_max);
  EXPECT_EQ(t.endings[static_cast<size_t>(Termination::kPitchRate)], both.es.population);
}

// The rows of a new run's first `updates` updates (CreateVariantRun's run in `folder`).
std::vector<UpdateRow> VariantRunRows(const std::string& folder, const TrainConfig& config, int updates) {
  std::string error;
  std::vector<UpdateRow> rows;
  std::unique_ptr<Trainer> t = CreateVariantRun(folder, config);
  EXPECT_TRUE(t && t->RunUpdates(
                       updates, [&](const UpdateRow& r) { rows.push_back(r); }, nullptr, &error))
      << error;
  return rows;
}

TEST(GaitSearchTest, AlternateTakesTurnsBetweenTheScoresOwnTries) {
  constexpr size_t kUpdates = 8;  // 4 tries of 2 updates, none accepted.
  const auto rows_of = [](const std::string& score) {
    TrainConfig c = TriesConfig();
    c.updates = kUpdates + 2;
    c.gait_search.tries = 4;
    c.gait_search.score = score;
    test::TempDir dir;
    const std::vector<UpdateRow> rows = VariantRunRows(dir / "run", c, static_cast<int>(kUpdates));
    if (score == "alternate") {
      const std::string log = test::ReadText(dir / "run" + "/" + kLogFile);
      EXPECT_NE(log.find("searching again from the initial biases with the noise and episodes of the \"termination\" "
                         "score's try 1, candidates scored in steps within (27)"),
                std::string::npos)
          << log;
      EXPECT_NE(log.find("the noise and episodes of the \"fall_and_termination\" score's try 2, candidates scored in "
                         "steps survived + steps within (27)"),
                std::string::npos)
          << log;
      const std::string script = test::ReadText(dir / "run" + "/" + kPlotScriptFile);
      EXPECT_NE(script.find("'candidates scored in steps survived + within (27), then within (27), alternately'"),
                std::string::npos)
          << script;
    }
    return rows;
  };
  const std::vector<UpdateRow> both = rows_of("fall_and_termination");
  const std::vector<UpdateRow> termination = rows_of("termination");
  const std::vector<UpdateRow> alternate = rows_of("alternate");
  ASSERT_EQ(both.size(), kUpdates);
  ASSERT_EQ(termination.size(), kUpdates);
  ASSERT_EQ(alternate.size(), kUpdates);
  // Try t (0 first) is its score's try t / 2: the default score's for even t, "termination"'s
  // for odd t, with that try's noise and episodes, so the same candidates' returns (an
  // update's simulated steps also count the evaluation of the update before, which a run's
  // first try does not have).
  for (size_t k = 0; k < kUpdates; ++k) {
    const size_t t = k / 2;
    const size_t own = (t / 2) * 2 + k % 2;  // The update of its score's own run.
    const UpdateRow& same = t % 2 == 0 ? both[own] : termination[own];
    EXPECT_EQ(alternate[k].gait_try, static_cast<int>(t));
    EXPECT_EQ(alternate[k].return_mean, same.return_mean) << "update " << k + 1;
    EXPECT_EQ(alternate[k].return_max, same.return_max) << "update " << k + 1;
    EXPECT_EQ(alternate[k].return_min, same.return_min) << "update " << k + 1;
    // Not the other score's, nor the same score's try at the same update (other noise).
    EXPECT_NE(alternate[k].return_mean, (t % 2 == 0 ? termination : both)[k].return_mean) << "update " << k + 1;
    if (own != k) {
      EXPECT_NE(alternate[k].return_mean, (t % 2 == 0 ? both : termination)[k].return_mean) << "update " << k + 1;
    }
  }
}

TEST(GaitSearchTest, AlternateResumesInsideALaterTryBitIdentically) {
  TrainConfig c = TriesConfig();
  c.gait_search.score = "alternate";
  ExpectResumesBitIdentically(c, CreateVariantRun, {1, 2, 3, 4, 5}, [](const Trainer& t, uint64_t stop_at) {
    EXPECT_EQ(t.gait_try(), stop_at < 2 ? 0 : 1) << stop_at;
  });
}

TEST(GaitSearchTest, AlternateWithOneTryIsTheDefaultScoresTry) {
  const auto rows_of = [](const std::string& score) {
    TrainConfig c = TriesConfig();
    c.gait_search.tries = 1;
    c.gait_search.score = score;
    test::TempDir dir;
    return VariantRunRows(dir / "run", c, 3);
  };
  const std::vector<UpdateRow> alternate = rows_of("alternate");
  const std::vector<UpdateRow> both = rows_of("fall_and_termination");
  ASSERT_EQ(alternate.size(), 3u);
  ASSERT_EQ(both.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(alternate[k].return_mean, both[k].return_mean) << "update " << k + 1;
    EXPECT_EQ(alternate[k].sim_steps, both[k].sim_steps) << "update " << k + 1;
  }
}

// The reward terms of a run's first (gait-search) update.
RewardVector FirstUpdateTerms(const TrainConfig& c) {
  test::TempDir dir;
  std::unique_ptr<Trainer> t = CreateRun(dir / "run", c);
  EXPECT_TRUE(t);
  if (!t) return {};
  RewardVector terms{};
  std::string error;
  EXPECT_TRUE(t->RunUpdates(1, [&](const UpdateRow& r) { terms = r.terms; }, nullptr, &error)) << error;
  return terms;
}

TEST(GaitSearchTest, ZeroCommandsStepInPlaceWhateverTheTrainingRanges) {
  TrainConfig c = GaitSearchConfig();
  ASSERT_EQ(c.gait_search.commands, "zero");  // The default.
  TrainConfig wider = c;
  wider.episode.vx_min = 0.2;
  wider.episode.vx_max = 0.9;
  // r_vx depends on the command: equal terms mean the ranges never reached the episodes.
  EXPECT_EQ(FirstUpdateTerms(c), FirstUpdateTerms(wider));
  c.gait_search.commands = "random";
  wider.gait_search.commands = "random";
  EXPECT_NE(FirstUpdateTerms(c)[kRewardVx], FirstUpdateTerms(wider)[kRewardVx]);
}

TEST(GaitSearchTest, StratifiedCommandsSpreadEachCandidatesEpisodesOverTheRanges) {
  TrainConfig c = GaitSearchConfig();
  c.episode.vx_min = -0.4;
  c.episode.vx_max = 0.4;
  c.episode.vy_min = -0.2;
  c.episode.vy_max = 0.2;
  TrainConfig zero = c;
  c.gait_search.commands = "stratified";
  // One episode per candidate: the centre of the ranges, here standing still.
  EXPECT_EQ(FirstUpdateTerms(c), FirstUpdateTerms(zero));
  TrainConfig forward = c;
  forward.episode.vx_min = 0.2;
  forward.episode.vx_max = 0.9;
  EXPECT_NE(FirstUpdateTerms(c)[kRewardVx], FirstUpdateTerms(forward)[kRewardVx]);
  // Two episodes: v_x -0.2 and 0.2, not the one command twice.
  TrainConfig two = c;
  two.gait_search.episodes = 2;
  TrainConfig two_zero = zero;
  two_zero.gait_search.episodes = 2;
  EXPECT_NE(FirstUpdateTerms(two)[kRewardVx], FirstUpdateTerms(two_zero)[kRewardVx]);
}

TEST(GaitSearchTest, ZeroStepsMeansAsLongAsATrainingEpisode) {
  TrainConfig c = GaitSearchConfig();
  c.gait_search.steps = 0;
  c.episode.steps = 300;  // Shorter than any fall: every episode runs to its end.
  test::TempDir dir;
  std::unique_ptr<Trainer> t = CreateRun(dir / "run", c);
  ASSERT_TRUE(t);
  std::vector<UpdateRow> rows;
  std::string error;
  ASSERT_TRUE(t->RunUpdates(1, [&](const UpdateRow& r) { rows.push_back(r); }, nullptr, &error)) << error;
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(rows[0].gait_search);
  EXPECT_EQ(rows[0].sim_steps, c.es.population * c.gait_search.episodes * 300L);
}

TEST(GaitSearchTest, ConfigIsValidated) {
  TrainConfig c = SmallConfig();
  std::string error;
  c.gait_search.updates = c.updates + 1;
  EXPECT_TRUE(ValidateConfig(c, &error)) << "a run may end inside its search: " << error;
  c.gait_search.updates = -1;
  EXPECT_FALSE(ValidateConfig(c, &error));
  EXPECT_NE(error.find("gait_search.updates"), std::string::npos) << error;
  c = SmallConfig();
  c.gait_search.sigma = 0;
  EXPECT_FALSE(ValidateConfig(c, &error));
  EXPECT_NE(error.find("gait_search.sigma"), std::string::npos) << error;
  c = SmallConfig();
  c.gait_search.score = "return";
  EXPECT_FALSE(ValidateConfig(c, &error));
  EXPECT_EQ(error,
            "gait_search.score must be \"fall_and_termination\", \"termination\" or \"alternate\" (got \"return\")");
  c.gait_search.score = "alternate";
  c.gait_search.updates = 2 * c.eval_every;
  c.gait_search.tries = 1;  // The default score's one try: a 3D robot's default with tries = 1 set.
  EXPECT_TRUE(ValidateConfig(c, &error)) << error;
  c.gait_search.tries = 2;
  EXPECT_TRUE(ValidateConfig(c, &error)) << error;
  c = SmallConfig();
  c.gait_search.keep = "first";
  EXPECT_FALSE(ValidateConfig(c, &error));
  EXPECT_EQ(error, "gait_search.keep must be \"last\" or \"best\" (got \"first\")");
  c = SmallConfig();
  c.gait_search.updates = 1;
  c.eval_every = 2;
  c.gait_search.keep = "best";
  EXPECT_FALSE(ValidateConfig(c, &error));
  EXPECT_NE(error.find("needs an evaluation within the search"), std::string::npos) << error;
  c = SmallConfig();
  c.gait_search.updates = 3;
  c.gait_search.tries = 2;
  EXPECT_TRUE(ValidateConfig(c, &error)) << error;  // A run may end inside its second try.
  c.gait_search.updates = 2;
  c.gait_search.keep = "last";
  EXPECT_FALSE(ValidateConfig(c, &error));
  EXPECT_NE(error.find("gait_search.tries = 2 needs gait_search.keep = \"best\""), std::string::npos) << error;
  c.gait_search.keep = "best";
  c.gait_search.accept = 1.5;
  EXPECT_FALSE(ValidateConfig(c, &error));
  EXPECT_NE(error.find("gait_search.accept must be in [0, 1]"), std::string::npos) << error;
  c.gait_search.accept = 0.5;
  EXPECT_TRUE(ValidateConfig(c, &error)) << error;
  c.eval_every = 3;
  EXPECT_FALSE(ValidateConfig(c, &error));
  EXPECT_NE(error.find("to be a multiple of eval_every (3)"), std::string::npos) << error;
  c.eval_every = 1;
  c.gait_search.tries = 0;
  EXPECT_FALSE(ValidateConfig(c, &error));
  EXPECT_NE(error.find("gait_search.tries must be >= 1"), std::string::npos) << error;
  c = SmallConfig();
  c.gait_search.steps = -1;
  EXPECT_FALSE(ValidateConfig(c, &error));
  EXPECT_NE(error.find("gait_search.steps"), std::string::npos) << error;
  c = SmallConfig();
  c.gait_search.commands = "still";
  EXPECT_FALSE(ValidateConfig(c, &error));
  EXPECT_EQ(error, "gait_search.commands must be \"zero\", \"random\" or \"stratified\" (got \"still\")");
  c = SmallConfig();
  ASSERT_TRUE(ApplyOverride("gait_search.updates=3", &c, &error)) << error;
  EXPECT_EQ(c.gait_search.updates, 3);
  ASSERT_TRUE(ApplyOverride("gait_search.commands=random", &c, &error)) << error;
  EXPECT_EQ(c.gait_search.commands, "random");
}

// --- Diagnosis of a configuration that cannot learn --------------------------------------

TEST(DiagnoseUpdateTest, NamesEpisodesThatEndInTheirFirstSteps) {
  robot::RobotDescription d;
  UpdateRow row;
  row.ended_within_two_steps = 24;
  row.endings[static_cast<size_t>(Termination::kHeight)] = 24;
  const std::string w = DiagnoseUpdate(row, 24, d);
  EXPECT_NE(w.find("within its first two steps"), std::string::npos) << w;
  EXPECT_NE(w.find("height 24"), std::string::npos) << w;
  EXPECT_NE(w.find("PD gains"), std::string::npos) << w;
  row.endings = {};
  row.endings[static_cast<size_t>(Termination::kFeetDistance)] = 20;
  row.endings[static_cast<size_t>(Termination::kYawRate)] = 4;
  const std::string feet = DiagnoseUpdate(row, 24, d);
  EXPECT_NE(feet.find("swing hip roll"), std::string::npos) << "the hint follows the most common cause: " << feet;
  row.ended_within_two_steps = 23;  // One episode got further: nothing to say.
  EXPECT_EQ(DiagnoseUpdate(row, 24, d), "");
}

TEST(DiagnoseUpdateTest, NamesStepsEndedByTheMaxPhaseGuardOrDragged) {
  robot::RobotDescription d;
  d.gait.grf_threshold = 5000;
  UpdateRow row;
  row.step_ends[static_cast<size_t>(control::StepEnd::kMaxPhase)] = 95;
  row.step_ends[static_cast<size_t>(control::StepEnd::kGround)] = 5;
  std::string w = DiagnoseUpdate(row, 24, d);
  EXPECT_NE(w.find("max_phase"), std::string::npos) << w;
  EXPECT_NE(w.find("5000"), std::string::npos) << w;
  row.step_ends = {};
  row.step_ends[static_cast<size_t>(control::StepEnd::kMinPhase)] = 100;
  EXPECT_EQ(DiagnoseUpdate(row, 24, d), "") << "a quick gait that lands before min_phase can still learn";
  row.dragged_steps = 95;
  w = DiagnoseUpdate(row, 24, d);
  EXPECT_NE(w.find("drags"), std::string::npos) << w;
  row.step_seconds = 20;
  EXPECT_EQ(DescribeStepEnds(row),
            "steps: mean 0.200 s, 0% ended by the ground reaction, 100% by the min_phase guard, 0% by max_phase");
}

TEST(DiagnoseUpdateTest, TrainerLogsTheWarningForARobotWhoseFootNeverLands) {
  test::TempDir dir;
  const std::string folder = dir / "run";
  robot::RobotAsset asset = test::LoadAsset("rabbit");
  asset.description.gait.grf_threshold = 1e6;  // No landing can carry this.
  TrainConfig config = SmallConfig();
  config.updates = 1;
  std::string error;
  std::unique_ptr<Trainer> t = Trainer::Create(folder, config, asset, "cascade train (test)", &error);
  ASSERT_NE(t, nullptr) << error;
  std::vector<UpdateRow> rows;
  ASSERT_TRUE(t->RunUpdates(1, [&](const UpdateRow& r) { rows.push_back(r); }, nullptr, &error)) << error;
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NE(rows[0].warning.find("max_phase"), std::string::npos) << rows[0].warning;
  EXPECT_NE(test::ReadText(folder + "/" + kLogFile).find("warning: "), std::string::npos);
}

}  // namespace
}  // namespace cascade::train
