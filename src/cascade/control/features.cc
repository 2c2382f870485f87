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

}  // namespace cascade::control
