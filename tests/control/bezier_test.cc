// Tests for the Bezier polynomials (11): EvaluateBezier (de Casteljau on the control
// points and their differences) against the Bernstein closed form and its derivatives,
// differentiated by hand here; the endpoint identities; tau clamped to [0, 1].
#include "cascade/control/bezier.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

namespace cascade::control {
namespace {

double Binomial(int n, int k) {
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

// t^e, with the convention that a term whose exponent is negative has a zero factor in
// front of it (callers skip it), and 0^0 = 1.
double Power(double t, int e) { return e == 0 ? 1.0 : std::pow(t, e); }

struct Closed {
  double y = 0, dy = 0, ddy = 0;
};

// (11) and its first two derivatives from the Bernstein basis b_k = C(M,k) t^k (1-t)^(M-k):
//   b_k'  = C(M,k) [k t^(k-1) (1-t)^(M-k) - (M-k) t^k (1-t)^(M-k-1)]
//   b_k'' = C(M,k) [k(k-1) t^(k-2) (1-t)^(M-k) - 2k(M-k) t^(k-1) (1-t)^(M-k-1)
//                   + (M-k)(M-k-1) t^k (1-t)^(M-k-2)]
template <size_t N>
Closed ClosedForm(const std::array<double, N>& alpha, double t) {
  const int M = static_cast<int>(N) - 1;
  const double s = 1 - t;
  Closed c;
  for (int k = 0; k <= M; ++k) {
    const double b = Binomial(M, k);
    const int j = M - k;
    c.y += alpha[k] * b * Power(t, k) * Power(s, j);
    double d = 0;
    if (k >= 1) d += k * Power(t, k - 1) * Power(s, j);
    if (j >= 1) d -= j * Power(t, k) * Power(s, j - 1);
    c.dy += alpha[k] * b * d;
    double dd = 0;
    if (k >= 2) dd += k * (k - 1) * Power(t, k - 2) * Power(s, j);
    if (k >= 1 && j >= 1) dd -= 2.0 * k * j * Power(t, k - 1) * Power(s, j - 1);
    if (j >= 2) dd += j * (j - 1) * Power(t, k) * Power(s, j - 2);
    c.ddy += alpha[k] * b * dd;
  }
  return c;
}

template <size_t N>
void CheckAgainstClosedForm(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coefficient(-2.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::array<double, N> alpha;
    for (double& a : alpha) a = coefficient(rng);
    for (int i = 0; i <= 200; ++i) {
      const double tau = i / 200.0;
      const BezierPoint p = EvaluateBezier(alpha, tau);
      const Closed c = ClosedForm(alpha, tau);
      ASSERT_NEAR(p.value, c.y, 1e-12) << "N " << N << " tau " << tau;
      ASSERT_NEAR(p.d_tau, c.dy, 1e-12) << "N " << N << " tau " << tau;
      ASSERT_NEAR(p.dd_tau, c.ddy, 1e-12) << "N " << N << " tau " << tau;
    }
  }
}

TEST(BezierTest, MatchesTheBernsteinClosedFormAndItsDerivatives) {
  CheckAgainstClosedForm<kBezierOrder + 1>(1);
  CheckAgainstClosedForm<3>(2);  // The lowest order with a second derivative.
  CheckAgainstClosedForm<8>(3);
}

TEST(BezierTest, ClosedFormCheckCanFail) {
  // The comparison is sharp: moving one interior coefficient by 1e-9 is detected.
  BezierCoefficients alpha{0.1, -0.4, 0.9, 0.3, -1.2, 0.5};
  BezierCoefficients moved = alpha;
  moved[2] += 1e-9;
  const Closed c = ClosedForm(moved, 0.4);
  EXPECT_GT(std::abs(EvaluateBezier(alpha, 0.4).value - c.y), 1e-10);
}

TEST(BezierTest, EndpointsAreTheFirstAndLastCoefficients) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coefficient(-2.0, 2.0);
  constexpr int M = kBezierOrder;
  for (int trial = 0; trial < 100; ++trial) {
    BezierCoefficients alpha;
    for (double& a : alpha) a = coefficient(rng);
    const BezierPoint start = EvaluateBezier(alpha, 0.0);
    const BezierPoint end = EvaluateBezier(alpha, 1.0);
    EXPECT_NEAR(start.value, alpha[0], 1e-12);
    EXPECT_NEAR(end.value, alpha[M], 1e-12);
    EXPECT_NEAR(start.d_tau, M * (alpha[1] - alpha[0]), 1e-12);
    EXPECT_NEAR(end.d_tau, M * (alpha[M] - alpha[M - 1]), 1e-12);
    EXPECT_NEAR(start.dd_tau, M * (M - 1) * (alpha[2] - 2 * alpha[1] + alpha[0]), 1e-12);
    EXPECT_NEAR(end.dd_tau, M * (M - 1) * (alpha[M] - 2 * alpha[M - 1] + alpha[M - 2]), 1e-12);
  }
}

TEST(BezierTest, ClampsTauToTheUnitInterval) {
  const BezierCoefficients alpha{0.3, 1.1, -0.7, 0.2, 0.9, -0.4};
  const BezierPoint start = EvaluateBezier(alpha, 0.0);
  const BezierPoint end = EvaluateBezier(alpha, 1.0);
  for (double tau : {-1e-9, -0.25, -3.0}) {
    const BezierPoint p = EvaluateBezier(alpha, tau);
    EXPECT_EQ(p.value, start.value) << tau;
    EXPECT_EQ(p.d_tau, start.d_tau) << tau;
    EXPECT_EQ(p.dd_tau, start.dd_tau) << tau;
  }
  for (double tau : {1 + 1e-9, 1.25, 1.5, 7.0}) {
    const BezierPoint p = EvaluateBezier(alpha, tau);
    EXPECT_EQ(p.value, end.value) << tau;
    EXPECT_EQ(p.d_tau, end.d_tau) << tau;
    EXPECT_EQ(p.dd_tau, end.dd_tau) << tau;
  }
  // Just inside the interval the value still moves.
  EXPECT_NE(EvaluateBezier(alpha, 0.999).value, end.value);
}

}  // namespace
}  // namespace cascade::control
