// Rigid fit: exact recovery of a known motion, and with noise the errors' mean squares
// against the linearised least-squares covariance (translation at the centroid 3 s^2 / N,
// rotation vector s^2 tr(M^-1) with M = sum |r|^2 I - r r^T).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <random>

#include "src/core/error.h"
#include "src/motion/rigid_fit.h"

namespace orosim::motion {
namespace {

// 20 points spread like lower-lip and chin points (mm, template axes).
std::vector<Vec3> chinPoints(std::mt19937& rng) {
  std::uniform_real_distribution<double> x(50, 70), y(-20, 20), z(-45, -20);
  std::vector<Vec3> p;
  for (int i = 0; i < 20; ++i) p.emplace_back(x(rng), y(rng), z(rng));
  return p;
}

TEST(RigidFit, RecoversAKnownRotationAndTranslation) {
  std::mt19937 rng(1);
  const std::vector<Vec3> p = chinPoints(rng);
  for (double angle : {0.0, 0.2, 1.3, 3.1}) {
    RigidTransform T;
    T.R = Eigen::AngleAxisd(angle, Vec3(0.2, 1, -0.3).normalized()).toRotationMatrix();
    T.t = Vec3(2.5, -1, 4);
    std::vector<Vec3> q;
    for (const Vec3& a : p) q.push_back(T(a));
    const RigidFit f = fitRigid(p, q, "jaw points");
    EXPECT_LT((f.transform.R - T.R).norm(), 1e-9) << angle;
    EXPECT_LT((f.transform.t - T.t).norm(), 1e-9) << angle;
    EXPECT_LT(f.rmsResidual, 1e-9);
    EXPECT_NEAR(rotationAngle(f.transform.R), angle, 1e-9);
    EXPECT_NEAR(f.transform.R.determinant(), 1.0, 1e-12);
  }
  // Coplanar points still determine the rotation (reflection excluded).
  std::vector<Vec3> flat = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {7, 4, 0}};
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(1, 1, 1).normalized()).toRotationMatrix();
  std::vector<Vec3> flatQ;
  for (const Vec3& a : flat) flatQ.push_back(R * a);
  EXPECT_LT((fitRigid(flat, flatQ, "flat").transform.R - R).norm(), 1e-9);
}

TEST(RigidFit, NoisyPointsGiveTheLeastSquaresErrorStatistics) {
  std::mt19937 rng(4);
  const std::vector<Vec3> p = chinPoints(rng);
  const double sigma = 0.3;  // mm, per coordinate
  Vec3 c = Vec3::Zero();
  for (const Vec3& a : p) c += a;
  c /= double(p.size());
  Mat3 M = Mat3::Zero();
  for (const Vec3& a : p) {
    const Vec3 r = a - c;
    M += r.squaredNorm() * Mat3::Identity() - r * r.transpose();
  }
  const double expectT = 3 * sigma * sigma / double(p.size()), expectTheta = sigma * sigma * M.inverse().trace();
  RigidTransform T;
  T.R = Eigen::AngleAxisd(0.15, Vec3(0, 1, 0)).toRotationMatrix();  // jaw opening about y
  T.t = Vec3(-1, 0, -3);
  std::normal_distribution<double> g(0, sigma);
  double sumT = 0, sumTheta = 0, maxT = 0, maxTheta = 0;
  const int trials = 2000;
  for (int s = 0; s < trials; ++s) {
    std::vector<Vec3> q;
    for (const Vec3& a : p) q.push_back(T(a) + Vec3(g(rng), g(rng), g(rng)));
    const RigidFit f = fitRigid(p, q, "noisy jaw points");
    const double eT = (f.transform(c) - T(c)).norm();
    const double eTheta = rotationAngle(f.transform.R * T.R.transpose());
    sumT += eT * eT;
    sumTheta += eTheta * eTheta;
    maxT = std::max(maxT, eT);
    maxTheta = std::max(maxTheta, eTheta);
  }
  std::printf("[ rigid fit, 20 points, sigma %.1f mm ] centroid error rms %.4f mm (expected %.4f), max %.4f; "
              "rotation error rms %.3f deg (expected %.3f), max %.3f deg\n",
              sigma, std::sqrt(sumT / trials), std::sqrt(expectT), maxT, std::sqrt(sumTheta / trials) * 180 / M_PI,
              std::sqrt(expectTheta) * 180 / M_PI, maxTheta * 180 / M_PI);
  EXPECT_NEAR(sumT / trials / expectT, 1.0, 0.08);
  EXPECT_NEAR(sumTheta / trials / expectTheta, 1.0, 0.08);
  // Stated bound: |centroid error| < 5 sigma / sqrt(N) (the chi distribution with 3 degrees
  // of freedom exceeds 5 with probability 2e-5 per fit).
  EXPECT_LT(maxT, 5 * sigma / std::sqrt(double(p.size())));
}

TEST(RigidFit, RefusesDegenerateInput) {
  EXPECT_THROW(fitRigid({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}, "two"), InputError);
  EXPECT_THROW(fitRigid({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 0, 0}, {0, 1, 0}, {0, 2, 0}}, "line"), InputError);
  EXPECT_THROW(fitRigid({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 0}}, "sizes"), InputError);
  try {
    fitRigid({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 0, 0}, {0, 1, 0}, {0, 2, 0}}, "lip points");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lip points: the 3 points lie on one line"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace orosim::motion
