// Log-domain demons: the exponential map against analytic flows, and registration of a
// synthetic cine-like volume (an ellipsoidal tissue with a smooth edge, Rician noise) moved
// by a known smooth motion: the boundary's normal motion is recovered, the map never folds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "src/core/error.h"
#include "src/motion/demons.h"
#include "tests/motion/tagged_phantom.h"

using namespace orosim;
using namespace orosim::motion;

namespace {

core::Image grid(int n, double h) {
  core::Image g;
  g.dims = {n, n, n};
  g.spacing = Eigen::Vector3d::Constant(h);
  g.affine.setIdentity();
  g.affine.topLeftCorner<3, 3>() *= h;
  g.affine.topRightCorner<3, 1>() = Eigen::Vector3d::Constant(-0.5 * (n - 1) * h);
  g.data.assign(g.numVoxels(), 0.0f);
  return g;
}

// The ellipsoid of tagged_phantom.h shrunk to fit, intensity 60 + 140 x tissue.
double tissue(const Eigen::Vector3d& X) {
  const double r = std::sqrt(std::pow(X.x() / 24.0, 2) + std::pow(X.y() / 17.0, 2) + std::pow(X.z() / 19.0, 2));
  return 0.5 * (1.0 - std::tanh((r - 1.0) * 12.0));
}

// A smooth motion: rotation about y plus a Gaussian push, s in [0, 1].
phantom::InPlaneMotion motionOf() {
  phantom::InPlaneMotion m;
  m.centre = Eigen::Vector3d(0, 0, 0);
  m.angle = 8.0 * M_PI / 180.0;
  m.bumpCentre = Eigen::Vector3d(12, 0, 10);
  m.bumpAmplitude = Eigen::Vector3d(2.5, 1.0, -2.0);
  m.bumpWidth = 10;
  return m;
}

core::Image volume(const core::Image& g, const phantom::InPlaneMotion& m, double s, double sigma, unsigned seed) {
  core::Image im = g;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, sigma);
  for (int k = 0; k < g.dims[2]; ++k)
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i) {
        const Eigen::Vector3d X = m.reference(g.worldOf(i, j, k), s);
        const double v = 60 + 140 * tissue(X), re = v + (sigma > 0 ? n(rng) : 0.0), imag = sigma > 0 ? n(rng) : 0.0;
        im.at(i, j, k) = float(std::sqrt(re * re + imag * imag));
      }
  return im;
}

}  // namespace

TEST(Demons, ExponentialOfAConstantFieldIsTheTranslationAndOfARotationTheRotation) {
  const core::Image g = grid(24, 2.0);
  const DisplacementField t = DisplacementField::fromFunction(g.dims, g.affine, "t", [](const Vec3&) { return Vec3(1.3, -0.4, 2.2); });
  const DisplacementField et = exponentialMap(t, 6);
  double worst = 0;
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 24; ++i) worst = std::max(worst, (et.voxel(i, j, k) - Vec3(1.3, -0.4, 2.2)).norm());
  EXPECT_LT(worst, 1e-5);
  // v = w x x (a rotation's velocity): exp is the rotation by |w| about w.
  const Vec3 w(0, 0.15, 0);
  const DisplacementField r = DisplacementField::fromFunction(g.dims, g.affine, "r", [&](const Vec3& x) { return Vec3(w.cross(x)); });
  const DisplacementField er = exponentialMap(r, 8);
  const Eigen::AngleAxisd R(w.norm(), w.normalized());
  double err = 0;
  int n = 0;
  for (int k = 6; k < 18; ++k)
    for (int j = 6; j < 18; ++j)
      for (int i = 6; i < 18; ++i) {
        const Vec3 x = er.worldOf(i, j, k);
        err = std::max(err, (x + er.voxel(i, j, k) - R * x).norm());
        ++n;
      }
  std::printf("exp of a 0.15 rad rotation field, 8 squarings, %d interior voxels: max error %.4f mm\n", n, err);
  EXPECT_LT(err, 0.05);
}

TEST(Demons, RecoversTheBoundaryMotionOfANoisyCineLikeVolume) {
  const core::Image g = grid(40, 1.875);
  const phantom::InPlaneMotion m = motionOf();
  const core::Image F = volume(g, m, 0.0, 8.0, 1), M = volume(g, m, 1.0, 8.0, 2);
  const DemonsResult r = logDomainDemons(F, M);
  // Boundary points of the TF1 tissue (r = 1) with their normals.
  double normalSum = 0, vecSum = 0, truthMax = 0;
  int n = 0;
  for (int a = 0; a < 24; ++a)
    for (int b = 1; b < 12; ++b) {
      const double th = M_PI * b / 12, ph = 2 * M_PI * a / 24;
      const Vec3 X(24 * std::sin(th) * std::cos(ph), 17 * std::sin(th) * std::sin(ph), 19 * std::cos(th));
      const Vec3 normal = Vec3(X.x() / (24 * 24), X.y() / (17 * 17), X.z() / (19 * 19)).normalized();
      const Vec3 truth = m.forward(X, 1.0) - X;
      const Vec3 got = r.displacement(X);
      normalSum += std::pow(normal.dot(got - truth), 2);
      vecSum += (got - truth).squaredNorm();
      truthMax = std::max(truthMax, truth.norm());
      ++n;
    }
  const double normalRms = std::sqrt(normalSum / n), vecRms = std::sqrt(vecSum / n);
  // Folding: det(I + grad s) over the grid.
  double minDet = 1e9;
  for (int k = 1; k < 39; ++k)
    for (int j = 1; j < 39; ++j)
      for (int i = 1; i < 39; ++i) minDet = std::min(minDet, r.displacement.jacobianDeterminant(i, j, k));
  std::printf("demons (40^3 at 1.875 mm, Rician sigma 8 on 140 contrast, motion up to %.1f mm): %d iterations, intensity "
              "error %.4f -> %.4f; boundary normal RMS %.3f mm, full vector RMS %.3f mm; min det %.3f\n",
              truthMax, r.iterations, r.initialError, r.finalError, normalRms, vecRms, minDet);
  EXPECT_GT(truthMax, 3.0);
  EXPECT_LT(r.finalError, 0.5 * r.initialError);
  EXPECT_LT(normalRms, 0.6);
  EXPECT_GT(minDet, 0.0);
}

TEST(Demons, MismatchedGridsAreInputErrors) {
  const core::Image a = grid(8, 2.0), b = grid(9, 2.0);
  EXPECT_THROW(logDomainDemons(a, b), InputError);
}
