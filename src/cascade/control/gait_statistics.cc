#include "cascade/control/gait_statistics.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cascade::control {

double GaitStats::Fraction(StepEnd end) const {
  return steps > 0 ? static_cast<double>(ended_by[static_cast<size_t>(end)]) / static_cast<double>(steps) : 0.0;
}

std::string DescribeGait(const GaitStats& g) {
  const std::string hold =
      g.ended_by[static_cast<size_t>(StepEnd::kMinPhase)] > 0
          ? fmt::format(" (held {:.3f} s after touchdown on average)", g.mean_guard_hold_s)
          : std::string();
  return fmt::format("{} steps: {:.0f}% ended by the ground reaction, {:.0f}% by the min_phase guard{}, {:.0f}% by "
                     "max_phase; mean step {:.3f} s, median swing clearance {:.3f} m, mean pelvis height {:.3f} m",
                     g.steps, 100 * g.Fraction(StepEnd::kGround), 100 * g.Fraction(StepEnd::kMinPhase), hold,
                     100 * g.Fraction(StepEnd::kMaxPhase), g.mean_step_duration_s, g.median_swing_clearance_m,
                     g.mean_pelvis_height_m);
}

void GaitStatistics::Reset(const Measurements& m, double ground_left, double ground_right) {
  rest_height_ = 0.5 * (m.foot[robot::kLeft].position[2] - ground_left + m.foot[robot::kRight].position[2] - ground_right);
  step_peak_ = -std::numeric_limits<double>::infinity();
  step_open_ = false;
  ticks_ = 0;
  height_sum_ = 0;
  duration_sum_ = 0;
  hold_sum_ = 0;
  stats_ = GaitStats{};
  peaks_.clear();
}

void GaitStatistics::Tick(const ControllerStatus& status, const Measurements& m, double ground_base,
                          double ground_swing) {
  ++ticks_;
  height_sum_ += m.base_position[2] - ground_base;
  if (status.switched && status.steps > 1) {
    // The step that just ended (the first switch, at Reset, ends none).
    ++stats_.steps;
    ++stats_.ended_by[static_cast<size_t>(status.last_step_end)];
    duration_sum_ += status.last_step_duration;
    hold_sum_ += status.last_step_guard_hold;
    if (step_open_) peaks_.push_back(step_peak_);
    step_peak_ = -std::numeric_limits<double>::infinity();
  }
  step_open_ = true;
  const robot::Side swing = status.stance == robot::kRight ? robot::kLeft : robot::kRight;
  step_peak_ = std::max(step_peak_, m.foot[swing].position[2] - ground_swing - rest_height_);
}

GaitStats GaitStatistics::Result() const {
  GaitStats s = stats_;
  s.mean_step_duration_s = s.steps > 0 ? duration_sum_ / static_cast<double>(s.steps) : 0.0;
  const long held = s.ended_by[static_cast<size_t>(StepEnd::kMinPhase)];
  s.mean_guard_hold_s = held > 0 ? hold_sum_ / static_cast<double>(held) : 0.0;
  s.mean_pelvis_height_m = ticks_ > 0 ? height_sum_ / static_cast<double>(ticks_) : 0.0;
  if (peaks_.empty()) {
    s.median_swing_clearance_m = std::numeric_limits<double>::quiet_NaN();
  } else {
    std::vector<double> sorted = peaks_;
    std::sort(sorted.begin(), sorted.end());
    const size_t n = sorted.size();
    s.median_swing_clearance_m = n % 2 == 1 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  }
  return s;
}

}  // namespace cascade::control
