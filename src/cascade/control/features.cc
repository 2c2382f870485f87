#include "cascade/control/features.h"

#include <algorithm>
#include <string>

namespace cascade::control {

int FeatureCount(bool planar) { return planar ? 3 : 6; }

std::vector<std::string> FeatureNames(bool planar) {
  if (planar) return {"vx_cmd", "vx_avg", "vx_err"};
  return {"vx_cmd", "vy_cmd", "vx_avg", "vy_avg", "vx_err", "vy_err"};
}

void BuildFeatures(bool planar, const VelocityCommand& c, double vbar_x, double vbar_y, double* out) {
  if (planar) {
    out[0] = c.vx;
    out[1] = vbar_x;
    out[2] = vbar_x - c.vx;
    return;
  }
  out[0] = c.vx;
  out[1] = c.vy;
  out[2] = vbar_x;
  out[3] = vbar_y;
  out[4] = vbar_x - c.vx;
  out[5] = vbar_y - c.vy;
}

void MirrorFeatures(bool planar, double* f) {
  if (planar) return;
  f[1] = -f[1];
  f[3] = -f[3];
  f[5] = -f[5];
}

WindowAverage::WindowAverage(int window) : window_(std::max(window, 1)), xs_(window_), ys_(window_) {}

void WindowAverage::Reset(double x, double y) {
  std::fill(xs_.begin(), xs_.end(), x);
  std::fill(ys_.begin(), ys_.end(), y);
  sum_x_ = x * window_;
  sum_y_ = y * window_;
  head_ = 0;
}

void WindowAverage::Add(double x, double y) {
  sum_x_ += x - xs_[head_];
  sum_y_ += y - ys_[head_];
  xs_[head_] = x;
  ys_[head_] = y;
  head_ = (head_ + 1) % window_;
}

StepsAverage::StepsAverage(int steps)
    : sums_x_(static_cast<size_t>(std::max(steps, 1))), sums_y_(sums_x_.size()), ticks_(sums_x_.size()) {}

void StepsAverage::Reset(double x, double y) {
  head_ = count_ = 0;
  mean_x_ = x;
  mean_y_ = y;
}

void StepsAverage::AddStep(double sum_x, double sum_y, long ticks) {
  const int n = static_cast<int>(ticks_.size());
  sums_x_[head_] = sum_x;
  sums_y_[head_] = sum_y;
  ticks_[head_] = ticks;
  head_ = (head_ + 1) % n;
  count_ = std::min(count_ + 1, n);
  double x = 0, y = 0;
  long total = 0;
  for (int i = 0; i < count_; ++i) {
    x += sums_x_[i];
    y += sums_y_[i];
    total += ticks_[i];
  }
  if (total > 0) {
    mean_x_ = x / static_cast<double>(total);
    mean_y_ = y / static_cast<double>(total);
  }
}

}  // namespace cascade::control
