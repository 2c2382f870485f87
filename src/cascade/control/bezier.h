// Bezier polynomials (11) of the paper: y(tau) = sum_k alpha[k] C(M,k) tau^k (1-tau)^(M-k),
// tau in [0, 1], with first and second derivatives in tau. Header-only, allocation-free.
#pragma once

#include <algorithm>
#include <array>

namespace cascade::control {

/// Order M of the trajectories (the paper uses 5: six coefficients per joint).
inline constexpr int kBezierOrder = 5;
using BezierCoefficients = std::array<double, kBezierOrder + 1>;

/// Value and tau-derivatives of a Bezier polynomial at one phase.
struct BezierPoint {
  double value = 0;
  double d_tau = 0;   ///< dy/dtau
  double dd_tau = 0;  ///< d2y/dtau2
};

/// Evaluates y, dy/dtau and d2y/dtau2 at tau (clamped to [0, 1]) by de Casteljau's
/// algorithm on the control points and their forward differences.
template <size_t N>
BezierPoint EvaluateBezier(const std::array<double, N>& alpha, double tau) {
  static_assert(N >= 3, "order >= 2 needed for second derivatives");
  constexpr int M = static_cast<int>(N) - 1;
  const double t = std::clamp(tau, 0.0, 1.0);
  auto casteljau = [t](std::array<double, N> p, int count) {
    for (int level = count - 1; level > 0; --level) {
      for (int i = 0; i < level; ++i) p[i] = (1 - t) * p[i] + t * p[i + 1];
    }
    return p[0];
  };
  std::array<double, N> d1{}, d2{};
  for (int i = 0; i < M; ++i) d1[i] = M * (alpha[i + 1] - alpha[i]);
  for (int i = 0; i < M - 1; ++i) d2[i] = (M - 1) * (d1[i + 1] - d1[i]);
  return {casteljau(alpha, M + 1), casteljau(d1, M), casteljau(d2, M - 1)};
}

}  // namespace cascade::control
