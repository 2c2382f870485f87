// Feature selection G (III-B, V-A): the reduced state the motion policy sees.
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace cascade::control {

/// The high-level command: desired velocities in the heading frame and the heading.
struct VelocityCommand {
  double vx = 0;       ///< v_x^d, forward (m/s).
  double vy = 0;       ///< v_y^d, to the left (m/s).
  double heading = 0;  ///< q_phi^d, desired yaw (rad).
};

/// Feature layout, 3D robots (dimension 6):
///   [0] v_x^d   [1] v_y^d   [2] vbar_x   [3] vbar_y   [4] vbar_x - v_x^d   [5] vbar_y - v_y^d
/// Planar robots (dimension 3):
///   [0] v_x^d   [1] vbar_x   [2] vbar_x - v_x^d
/// vbar is the pelvis velocity averaged over the last walking step, in the heading frame.
int FeatureCount(bool planar);

/// Names of the features in layout order (for policy files).
std::vector<std::string> FeatureNames(bool planar);

/// Fills `out` (FeatureCount entries).
void BuildFeatures(bool planar, const VelocityCommand& command, double vbar_x, double vbar_y, double* out);

/// Mirrors features for the left-stance gait: lateral components change sign, so the
/// right-stance policy can plan the mirrored step.
void MirrorFeatures(bool planar, double* features);

/// A sliding-window mean of a 2D velocity, one sample per control tick. Allocation-free
/// after construction.
class WindowAverage {
 public:
  explicit WindowAverage(int window);
  /// Forgets the history and fills the window with (x, y).
  void Reset(double x, double y);
  void Add(double x, double y);
  double mean_x() const { return sum_x_ / window_; }
  double mean_y() const { return sum_y_ / window_; }

 private:
  int window_;
  int head_ = 0;
  double sum_x_ = 0, sum_y_ = 0;
  std::vector<double> xs_, ys_;
};

/// The mean of a 2D velocity over the last N completed walking steps, weighted by their
/// ticks: one value per step, held while the next step runs. A sliding window of fixed
/// length sees a step's lateral sway whenever the steps do not fill it by whole strides;
/// the average over whole steps does not (a symmetric step starts and ends on the midline).
/// Allocation-free after construction.
class StepsAverage {
 public:
  /// The most steps a robot.toml may ask to average (regulator. and reward.velocity_steps).
  static constexpr int kMaxSteps = 16;
  /// Whether `n`, read from a robot.toml as a number, is a step count: whole, 0 (off) to
  /// kMaxSteps.
  static bool IsStepCount(double n) { return n >= 0 && n <= kMaxSteps && n == std::floor(n); }

  explicit StepsAverage(int steps);
  /// Forgets the steps; the mean is (x, y) until a step completes.
  void Reset(double x, double y);
  /// A completed step: its velocity summed over its `ticks` ticks.
  void AddStep(double sum_x, double sum_y, long ticks);
  double mean_x() const { return mean_x_; }
  double mean_y() const { return mean_y_; }

 private:
  int head_ = 0, count_ = 0;
  double mean_x_ = 0, mean_y_ = 0;
  std::vector<double> sums_x_, sums_y_;
  std::vector<long> ticks_;
};

}  // namespace cascade::control
