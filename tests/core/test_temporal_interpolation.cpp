// Temporal interpolation between key TFs against analytic polynomials and a hand-solved
// natural spline.
#include <gtest/gtest.h>

#include <cmath>

#include "src/core/error.h"
#include "src/core/temporal_interpolation.h"

namespace orosim::core {
namespace {

const std::vector<double> kKeys = {0.0, 0.07, 0.18, 0.25, 0.41, 0.5};  // s, uneven like key TFs

TEST(TemporalInterpolation, LinearIsPiecewiseLinearThroughTheKeys) {
  const KeyFrameInterpolant f({0, 1, 3}, {2, 4, 0}, TemporalInterpolation::Linear);
  EXPECT_DOUBLE_EQ(f(0.5), 3.0);
  EXPECT_DOUBLE_EQ(f(1.0), 4.0);
  EXPECT_DOUBLE_EQ(f(2.5), 1.0);
  EXPECT_DOUBLE_EQ(f.derivative(2.0), -2.0);
  // Any kind reproduces a straight line.
  for (auto kind : {TemporalInterpolation::Linear, TemporalInterpolation::NaturalCubic, TemporalInterpolation::NotAKnotCubic}) {
    std::vector<double> y;
    for (double t : kKeys) y.push_back(1.5 - 4 * t);
    const KeyFrameInterpolant g(kKeys, y, kind);
    for (double t = 0; t <= 0.5; t += 0.013) EXPECT_NEAR(g(t), 1.5 - 4 * t, 1e-13) << temporalInterpolationName(kind);
  }
}

TEST(TemporalInterpolation, NotAKnotReproducesACubicAndThreeKeysAParabola) {
  auto p = [](double t) { return 1 - 2 * t + 5 * t * t + 30 * t * t * t; };
  auto dp = [](double t) { return -2 + 10 * t + 90 * t * t; };
  auto ddp = [](double t) { return 10 + 180 * t; };
  std::vector<double> y;
  for (double t : kKeys) y.push_back(p(t));
  const KeyFrameInterpolant f(kKeys, y, TemporalInterpolation::NotAKnotCubic);
  for (double t = 0; t <= 0.5; t += 0.0117) {
    EXPECT_NEAR(f(t), p(t), 1e-12);
    EXPECT_NEAR(f.derivative(t), dp(t), 1e-10);
    EXPECT_NEAR(f.secondDerivative(t), ddp(t), 1e-9);
  }
  auto q = [](double t) { return 2 - t + 3 * t * t; };
  const KeyFrameInterpolant g({0, 0.3, 1}, {q(0), q(0.3), q(1)}, TemporalInterpolation::NotAKnotCubic);
  for (double t = 0; t <= 1; t += 0.05) EXPECT_NEAR(g(t), q(t), 1e-13);
  // The natural spline does not reproduce the cubic (its end curvature is forced to 0).
  const KeyFrameInterpolant n(kKeys, y, TemporalInterpolation::NaturalCubic);
  EXPECT_GT(std::abs(n(0.03) - p(0.03)), 1e-3);
}

TEST(TemporalInterpolation, NaturalSplineMatchesTheHandSolution) {
  // Keys (0, 0), (1, 1), (2, 0): on [0, 1] s = 3/2 t - 1/2 t^3 (s'' (0) = 0, s'(1) = 0 by
  // symmetry), so s(0.5) = 0.6875 and s''(1) = -3.
  const KeyFrameInterpolant f({0, 1, 2}, {0, 1, 0}, TemporalInterpolation::NaturalCubic);
  EXPECT_NEAR(f(0.5), 0.6875, 1e-15);
  EXPECT_NEAR(f(1.5), 0.6875, 1e-15);
  EXPECT_NEAR(f.secondDerivative(1.0), -3.0, 1e-14);
  EXPECT_NEAR(f.secondDerivative(0.0), 0.0, 1e-15);
  EXPECT_NEAR(f.derivative(1.0), 0.0, 1e-15);
  // C2 on uneven keys: first and second derivatives agree across each interior key.
  std::vector<double> y = {0, 2, -1, 0.5, 3, 1};
  const KeyFrameInterpolant g(kKeys, y, TemporalInterpolation::NaturalCubic);
  for (std::size_t i = 1; i + 1 < kKeys.size(); ++i) {
    const double e = 1e-10;
    EXPECT_NEAR(g.derivative(kKeys[i] - e), g.derivative(kKeys[i] + e), 1e-6);
    EXPECT_NEAR(g.secondDerivative(kKeys[i] - e), g.secondDerivative(kKeys[i] + e), 1e-5);
    EXPECT_NEAR(g(kKeys[i]), y[i], 1e-14);
  }
}

TEST(TemporalInterpolation, TrajectoriesAndBadInput) {
  const std::vector<Vec3> keys = {{0, 0, 0}, {1, 2, 3}, {2, 4, 6}};
  const auto out = interpolateTrajectory({0, 1, 2}, keys, {0.5, 1.5}, TemporalInterpolation::NotAKnotCubic);
  EXPECT_NEAR((out[0] - Vec3(0.5, 1, 1.5)).norm(), 0, 1e-14);
  EXPECT_NEAR((out[1] - Vec3(1.5, 3, 4.5)).norm(), 0, 1e-14);
  const KeyFrameInterpolant f({0, 1}, {0, 1}, TemporalInterpolation::Linear);
  EXPECT_THROW(f(1.5), InputError);
  EXPECT_THROW(KeyFrameInterpolant({0, 1, 1}, {0, 1, 2}, TemporalInterpolation::Linear), InputError);
  EXPECT_THROW(KeyFrameInterpolant({0}, {0}, TemporalInterpolation::Linear), InputError);
  EXPECT_THROW(parseTemporalInterpolation("spline", "motion.json"), InputError);
  EXPECT_EQ(parseTemporalInterpolation("cubic", "x"), TemporalInterpolation::NotAKnotCubic);
}

}  // namespace
}  // namespace orosim::core
