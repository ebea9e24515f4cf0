// The incompressible flow fit against an exactly volume-preserving large deformation: an
// 8 degree rotation followed by three Gaussian shears (each moves one coordinate by a
// function of the other two, det = 1 exactly), up to ~8 mm with displacement gradients
// ~0.3, seen through in-plane projections on 3 x 3 slices (8 mm in-plane spacing). Truth:
// the map itself and det(dX/dx) = 1; compared with the linear divergence-free spline.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>

#include "src/core/error.h"
#include "src/motion/eidea_flow.h"
#include "tests/motion/tagged_phantom.h"

using namespace orosim;
using namespace orosim::motion;

namespace {

double gauss(double a, double b, double a0, double b0, double amplitude, double s) {
  return amplitude * std::exp(-((a - a0) * (a - a0) + (b - b0) * (b - b0)) / (2 * s * s));
}

// Current position -> TF1 position, volume-preserving.
Eigen::Vector3d truthReference(const Eigen::Vector3d& x) {
  const Eigen::Vector3d c(2, -1, 1);
  Eigen::Vector3d y = c + Eigen::AngleAxisd(-8.0 * M_PI / 180, Eigen::Vector3d(0.3, 1, 0.2).normalized()) * (x - c);
  y.x() -= gauss(y.y(), y.z(), 3, -2, 5.0, 12.0);
  y.y() -= gauss(y.x(), y.z(), -4, 5, -4.5, 11.0);
  y.z() -= gauss(y.x(), y.y(), 5, -3, 4.5, 12.0);
  return y;
}

std::vector<ProjectedSample> samples() {
  std::vector<ProjectedSample> out;
  const std::pair<SliceOrientation, std::vector<double>> stacks[3] = {
      {SliceOrientation::Sagittal, {-10, 0, 10}}, {SliceOrientation::Coronal, {-12, 0, 12}},
      {SliceOrientation::Axial, {-9, 0, 9}}};
  for (const auto& [orientation, positions] : stacks) {
    const Eigen::Matrix3d axes = sliceAxes(orientation);
    for (double position : positions)
      for (double a = -36; a <= 36; a += 8)
        for (double b = -36; b <= 36; b += 8) {
          const Eigen::Vector3d x = axes.col(0) * a + axes.col(1) * b + axes.col(2) * position;
          if (phantom::insideEllipsoid(x, 1.0)) addInPlaneSamples(out, x, axes.col(0), axes.col(1), x - truthReference(x));
        }
  }
  return out;
}

}  // namespace

TEST(EideaFlow, LargeIncompressibleDeformationKeepsVolumeWhereTheLinearFitDoesNot) {
  const std::vector<ProjectedSample> s = samples();
  const VectorSpline linear(s);
  const IncompressibleFlowFit flow(s);
  double sumLinear = 0, sumFlow = 0, detLinear = 0, detFlow = 0, maxU = 0, maxGrad = 0;
  const std::vector<Eigen::Vector3d> points =
      phantom::ellipsoidGrid(Eigen::Vector3d(28, 20, 24), Eigen::Vector3d(7, 5, 6), 0.0, 0.7);
  const int n = int(points.size());
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d u = p - truthReference(p);
    maxU = std::max(maxU, u.norm());
    sumLinear += (linear.displacement(p) - u).squaredNorm();
    sumFlow += (flow.displacement(p) - u).squaredNorm();
    const Eigen::Matrix3d g = linear.gradient(p);
    maxGrad = std::max(maxGrad, g.norm());
    detLinear = std::max(detLinear, std::abs((Eigen::Matrix3d::Identity() - g).determinant() - 1));
    detFlow = std::max(detFlow, std::abs(flow.referenceGradient(p).determinant() - 1));
  }
  const double rmsLinear = std::sqrt(sumLinear / n), rmsFlow = std::sqrt(sumFlow / n);
  std::printf("E-IDEA large deformation (%zu samples, %d interior points, max |u| %.2f mm, max |grad u| %.2f): linear "
              "divergence-free RMS %.3f mm, max |det - 1| %.4f; flow fit (%d iterations) RMS %.3f mm, max |det - 1| "
              "%.1e\n",
              s.size(), n, maxU, maxGrad, rmsLinear, detLinear, flow.iterations(), rmsFlow, detFlow);
  EXPECT_GT(maxU, 6.0);
  EXPECT_LT(rmsFlow, 1.0);
  EXPECT_LT(detFlow, 1e-3);
  EXPECT_GT(detLinear, 10 * detFlow);
  EXPECT_LT(rmsFlow, rmsLinear);
}

TEST(EideaFlow, SmallDeformationAgreesWithTheLinearFitToFirstOrder) {
  // Scaled down by eps the flow fit and the linear fit differ by the flow's nonlinear part,
  // O(eps^2): halving eps quarters the difference.
  double difference[2];
  for (int k = 0; k < 2; ++k) {
    std::vector<ProjectedSample> s = samples();
    for (ProjectedSample& p : s) p.value *= k == 0 ? 0.1 : 0.05;
    FlowFitOptions o;
    o.tolerance = 1e-8;
    const VectorSpline linear(s);
    const IncompressibleFlowFit flow(s, o);
    difference[k] = 0;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(3, -4, 5), Eigen::Vector3d(-10, 6, -2)})
      difference[k] = std::max(difference[k], (flow.displacement(p) - linear.displacement(p)).norm());
  }
  std::printf("E-IDEA flow - linear fit at eps 0.1: %.2e mm, at 0.05: %.2e mm (ratio %.2f)\n", difference[0],
              difference[1], difference[0] / difference[1]);
  EXPECT_NEAR(difference[0] / difference[1], 4.0, 0.4);
  FlowFitOptions bad;
  bad.steps = 0;
  EXPECT_THROW(IncompressibleFlowFit(samples(), bad), InputError);
}
