// Angles, shared by every layer (header only: nothing here needs a library of its own).
#pragma once

#include <cmath>
#include <numbers>

namespace cascade::math {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDegree = kPi / 180;  ///< One degree in radians.

/// `a` wrapped to [-pi, pi]: the nearest multiple of 2 pi taken away (std::remainder).
inline double WrapAngle(double a) { return std::remainder(a, 2 * kPi); }

}  // namespace cascade::math
