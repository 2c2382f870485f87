// Limit cycles (Fig. 8): walking at a constant command, every actuated joint's orbit in
// the (q, qdot) plane, and a Poincare section of it. The report's video records this walk.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "cascade/eval/suite.h"

namespace cascade::eval {

struct LimitCycleOptions {
  double vx = 0.3, vy = 0;  ///< Constant command, heading frame (m/s).
  double duration = 20;     ///< s.
  double skip = 2;          ///< The first seconds (start-up transient) are left out of the portraits.
};

/// One actuated joint's orbit in the (q, qdot) plane after the skipped start.
struct JointCycle {
  std::string joint;
  double q_min = NAN, q_max = NAN;    ///< rad.
  double qd_min = NAN, qd_max = NAN;  ///< rad/s.
  /// Poincare section in the middle of every right-stance step: the standard deviation of
  /// q (rad) and of qdot (rad/s) there. Near zero for a converged limit cycle.
  double section_q_std = NAN, section_qd_std = NAN;
};

struct LimitCycleResult {
  EvalResult run;  ///< The whole run (time series with joint velocities).
  double skip_s = 0;
  int section_crossings = 0;       ///< Complete right-stance steps after the skip.
  std::vector<JointCycle> joints;  ///< In actuator (MuJoCo) order.
};

/// Checks the options (one line naming the field on failure).
bool ValidateLimitCycle(const LimitCycleOptions& options, std::string* error);
Scenario LimitCycleScenario(const LimitCycleOptions& options);
LimitCycleResult CollectLimitCycle(const LimitCycleOptions& options, EvalResult run);
/// One run on the calling thread; `eval` may carry an observer (e.g. a video recorder).
bool RunLimitCycle(const robot::RobotAsset& robot, const policy::Policy& policy, const LimitCycleOptions& options,
                   const EvalOptions& eval, LimitCycleResult* out, std::string* error);
/// The largest Poincare spread of q over the joints (rad); NaN when none was measured.
double WorstSectionSpread(const LimitCycleResult& cycle);

/// The report's suite, watched: the report's observer (the walk video) sees its run.
class LimitCycleSuite : public SuiteOf<LimitCycleOptions, LimitCycleResult> {
 public:
  explicit LimitCycleSuite(const SuiteSettings& settings);

  std::string folder() const override { return "limit_cycle"; }
  std::string anchor() const override { return "cycle"; }
  std::string title() const override { return "Limit cycles (Fig. 8)"; }
  bool Prepare(std::string* error) override { return ValidateLimitCycle(options_, error); }
  std::string Plan() const override;
  std::vector<Scenario> Scenarios() const override { return {LimitCycleScenario(options_)}; }
  bool watched() const override { return true; }
  bool KeepsTimeSeries(size_t /*index*/) const override { return true; }
  void Collect(std::vector<EvalResult> runs) override;
  std::string Glance() const override;
  nlohmann::ordered_json Json() const override;
  bool WriteFiles(const SuiteFolder& folder) const override;
  void Section(const SuiteFiles& files, Page* page) const override;
  std::string VideoCaption() const override;
};

}  // namespace cascade::eval
