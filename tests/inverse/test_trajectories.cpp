// The controller's target interpolation (inverse::Trajectories) against analytic curves:
// the cubic Hermite with Bessel tangents is exact for quadratics, C1 at the samples, and
// its velocity is the derivative of its position; linear is the chord.
#include <gtest/gtest.h>

#include <cmath>

#include "inverse/controller.h"
#include "src/core/error.h"

using namespace orosim;
using inverse::Vec3;

namespace {

const std::vector<double> kTimes = {0.0, 0.03, 0.07, 0.12, 0.16, 0.25};  // uneven, like TFs

inverse::Trajectories sampled(Vec3 (*f)(double), inverse::TargetInterpolation kind) {
  inverse::Trajectories t;
  t.interpolation = kind;
  t.times = kTimes;
  for (double s : kTimes) t.positions.push_back({f(s), -f(s)});
  return t;
}

Vec3 quadratic(double t) { return Vec3(1 + 2 * t - 30 * t * t, -0.5 * t, 4 * t * t); }
Vec3 quadraticRate(double t) { return Vec3(2 - 60 * t, -0.5, 8 * t); }
Vec3 gesture(double t) { return Vec3(std::sin(20 * t), 0.3 * std::cos(13 * t), t * t * t); }

}  // namespace

TEST(TargetTrajectories, CubicIsExactForQuadraticsWithTheirVelocity) {
  const inverse::Trajectories t = sampled(quadratic, inverse::TargetInterpolation::Cubic);
  for (double s = 0; s <= 0.25; s += 0.0037) {
    EXPECT_LT((t.position(0, s) - quadratic(s)).norm(), 1e-12) << s;
    EXPECT_LT((t.position(1, s) + quadratic(s)).norm(), 1e-12) << s;
    EXPECT_LT((t.velocity(0, s) - quadraticRate(s)).norm(), 1e-10) << s;
  }
  // The chord is not: half-way between the first two samples it misses by |c| h^2 / 4, c
  // the quadratic's t^2 coefficients (-30, 0, 4).
  const inverse::Trajectories l = sampled(quadratic, inverse::TargetInterpolation::Linear);
  EXPECT_NEAR((l.position(0, 0.015) - quadratic(0.015)).norm(), std::hypot(30.0, 4.0) * 0.03 * 0.03 / 4, 1e-12);
}

TEST(TargetTrajectories, CubicIsC1AndItsVelocityIsTheDerivativeOfItsPosition) {
  const inverse::Trajectories t = sampled(gesture, inverse::TargetInterpolation::Cubic);
  const double d = 1e-7;
  for (double s = 0.001; s < 0.249; s += 0.0071) {
    const Vec3 fd = (t.position(0, s + d) - t.position(0, s - d)) / (2 * d);
    EXPECT_LT((t.velocity(0, s) - fd).norm(), 1e-5 * (1 + fd.norm())) << s;
  }
  for (std::size_t i = 1; i + 1 < kTimes.size(); ++i) {
    const double s = kTimes[i];
    EXPECT_LT((t.position(0, s) - gesture(s)).norm(), 1e-14) << "through the samples";
    EXPECT_LT((t.velocity(0, s - 1e-9) - t.velocity(0, s + 1e-9)).norm(), 1e-5) << "C1 at sample " << i;
  }
  // Closer to a smooth gesture than the chord between samples.
  const inverse::Trajectories l = sampled(gesture, inverse::TargetInterpolation::Linear);
  double ec = 0, el = 0;
  for (double s = 0; s <= 0.25; s += 0.001) {
    ec = std::max(ec, (t.position(0, s) - gesture(s)).norm());
    el = std::max(el, (l.position(0, s) - gesture(s)).norm());
  }
  std::printf("sin(20 t) gesture sampled at 30-90 ms: largest error cubic %.4f, linear %.4f\n", ec, el);
  EXPECT_LT(ec, 0.65 * el);  // measured 0.59
}

TEST(TargetTrajectories, HeldOutsideTheSpanAndNamedKinds) {
  for (auto kind : {inverse::TargetInterpolation::Cubic, inverse::TargetInterpolation::Linear}) {
    const inverse::Trajectories t = sampled(gesture, kind);
    EXPECT_EQ(t.position(0, -1.0), gesture(0.0));
    EXPECT_EQ(t.position(0, 9.0), gesture(0.25));
  }
  const inverse::Trajectories c = sampled(gesture, inverse::TargetInterpolation::Cubic);
  EXPECT_EQ(c.velocity(0, 9.0), Vec3::Zero());
  inverse::Trajectories two;
  two.times = {0, 0.5};
  two.positions = {{Vec3(0, 0, 0)}, {Vec3(1, 0, 0)}};
  EXPECT_LT((two.position(0, 0.25) - Vec3(0.5, 0, 0)).norm(), 1e-15);  // two samples: the line
  EXPECT_LT((two.velocity(0, 0.1) - Vec3(2, 0, 0)).norm(), 1e-14);
  EXPECT_EQ(inverse::parseTargetInterpolation("cubic", "x"), inverse::TargetInterpolation::Cubic);
  EXPECT_EQ(inverse::parseTargetInterpolation("linear", "x"), inverse::TargetInterpolation::Linear);
  EXPECT_STREQ(inverse::targetInterpolationName(inverse::TargetInterpolation::Cubic), "cubic");
  try {
    inverse::parseTargetInterpolation("spline", "inverse.json");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("inverse.json: target interpolation 'spline' (expected linear or cubic)"), std::string::npos)
        << e.what();
  }
}
