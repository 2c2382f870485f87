// The learning curve (Fig. 6): a training run's progress.csv, read and plotted. It runs no
// simulation; the report shows it when the policy's training progress is found.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "cascade/eval/suite.h"

namespace cascade::eval {

/// A training run's progress.csv (train/trainer.h): the columns a learning curve needs,
/// one entry per update row. Other columns are ignored.
struct LearningCurve {
  std::string path;
  std::vector<double> update;
  std::vector<double> episodes;
  std::vector<double> sim_steps;
  std::vector<double> wall_seconds;
  std::vector<double> return_mean, return_max, return_min;
  std::vector<double> eval_return;  ///< NaN for updates without evaluation.
};

/// Reads a progress.csv. Fails with "FILE: problem" or "FILE:LINE: problem" when the file
/// is missing, empty, lacks a column (update, episodes, sim_steps, wall_seconds,
/// return_mean, return_max, return_min, eval_return), has a row with the wrong number of
/// fields or a field that is not a number ("nan" is one), or updates that do not increase.
bool ReadLearningCurve(const std::string& path, LearningCurve* out, std::string* error);

/// Where the training progress of the policy file `policy_path` is: the file its metadata
/// names under "progress" (relative to the policy's folder), else `<stem>_progress.csv`
/// next to it (policies/rabbit.json -> policies/rabbit_progress.csv), else progress.csv in
/// the same folder when that is a training run folder (best.json, latest.json). Empty
/// when none exists; `*searched` then lists where it looked.
std::string FindProgressCsv(const std::string& policy_path, std::string* searched);

/// The headline numbers of a learning curve.
struct LearningCurveSummary {
  int updates = 0;
  double episodes = 0, sim_steps = 0, wall_seconds = 0;  ///< At the last update.
  double best_eval_return = NAN;
  double best_eval_update = NAN;
  double final_return_mean = NAN;
};
LearningCurveSummary SummarizeLearningCurve(const LearningCurve& curve);

/// The report's suite. The progress.csv is SuiteSettings::progress_csv when given (an
/// error when it cannot be read), else FindProgressCsv of the policy (a note when there is
/// none or it cannot be read: the report goes on without the curve).
class LearningCurveSuite : public Suite {
 public:
  explicit LearningCurveSuite(const SuiteSettings& settings);

  bool have_curve() const { return have_curve_; }
  const LearningCurve& curve() const { return curve_; }
  /// Why there is no curve, or a warning about it.
  const std::string& note() const { return note_; }
  /// Leaves the report without the curve, saying why.
  void Skip(const std::string& note);

  std::string folder() const override { return "learning_curve"; }
  std::string anchor() const override { return "curve"; }
  std::string title() const override { return "Learning curve (Fig. 6)"; }
  bool Prepare(std::string* error) override;
  std::string Plan() const override;
  void Collect(std::vector<EvalResult> /*runs*/) override {}
  std::string Glance() const override;
  nlohmann::ordered_json Json() const override;
  bool WriteFiles(const SuiteFolder& folder) const override;
  void Section(const SuiteFiles& files, Page* page) const override;

 private:
  std::string policy_path_, progress_csv_, robot_;
  bool have_curve_ = false;
  LearningCurve curve_;
  std::string note_;
};

}  // namespace cascade::eval
