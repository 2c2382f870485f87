// How the cascade controller walks, beyond how well it tracks: what ended each step (the
// ground reaction or a guard, III-C), how long steps last, how high the swing foot rises
// and how high the pelvis rides. `cascade run`, `cascade eval` and the report's command
// grid print these, so a gait whose timing is set by a safety limit shows as such.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "cascade/control/cascade_controller.h"

namespace cascade::control {

/// The gait of one run.
struct GaitStats {
  long steps = 0;                              ///< Completed steps.
  std::array<long, kStepEndKinds> ended_by{};  ///< Completed steps by StepEnd.
  double mean_step_duration_s = 0;             ///< Over the completed steps (0 when none).
  /// Over the steps the min_phase guard ended: how long it held them after the swing
  /// foot's touchdown (ControllerStatus::last_step_guard_hold; 0 when it ended none).
  double mean_guard_hold_s = 0;
  /// Median over the completed steps of the swing foot's highest point above the ground
  /// under it, less the foot's height there when standing (m); NaN when no step completed.
  double median_swing_clearance_m = 0;
  double mean_pelvis_height_m = 0;  ///< Base height above the ground under it, over every tick (m).
  /// Fraction of the completed steps ended by `end` (0 when none completed).
  double Fraction(StepEnd end) const;
  /// Fraction ended by either guard.
  double GuardFraction() const { return Fraction(StepEnd::kMinPhase) + Fraction(StepEnd::kMaxPhase); }
};

/// One line: "100 steps: 3% ended by the ground reaction, 97% by the min_phase guard (held
/// 0.006 s after touchdown on average), 0% by max_phase; mean step 0.200 s, median swing clearance 0.052 m, mean pelvis height 0.975 m".
std::string DescribeGait(const GaitStats& gait);

/// Accumulates GaitStats tick by tick. Reset once at the start of a run, then Tick after
/// every CascadeController::Compute.
class GaitStatistics {
 public:
  /// `m` is the standing state the run starts from; `ground_left` / `ground_right` the
  /// ground heights under the feet there (their rest height above it is the zero of the
  /// clearance).
  void Reset(const Measurements& m, double ground_left, double ground_right);
  /// `ground_base` and `ground_swing` are the ground heights under the base and under the
  /// current swing foot (the foot that is not status.stance).
  void Tick(const ControllerStatus& status, const Measurements& m, double ground_base, double ground_swing);
  GaitStats Result() const;

 private:
  double rest_height_ = 0;
  double step_peak_ = 0;
  bool step_open_ = false;  // A step has started since Reset (the first one's peak counts).
  long ticks_ = 0;
  double height_sum_ = 0;
  double duration_sum_ = 0;
  double hold_sum_ = 0;
  GaitStats stats_;
  std::vector<double> peaks_;
};

}  // namespace cascade::control
