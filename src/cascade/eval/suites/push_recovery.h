// Push recovery (Figs. 11-12): while walking at a constant command, a horizontal push of
// each direction and magnitude of a grid, each a fresh run; which ones the robot survives.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "cascade/eval/batch.h"
#include "cascade/eval/suite.h"

namespace cascade::eval {

struct PushSweepOptions {
  double vx = 0.3, vy = 0;     ///< Constant command while walking (m/s).
  double settle = 5;           ///< s walking before the push starts.
  double push_duration = 0.1;  ///< s.
  double observe = 5;          ///< s after the push ends that must pass without a fall.
  /// Directions evenly spaced in the heading frame at the push: 0 deg forward, 90 deg to
  /// the left (counterclockwise seen from above).
  int directions = 8;
  std::vector<double> magnitudes = {50, 100, 150, 200, 250, 300, 350, 400, 450, 500};  ///< N, increasing.
  std::string body;  ///< Pushed body; empty: the robot's base (pelvis).
};

/// One cell of the grid: one fresh run with one push.
struct PushCell {
  double direction_deg = 0;
  double magnitude_n = 0;
  double impulse_ns = 0;                ///< magnitude x duration (N s).
  bool survived = false;                ///< Walked to the end of the observation window.
  bool fell_before_push = false;        ///< Fell while settling: the cell says nothing about the push.
  double fall_after_push_s = NAN;       ///< Fall time after the push started; NaN when it survived.
  double vx_rmse = NAN, vy_rmse = NAN;  ///< Of the whole run (m/s).
};

struct PushSweepResult {
  PushSweepOptions options;
  std::vector<double> directions_deg;
  std::vector<std::vector<PushCell>> cells;  ///< [direction][magnitude], in option order.
  Summary baseline;                          ///< The same walk with no push.
  std::string body;                          ///< The body pushed (the base's name by default).
  /// Per direction: the largest impulse survived (N s; 0 when none), and the largest
  /// impulse below which every magnitude of the grid survived (the robust limit; 0 when
  /// the smallest failed). They differ when survival is not monotonic in the force.
  std::vector<double> max_survived_impulse_ns;
  std::vector<double> robust_impulse_ns;
  int survived = 0;  ///< Cells that survived.
  int cells_total = 0;
};

/// "forward", "forward-left", "left", ... for multiples of 45 deg; else "NNN deg".
std::string DirectionName(double direction_deg);

/// Checks the options (one line naming the field on failure).
bool ValidatePushSweep(const PushSweepOptions& options, std::string* error);
/// The baseline (index 0) and then one run per cell, direction-major.
std::vector<Scenario> PushSweepScenarios(const PushSweepOptions& options);
/// `runs` as PushSweepScenarios ordered them.
PushSweepResult CollectPushSweep(const PushSweepOptions& options, const std::vector<EvalResult>& runs);
bool RunPushSweep(const robot::RobotAsset& robot, const policy::Policy& policy, const PushSweepOptions& options,
                  const BatchOptions& batch, PushSweepResult* out, std::string* error);

/// The report's suite: 8 directions x 10 forces of 0.1 s; 3 forces and shorter walks when quick.
class PushRecoverySuite : public SuiteOf<PushSweepOptions, PushSweepResult> {
 public:
  explicit PushRecoverySuite(const SuiteSettings& settings);

  std::string folder() const override { return "push_recovery"; }
  std::string anchor() const override { return "push"; }
  std::string title() const override { return "Push recovery (Figs. 11-12)"; }
  bool Prepare(std::string* error) override { return ValidatePushSweep(options_, error); }
  std::string Plan() const override;
  std::vector<Scenario> Scenarios() const override { return PushSweepScenarios(options_); }
  void Collect(std::vector<EvalResult> runs) override { result_ = CollectPushSweep(options_, runs); }
  std::string Glance() const override;
  nlohmann::ordered_json Json() const override;
  bool WriteFiles(const SuiteFolder& folder) const override;
  void Section(const SuiteFiles& files, Page* page) const override;
};

}  // namespace cascade::eval
