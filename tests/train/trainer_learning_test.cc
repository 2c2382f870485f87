// Integration tests of the whole training loop: a short Rabbit run of its shipped recipe
// must raise the mean return clearly, and the first updates of the from-scratch defaults
// on Cassie its evaluation return. Label `slow` (each under a minute on 2 cores).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "cascade/train/trainer.h"
#include "support/robots.h"
#include "support/test_support.h"

namespace cascade::train {
namespace {

double Mean(const std::vector<double>& v, size_t begin, size_t end) {
  return std::accumulate(v.begin() + static_cast<long>(begin), v.begin() + static_cast<long>(end), 0.0) /
         static_cast<double>(end - begin);
}

TEST(TrainerLearningTest, RabbitMeanReturnRises) {
  // The first 90 updates of the shipped Rabbit recipe (policies/rabbit_train.toml: Table 3
  // ES, seed 1, 10000-step episodes, v_x^d in [0.1, 0.9], 8 stratified evaluation episodes
  // every 2nd update). Measured with this seed (the run is bitwise reproducible, whatever
  // the thread count; these are the first rows of policies/rabbit_progress.csv):
  //   return_mean, mean of updates 1-3:    -33
  //   return_mean, mean of updates 88-90: 1072   (+1105)
  //   eval_return of theta: 162 after update 2, 980 after update 90 (+818)
  // About 45 s of wall time on 2 idle cores.
  TrainConfig config;
  std::string error;
  ASSERT_TRUE(ReadConfigFile(std::string(CASCADE_TEST_POLICIES_DIR) + "/rabbit_train.toml", &config, &error)) << error;
  config.robot = test::RobotDir("rabbit");
  config.updates = 90;
  config.threads = 2;
  test::TempDir dir;
  std::unique_ptr<Trainer> t =
      Trainer::Create(dir / "run", config, test::LoadAsset("rabbit"), "cascade train (learning test)", &error);
  ASSERT_NE(t, nullptr) << error;
  std::vector<double> mean, eval;
  ASSERT_TRUE(t->RunUpdates(t->remaining_updates(),
                            [&](const UpdateRow& r) {
                              mean.push_back(r.return_mean);
                              if (!std::isnan(r.eval_return)) eval.push_back(r.eval_return);
                            },
                            nullptr, &error))
      << error;
  ASSERT_EQ(mean.size(), 90u);
  ASSERT_EQ(eval.size(), 45u);
  const double first = Mean(mean, 0, 3);
  const double last = Mean(mean, mean.size() - 3, mean.size());
  RecordProperty("first3_return_mean", std::to_string(first));
  RecordProperty("last3_return_mean", std::to_string(last));
  RecordProperty("eval_first", std::to_string(eval.front()));
  RecordProperty("eval_last", std::to_string(eval.back()));
  // Half the observed gain: robust to small numeric differences between machines.
  EXPECT_GT(last, first + 550) << "first 3 updates " << first << ", last 3 " << last;
  EXPECT_GT(eval.back(), eval.front() + 400) << "eval after update 2 " << eval.front() << ", after 90 " << eval.back();
  EXPECT_EQ(t->best_eval_return(), *std::max_element(eval.begin(), eval.end()));
  EXPECT_GT(t->wall_seconds(), 0);
}


TEST(TrainerLearningTest, CassieFromScratchEvaluationRises) {
  // The first 24 updates of the whole network's ES from scratch on Cassie, without the
  // gait search (TrainConfig{}: policies/cassie_train.toml's recipe; random initial weights,
  // mid-range plans, no gait prior; seed 1). Measured with this
  // seed (the first rows of runs/cassie-scratch-1, bit for bit whatever the thread count):
  //   eval_return of theta: 893 after update 2, 961 after update 24 (+68)
  // The rise is small this early (the run walks after ~1000 updates) but the evaluation
  // episodes are fixed, so it is a deterministic number, not noise. About 30 s on 2 idle
  // cores.
  TrainConfig config;
  config.robot = test::RobotDir("cassie");
  config.updates = 24;
  config.threads = 2;
  std::string error;
  test::TempDir dir;
  std::unique_ptr<Trainer> t =
      Trainer::Create(dir / "run", config, test::LoadAsset("cassie"), "cascade train (learning test)", &error);
  ASSERT_NE(t, nullptr) << error;
  std::vector<double> eval;
  ASSERT_TRUE(t->RunUpdates(t->remaining_updates(),
                            [&](const UpdateRow& r) {
                              if (!std::isnan(r.eval_return)) eval.push_back(r.eval_return);
                            },
                            nullptr, &error))
      << error;
  ASSERT_EQ(eval.size(), 12u);
  RecordProperty("eval_first", std::to_string(eval.front()));
  RecordProperty("eval_last", std::to_string(eval.back()));
  // Half the observed gain.
  EXPECT_GT(eval.back(), eval.front() + 34) << "eval after update 2 " << eval.front() << ", after 24 " << eval.back();
  EXPECT_EQ(t->best_eval_return(), *std::max_element(eval.begin(), eval.end()));
}

TEST(TrainerLearningTest, CassieDefaultGaitSearchScoreRises) {
  // The first 10 updates of `cascade train --robot cassie` (RobotTrainDefaults: the gait
  // search, its candidates scored in steps survived plus steps within (27), of 20,000).
  // Measured with seed 1 (the first rows of a run of these defaults, bit for bit whatever
  // the thread count):
  //   return_mean, mean of updates 1-2:  4,125
  //   return_mean, mean of updates 9-10: 8,037   (+3,912)
  // About 40 s on 2 idle cores.
  robot::RobotAsset asset = test::LoadAsset("cassie");
  TrainConfig config = RobotTrainDefaults(asset.description);
  config.robot = test::RobotDir("cassie");
  config.updates = 10;
  config.threads = 2;
  ASSERT_GT(config.gait_search.updates, config.updates);
  std::string error;
  test::TempDir dir;
  std::unique_ptr<Trainer> t = Trainer::Create(dir / "run", config, asset, "cascade train (learning test)", &error);
  ASSERT_NE(t, nullptr) << error;
  std::vector<double> mean;
  ASSERT_TRUE(t->RunUpdates(t->remaining_updates(),
                            [&](const UpdateRow& r) {
                              EXPECT_TRUE(r.gait_search) << r.update;
                              mean.push_back(r.return_mean);
                            },
                            nullptr, &error))
      << error;
  ASSERT_EQ(mean.size(), 10u);
  const double first = Mean(mean, 0, 2);
  const double last = Mean(mean, 8, 10);
  RecordProperty("first2_score_mean", std::to_string(first));
  RecordProperty("last2_score_mean", std::to_string(last));
  // Half the observed gain.
  EXPECT_GT(last, first + 1950) << "updates 1-2 " << first << ", 9-10 " << last;
}

}  // namespace
}  // namespace cascade::train
