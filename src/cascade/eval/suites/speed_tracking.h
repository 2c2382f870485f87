// Speed tracking (Fig. 7): the robot follows a command profile of fast changes of v_x and
// v_y; the report plots the commanded, running-average and per-step velocities.
#pragma once

#include <cmath>
#include <string>

#include "cascade/eval/batch.h"
#include "cascade/eval/suite.h"

namespace cascade::eval {

struct SpeedTrackingOptions {
  std::string scenario = "speed_profile";  ///< Built-in name or scenario file (FindScenario).
  /// Cut the scenario to this many seconds (keyframes after it dropped); 0: whole.
  double max_duration = 0;
};

struct SpeedTrackingResult {
  EvalResult run;        ///< The whole run (time series kept), for the Fig. 7 plot.
  double vx_rmse = NAN;  ///< Per-step average against the command after the first 2 s (m/s).
  double vy_rmse = NAN;
};

/// The scenario of the speed-tracking run; false with FindScenario's error.
bool SpeedTrackingScenario(const SpeedTrackingOptions& options, Scenario* out, std::string* error);
SpeedTrackingResult CollectSpeedTracking(EvalResult run);
bool RunSpeedTracking(const robot::RobotAsset& robot, const policy::Policy& policy, const SpeedTrackingOptions& options,
                      const BatchOptions& batch, SpeedTrackingResult* out, std::string* error);

/// The report's suite: the whole profile, or its first 12 s when quick.
class SpeedTrackingSuite : public SuiteOf<SpeedTrackingOptions, SpeedTrackingResult> {
 public:
  explicit SpeedTrackingSuite(const SuiteSettings& settings);

  std::string folder() const override { return "speed_tracking"; }
  std::string anchor() const override { return "speed"; }
  std::string title() const override { return "Speed tracking (Fig. 7)"; }
  bool Prepare(std::string* error) override;
  std::string Plan() const override;
  std::vector<Scenario> Scenarios() const override { return {scenario_}; }
  bool KeepsTimeSeries(size_t /*index*/) const override { return true; }
  void Collect(std::vector<EvalResult> runs) override;
  std::string Glance() const override;
  nlohmann::ordered_json Json() const override;
  bool WriteFiles(const SuiteFolder& folder) const override;
  void Section(const SuiteFiles& files, Page* page) const override;

 private:
  Scenario scenario_;
};

}  // namespace cascade::eval
