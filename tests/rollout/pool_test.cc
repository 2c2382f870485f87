// Tests for the pool of balanced initial states: building, balance of every state when
// re-simulated, the JSON file round trip and its checks, and standing from each state.
#include "cascade/rollout/pool.h"

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>

#include "cascade/io/files.h"
#include "support/robots.h"
#include "support/stand.h"

namespace cascade::rollout {
namespace {

// One world and one 3-state pool per robot, built once for this program.
struct Built {
  std::unique_ptr<World> world;
  StatePool pool;
  bool ok = false;
  std::string error;
};

const Built& PoolFor(const std::string& robot) {
  static std::map<std::string, Built> built;
  Built& b = built[robot];
  if (!b.world) {
    b.world = test::MakeWorld(test::LoadAsset(robot), "flat");
    if (b.world) {
      PoolOptions options;
      options.count = 3;
      options.seed = 5;
      b.ok = BuildPool(*b.world, options, &b.pool, &b.error);
    }
  }
  return b;
}

class PoolTest : public ::testing::TestWithParam<const char*> {};

// A pool that cannot be built says why its last attempt failed and which settings to look at.
TEST(PoolFailureTest, NamesTheLastReasonAndTheSettings) {
  std::unique_ptr<World> world = test::MakeWorld(test::LoadAsset("cassie"), "flat");
  ASSERT_TRUE(world);
  PoolOptions options;
  options.count = 1;
  options.settle_seconds = 0.001;  // Dropped from the keyframe, nothing settles in 2 ms.
  StatePool pool;
  std::string error;
  ASSERT_FALSE(BuildPool(*world, options, &pool, &error));
  EXPECT_EQ(error.rfind("could not balance the robot for the pool: only 0 of 1 states after 4 attempts; the last: ", 0),
            0u) << error;
  EXPECT_NE(error.find("after settling 0.001 s (check pool.settle_seconds"), std::string::npos) << error;
  EXPECT_NE(error.find("[stand] gains"), std::string::npos) << error;
}

TEST_P(PoolTest, BuildsTheRequestedNumberOfStates) {
  const Built& b = PoolFor(GetParam());
  ASSERT_TRUE(b.ok) << b.error;
  EXPECT_EQ(b.pool.robot, GetParam());
  EXPECT_EQ(b.pool.nq, b.world->model()->nq);
  EXPECT_EQ(b.pool.nv, b.world->model()->nv);
  ASSERT_EQ(b.pool.states.size(), 3u);
  for (const State& s : b.pool.states) {
    EXPECT_EQ(s.time, 0);
    EXPECT_EQ(s.qpos.size(), static_cast<size_t>(b.pool.nq));
    EXPECT_EQ(s.qvel.size(), static_cast<size_t>(b.pool.nv));
  }
}

TEST_P(PoolTest, EveryStateIsBalancedWhenRestored) {
  const Built& b = PoolFor(GetParam());
  ASSERT_TRUE(b.ok) << b.error;
  Simulation sim(*b.world);
  for (size_t i = 0; i < b.pool.states.size(); ++i) {
    sim.Reset(b.pool.states[i]);
    const BalanceCheck check = CheckBalanced(sim);
    EXPECT_TRUE(check.balanced) << "state " << i << ": " << check.reason;
    EXPECT_LT(check.max_speed, 0.05) << i;
    EXPECT_GT(check.com_margin, 0.01) << i;
  }
}

TEST_P(PoolTest, StatesDiffer) {
  const Built& b = PoolFor(GetParam());
  ASSERT_TRUE(b.ok) << b.error;
  const auto& s = b.pool.states;
  ASSERT_EQ(s.size(), 3u);
  for (size_t i = 0; i < s.size(); ++i) {
    for (size_t j = i + 1; j < s.size(); ++j) {
      double diff = 0;
      for (size_t k = 0; k < s[i].qpos.size(); ++k) diff = std::max(diff, std::abs(s[i].qpos[k] - s[j].qpos[k]));
      EXPECT_GT(diff, 1e-3) << "states " << i << " and " << j;
    }
  }
}

TEST_P(PoolTest, StandingFromEachStateHoldsTheHeight) {
  const Built& b = PoolFor(GetParam());
  ASSERT_TRUE(b.ok) << b.error;
  Simulation sim(*b.world);
  for (size_t i = 0; i < b.pool.states.size(); ++i) {
    sim.Reset(b.pool.states[i]);
    const test::StandStats stats = test::RunStanding(sim, 2.0);
    EXPECT_FALSE(stats.unstable) << i;
    EXPECT_LT(stats.max_height_error, 0.03) << "state " << i;
    EXPECT_LT(stats.max_tilt, 0.15) << "state " << i;
  }
}

TEST_P(PoolTest, SaveAndLoadRoundTripExactly) {
  const Built& b = PoolFor(GetParam());
  ASSERT_TRUE(b.ok) << b.error;
  test::TempDir dir;
  const std::string path = dir / "pool.json";
  std::string error;
  ASSERT_TRUE(SavePool(b.pool, path, &error)) << error;
  StatePool loaded;
  ASSERT_TRUE(LoadPool(path, &loaded, &error)) << error;
  EXPECT_EQ(loaded.robot, b.pool.robot);
  EXPECT_EQ(loaded.nq, b.pool.nq);
  EXPECT_EQ(loaded.nv, b.pool.nv);
  ASSERT_EQ(loaded.states.size(), b.pool.states.size());
  for (size_t i = 0; i < loaded.states.size(); ++i) {
    EXPECT_EQ(loaded.states[i].qpos, b.pool.states[i].qpos) << i;  // Bit-exact doubles.
    EXPECT_EQ(loaded.states[i].qvel, b.pool.states[i].qvel) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, PoolTest, ::testing::Values("rabbit", "cassie"),
                         test::StringParamName());

// A small valid pool file's text, and the checks LoadPool makes on edits of it.
class LoadPoolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    StatePool p;
    p.robot = "toy";
    p.nq = 3;
    p.nv = 2;
    p.states = {{0, {0.1, 0.2, 1.0 / 3}, {1e-300, -2}}, {0, {-5, 6, 7}, {8, 9.5}}};
    std::string error;
    ASSERT_TRUE(SavePool(p, dir_ / "good.json", &error)) << error;
    good_ = test::ReadText(dir_ / "good.json");
  }

  std::string LoadError(const std::string& text) {
    const std::string path = dir_ / "bad.json";
    test::WriteText(path, text);
    StatePool pool;
    pool.robot = "unchanged";
    std::string error;
    EXPECT_FALSE(LoadPool(path, &pool, &error));
    EXPECT_EQ(pool.robot, "unchanged");
    EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    return error;
  }

  static void Replace(std::string* text, const std::string& from, const std::string& to) {
    const size_t at = text->find(from);
    ASSERT_NE(at, std::string::npos) << from << " not in\n" << *text;
    text->replace(at, from.size(), to);
  }

  test::TempDir dir_;
  std::string good_;
};

TEST_F(LoadPoolTest, GoodFileLoads) {
  StatePool pool;
  std::string error;
  ASSERT_TRUE(LoadPool(dir_ / "good.json", &pool, &error)) << error;
  EXPECT_EQ(pool.robot, "toy");
  ASSERT_EQ(pool.states.size(), 2u);
  EXPECT_EQ(pool.states[0].qpos[2], 1.0 / 3);
  EXPECT_EQ(pool.states[0].qvel[0], 1e-300);
}

TEST_F(LoadPoolTest, RejectsTruncatedFile) {
  const std::string error = LoadError(good_.substr(0, good_.size() / 2));
  EXPECT_NE(error.find("not valid JSON"), std::string::npos) << error;
}

TEST_F(LoadPoolTest, RejectsWrongFormat) {
  const std::string error = LoadError("{\"format\": \"something-else\", \"version\": 1}");
  EXPECT_NE(error.find("not a cascade pool file"), std::string::npos) << error;
  const std::string error2 = LoadError("[1, 2, 3]");
  EXPECT_FALSE(error2.empty());
}

TEST_F(LoadPoolTest, RejectsWrongVersion) {
  std::string text = good_;
  Replace(&text, "\"version\": 1", "\"version\": 7");
  EXPECT_NE(LoadError(text).find("unsupported pool version 7"), std::string::npos);
}

TEST_F(LoadPoolTest, RejectsStateOfTheWrongSize) {
  std::string text = good_;
  Replace(&text, "\"nq\": 3", "\"nq\": 4");
  const std::string error = LoadError(text);
  EXPECT_NE(error.find("state 0 has the wrong size"), std::string::npos) << error;
}

TEST_F(LoadPoolTest, RejectsMissingFieldsAndEmptyPool) {
  std::string text = good_;
  Replace(&text, "\"robot\"", "\"robut\"");
  EXPECT_NE(LoadError(text).find("malformed pool file"), std::string::npos);
  const std::string empty = "{\"format\": \"cascade-pool\", \"version\": 1, \"robot\": \"x\", \"nq\": 1, \"nv\": 1, \"states\": []}";
  EXPECT_NE(LoadError(empty).find("no states"), std::string::npos);
}

TEST_F(LoadPoolTest, RejectsMissingFile) {
  StatePool pool;
  std::string error;
  EXPECT_FALSE(LoadPool(dir_ / "missing.json", &pool, &error));
  EXPECT_NE(error.find(dir_ / "missing.json"), std::string::npos) << error;
}

TEST(SavePoolTest, FailsNamingTheFileInAMissingFolder) {
  test::TempDir dir;
  StatePool p;
  p.robot = "toy";
  std::string error;
  const std::string path = dir / "nowhere/pool.json";
  EXPECT_FALSE(SavePool(p, path, &error));
  EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << error;
}

}  // namespace
}  // namespace cascade::rollout
