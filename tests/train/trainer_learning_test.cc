// Integration test of the whole training loop: a short Rabbit run with Table 3's ES
// settings must raise the mean return clearly. Label `slow` (about 10 s on 2 cores).
#include <gtest/gtest.h>

#include <algorithm>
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
  // Table 3 settings (population 24, sigma 0.1, learning rate 0.01, Adam, antithetic,
  // centred ranks) on 4000-step (2 s) episodes, 30 updates, seed 1. Measured with this
  // seed (the run is bitwise reproducible, whatever the thread count):
  //   return_mean, mean of updates 1-3:   -432
  //   return_mean, mean of updates 28-30:  -20   (+411)
  //   eval_return of theta: -681 after update 1, -34 after update 30 (+647)
  // (random initial weights, the default init).
  // 30 updates take about 5-15 s of wall time on 2 cores.
  TrainConfig config;
  config.robot = test::RobotDir("rabbit");
  config.updates = 30;
  config.threads = 2;
  config.episode.steps = 4000;
  config.pool.count = 4;
  test::TempDir dir;
  std::string error;
  std::unique_ptr<Trainer> t =
      Trainer::Create(dir / "run", config, test::LoadAsset("rabbit"), "cascade train (learning test)", &error);
  ASSERT_NE(t, nullptr) << error;
  std::vector<double> mean, eval;
  ASSERT_TRUE(t->RunUpdates(t->remaining_updates(),
                            [&](const UpdateRow& r) {
                              mean.push_back(r.return_mean);
                              eval.push_back(r.eval_return);
                            },
                            nullptr, &error))
      << error;
  ASSERT_EQ(mean.size(), 30u);
  const double first = Mean(mean, 0, 3);
  const double last = Mean(mean, mean.size() - 3, mean.size());
  RecordProperty("first3_return_mean", std::to_string(first));
  RecordProperty("last3_return_mean", std::to_string(last));
  RecordProperty("eval_first", std::to_string(eval.front()));
  RecordProperty("eval_last", std::to_string(eval.back()));
  // Half the observed gain: robust to small numeric differences between machines.
  EXPECT_GT(last, first + 200) << "first 3 updates " << first << ", last 3 " << last;
  EXPECT_GT(eval.back(), eval.front() + 400) << "eval after update 1 " << eval.front() << ", after 30 " << eval.back();
  EXPECT_EQ(t->best_eval_return(), *std::max_element(eval.begin(), eval.end()));
  EXPECT_GT(t->wall_seconds(), 0);
}

}  // namespace
}  // namespace cascade::train
