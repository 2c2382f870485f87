// Angles, shared by every layer (header only: nothing here needs a library of its own).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace cascade::math {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDegree = kPi / 180;  ///< One degree in radians.

/// `a` wrapped to [-pi, pi]: the nearest multiple of 2 pi taken away (std::remainder).
inline double WrapAngle(double a) { return std::remainder(a, 2 * kPi); }

/// ZYX roll, pitch, yaw of a row-major rotation matrix R = Rz(yaw) Ry(pitch) Rx(roll).
inline std::array<double, 3> RollPitchYaw(const double* R) {
  return {std::atan2(R[7], R[8]), std::asin(std::clamp(-R[6], -1.0, 1.0)), std::atan2(R[3], R[0])};
}

}  // namespace cascade::math
