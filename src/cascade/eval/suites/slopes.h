// Slopes (VI-B-3): walking up and down planes inclined along the walking direction.
#pragma once

#include <string>
#include <vector>

#include "cascade/eval/batch.h"
#include "cascade/eval/suite.h"
#include "cascade/eval/suites/terrain.h"

namespace cascade::eval {

struct SlopeSuiteOptions {
  /// Signed inclinations (deg): positive uphill along the walking direction, negative
  /// downhill. Default 0, then 1..11 up and 1..11 down.
  std::vector<double> degrees = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, -1, -2, -3, -4, -5, -6, -7, -8, -9, -10, -11};
  double vx = 0.3, vy = 0;  ///< Constant command (m/s), unless `command` is given.
  double duration = 20;     ///< s per slope.
  /// A command profile instead of the constant (e.g. the speed profile's keyframes).
  std::vector<CommandKeyframe> command;
};

struct SlopeSuiteResult {
  SlopeSuiteOptions options;
  std::vector<TerrainRun> runs;  ///< In option order.
  /// The steepest uphill / downhill angle (deg, unsigned) up to which every angle of the
  /// list in that direction (and 0) was walked; 0 when the first one failed.
  double max_up_deg = 0, max_down_deg = 0;
  int survived = 0;
};

bool ValidateSlopeSuite(const SlopeSuiteOptions& options, std::string* error);
std::vector<Scenario> SlopeSuiteScenarios(const SlopeSuiteOptions& options);
SlopeSuiteResult CollectSlopeSuite(const SlopeSuiteOptions& options, const std::vector<EvalResult>& runs);
bool RunSlopeSuite(const robot::RobotAsset& robot, const policy::Policy& policy, const SlopeSuiteOptions& options,
                   const BatchOptions& batch, SlopeSuiteResult* out, std::string* error);

/// The report's suite: 0 to 11 deg up and down; 0, +-5 and +-10 deg of 6 s when quick.
class SlopeSuite : public SuiteOf<SlopeSuiteOptions, SlopeSuiteResult> {
 public:
  explicit SlopeSuite(const SuiteSettings& settings);

  std::string folder() const override { return "slopes"; }
  std::string anchor() const override { return "slopes"; }
  std::string title() const override { return "Slopes (VI-B-3)"; }
  bool Prepare(std::string* error) override { return ValidateSlopeSuite(options_, error); }
  std::string Plan() const override;
  std::vector<Scenario> Scenarios() const override { return SlopeSuiteScenarios(options_); }
  void Collect(std::vector<EvalResult> runs) override { result_ = CollectSlopeSuite(options_, runs); }
  std::string Glance() const override;
  nlohmann::ordered_json Json() const override;
  bool WriteFiles(const SuiteFolder& folder) const override;
  void Section(const SuiteFiles& files, Page* page) const override;
};

}  // namespace cascade::eval
