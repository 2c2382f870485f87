// The step-level MDP in C++: a policy's own actions, given step by step from outside,
// reproduce the trainer's episode bit for bit, on any thread count; other actions do not;
// bad options are refused with one line.
#include "cascade/train/step_envs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cascade/control/motion_policy.h"
#include "support/robots.h"

namespace cascade::train {
namespace {

struct Rabbit {
  Rabbit() : asset(test::LoadAsset("rabbit")) {
    std::string error;
    EXPECT_TRUE(control::LoadPolicyForRobot(std::string(CASCADE_TEST_POLICIES_DIR) + "/rabbit.json", asset.description,
                                            &policy, &error))
        << error;
  }
  std::unique_ptr<StepEnvs> Make(int count, int threads) {
    StepEnvOptions o = DefaultStepEnvOptions(asset.description);
    o.count = count;
    o.threads = threads;
    o.episode.steps = 1500;
    o.pool.count = 3;
    std::string error;
    std::unique_ptr<StepEnvs> envs = StepEnvs::Create(asset, o, &error);
    EXPECT_TRUE(envs) << error;
    return envs;
  }
  // Steps every environment with the policy's own plans until all have ended; returns the returns.
  std::vector<double> Walk(StepEnvs& envs, const std::vector<uint64_t>& seeds, double shift = 0) {
    const int n = envs.count(), f = envs.observation_size(), m = envs.action_size();
    std::vector<double> obs(static_cast<size_t>(n * f)), actions(static_cast<size_t>(n * m)), rewards(n);
    std::unique_ptr<bool[]> terminated(new bool[n]), truncated(new bool[n]);
    envs.Reset(seeds.data(), obs.data());
    std::vector<double> scratch(policy.ScratchSize());
    for (int guard = 0; guard < 10000; ++guard) {
      bool all_done = true;
      for (int i = 0; i < n; ++i) all_done = all_done && envs.done(i);
      if (all_done && guard > 0) break;
      for (int i = 0; i < n; ++i) {
        policy.Evaluate(obs.data() + i * f, actions.data() + i * m, scratch.data());
        for (int k = 0; k < m; ++k) actions[i * m + k] += shift;
      }
      envs.Step(actions.data(), obs.data(), rewards.data(), terminated.get(), truncated.get());
    }
    std::vector<double> returns;
    for (int i = 0; i < n; ++i) returns.push_back(envs.episode(i).total);
    return returns;
  }
  robot::RobotAsset asset;
  policy::Policy policy;
};

TEST(StepEnvsTest, ThePolicysOwnActionsAreTheTrainersEpisode) {
  Rabbit r;
  std::unique_ptr<StepEnvs> envs = r.Make(3, 2);
  const std::vector<uint64_t> seeds = {7, 8, 9};
  const std::vector<double> returns = r.Walk(*envs, seeds);
  const std::vector<double> params = control::GetParameters(r.policy);
  for (size_t i = 0; i < seeds.size(); ++i) {
    const EpisodeResult trainer = envs->RunEpisode(params, seeds[i]);
    EXPECT_EQ(returns[i], trainer.total) << "seed " << seeds[i];
    EXPECT_NE(trainer.total, 0);
  }
  // The thread count changes nothing; other actions change the return.
  std::unique_ptr<StepEnvs> one = r.Make(3, 1);
  EXPECT_EQ(r.Walk(*one, seeds), returns);
  const std::vector<double> shifted = r.Walk(*one, seeds, 0.02);
  EXPECT_NE(shifted[0], returns[0]);
}

TEST(StepEnvsTest, BadOptionsAreRefused) {
  Rabbit r;
  StepEnvOptions o = DefaultStepEnvOptions(r.asset.description);
  std::string error;
  o.count = 0;
  EXPECT_FALSE(StepEnvs::Create(r.asset, o, &error));
  EXPECT_NE(error.find("count must be in [1, 4096]"), std::string::npos) << error;
  o.count = 1;
  o.terrain = "hills";
  EXPECT_FALSE(StepEnvs::Create(r.asset, o, &error));
  EXPECT_NE(error.find("hills"), std::string::npos) << error;
  o.terrain = "flat";
  o.pushes = {{1.0, 0.0, {1, 0, 0}, false}};
  EXPECT_FALSE(StepEnvs::Create(r.asset, o, &error));
  EXPECT_NE(error.find("push 0"), std::string::npos) << error;
}

}  // namespace
}  // namespace cascade::train
