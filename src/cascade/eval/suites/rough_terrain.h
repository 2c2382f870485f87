// Rough terrain (Fig. 14): walking blind over height fields of growing amplitude.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cascade/eval/batch.h"
#include "cascade/eval/suite.h"
#include "cascade/eval/suites/terrain.h"

namespace cascade::eval {

struct RoughSuiteOptions {
  /// Peak height deviation (m); 0 is flat ground, the reference the others compare with.
  std::vector<double> amplitudes = {0, 0.01, 0.02, 0.03, 0.05};
  double wavelength = 0.6;  ///< Bump spacing (m).
  uint64_t seed = 3;        ///< Fixes the bumps (the same for every amplitude).
  double vx = 0.3, vy = 0;  ///< Constant command (m/s), unless `command` is given.
  double duration = 20;     ///< s per terrain.
  std::vector<CommandKeyframe> command;
};

struct RoughSuiteResult {
  RoughSuiteOptions options;
  std::vector<TerrainRun> runs;  ///< In option order.
  int survived = 0;
};

bool ValidateRoughSuite(const RoughSuiteOptions& options, std::string* error);
std::vector<Scenario> RoughSuiteScenarios(const RoughSuiteOptions& options);
RoughSuiteResult CollectRoughSuite(const RoughSuiteOptions& options, const std::vector<EvalResult>& runs);
bool RunRoughSuite(const robot::RobotAsset& robot, const policy::Policy& policy, const RoughSuiteOptions& options,
                   const BatchOptions& batch, RoughSuiteResult* out, std::string* error);

/// The report's suite: flat and 4 amplitudes up to 5 cm; flat, 2 and 5 cm of 6 s when quick.
class RoughTerrainSuite : public SuiteOf<RoughSuiteOptions, RoughSuiteResult> {
 public:
  explicit RoughTerrainSuite(const SuiteSettings& settings);

  std::string folder() const override { return "rough_terrain"; }
  std::string anchor() const override { return "rough"; }
  std::string title() const override { return "Rough terrain (Fig. 14)"; }
  bool Prepare(std::string* error) override { return ValidateRoughSuite(options_, error); }
  std::string Plan() const override;
  std::vector<Scenario> Scenarios() const override { return RoughSuiteScenarios(options_); }
  void Collect(std::vector<EvalResult> runs) override { result_ = CollectRoughSuite(options_, runs); }
  std::string Glance() const override;
  nlohmann::ordered_json Json() const override;
  bool WriteFiles(const SuiteFolder& folder) const override;
  void Section(const SuiteFiles& files, Page* page) const override;
};

}  // namespace cascade::eval
