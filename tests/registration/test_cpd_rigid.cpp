// Rigid and affine CPD recover known transformations of the template mandible (mm).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "registration/cpd.h"
#include "registration_test_util.h"
#include "src/core/error.h"

using namespace orosim;
using namespace orosim::registration;
using namespace orosim::registration::testing;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180;

PointSet mandibleSample(int n) {
  const PointSet v = toPointSet(templateBone("mandible").vertices);
  return selectRows(v, farthestPointSample(v, n));
}

// Rows in a fixed pseudo-random order: CPD must not rely on index correspondence.
PointSet shuffled(const PointSet& p, unsigned seed) {
  std::vector<int> idx(static_cast<std::size_t>(p.rows()));
  std::iota(idx.begin(), idx.end(), 0);
  std::shuffle(idx.begin(), idx.end(), std::mt19937(seed));
  return selectRows(p, idx);
}

double angleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle() / kDeg;
}

}  // namespace

TEST(CpdRigid, RecoversRotationAndTranslationOfTheMandible) {
  const PointSet Y = mandibleSample(1500);
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(25 * kDeg, Eigen::Vector3d(0.3, -0.5, 0.8).normalized())).toRotationMatrix();
  const Eigen::Vector3d t(6.0, -4.0, 9.0);  // mm
  const PointSet X = shuffled((Y * R.transpose()).rowwise() + t.transpose(), 11);
  for (bool scale : {false, true}) {
    RigidOptions o;
    o.scale = scale;
    o.w = 0.0;
    const RigidResult r = cpdRigid(X, Y, o);
    const double ang = angleBetween(R, r.R), dt = (r.t - t).norm();
    std::printf("rigid (scale %d), 1500 points, 25 deg: %d iterations (%s), rotation error %.2e deg, translation "
                "error %.2e mm, s = %.8f, sigma2 %.2e mm^2, mean moved-vs-true %.2e mm\n",
                scale, r.stats.iterations, r.stats.stop.c_str(), ang, dt, r.s, r.stats.sigma2,
                meanRowDistance(r.moved, (Y * R.transpose()).rowwise() + t.transpose()));
    EXPECT_LT(ang, 0.1);
    EXPECT_LT(dt, 0.01);
    EXPECT_NEAR(r.s, 1.0, 1e-5);
    EXPECT_TRUE(r.stats.converged);
    // Correspondences: each data point's most probable centroid is its source.
    int right = 0;
    for (Eigen::Index n = 0; n < X.rows(); ++n)
      right += (r.moved.row(r.stats.best[n]) - X.row(n)).norm() < 1e-3;
    EXPECT_EQ(right, X.rows());
  }
}

TEST(CpdRigid, SimilarityWithOutliersAndADifferentSampling) {
  // Data: another sampling of the same surface (every 5th vertex), scaled, rotated and with
  // 10 % outliers; the centroids are the farthest-point sample.
  const PointSet V = toPointSet(templateBone("mandible").vertices);
  const PointSet Y = selectRows(V, farthestPointSample(V, 1200));
  const PointSet Vd = selectRows(V, strideSample(static_cast<int>(V.rows()), 2000));
  const Eigen::Matrix3d R = Eigen::AngleAxisd(-15 * kDeg, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(-3, 2, 5);
  const double s = 1.07;
  const PointSet Xclean = (s * Vd * R.transpose()).rowwise() + t.transpose();
  const PointSet X = addOutliers(Xclean, Xclean, 0.1, 3);
  RigidOptions o;
  o.w = 0.1;
  const RigidResult r = cpdRigid(X, Y, o);
  const double ang = angleBetween(R, r.R), dt = (r.t - t).norm();
  int outlierFlagged = 0;
  for (Eigen::Index n = Xclean.rows(); n < X.rows(); ++n) outlierFlagged += r.stats.Pt1[n] < 0.5;
  std::printf("similarity, 10 %% outliers, resampled: %d iterations, rotation error %.3f deg, translation error "
              "%.3f mm, scale %.5f (true %.2f), %d/%ld outliers with Pt1 < 0.5\n",
              r.stats.iterations, ang, dt, r.s, s, outlierFlagged, static_cast<long>(X.rows() - Xclean.rows()));
  // Not exact: the two samplings' densities differ over the surface (measured 0.18 deg,
  // 0.21 mm, scale -0.26 %), and outliers that fall on the bone look like inliers.
  EXPECT_LT(ang, 0.5);
  EXPECT_LT(dt, 0.5);
  EXPECT_NEAR(r.s, s, 0.005 * s);
  EXPECT_GT(outlierFlagged, 0.8 * static_cast<double>(X.rows() - Xclean.rows()));
}

TEST(CpdAffine, RecoversAKnownAffineMap) {
  const PointSet Y = mandibleSample(1000);
  Eigen::Matrix3d B;
  B << 1.1, 0.08, -0.05, -0.04, 0.93, 0.1, 0.06, -0.02, 1.05;
  const Eigen::Vector3d t(4, -2, 3);
  const PointSet X = shuffled((Y * B.transpose()).rowwise() + t.transpose(), 5);
  AffineOptions o;
  o.w = 0;
  const AffineResult r = cpdAffine(X, Y, o);
  std::printf("affine: %d iterations (%s), |B - B_true|_max %.2e, |t - t_true| %.2e mm\n", r.stats.iterations,
              r.stats.stop.c_str(), (r.B - B).cwiseAbs().maxCoeff(), (r.t - t).norm());
  EXPECT_LT((r.B - B).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((r.t - t).norm(), 0.01);
}

TEST(CpdRigid, TwoDimensionalAndInputErrors) {
  PointSet Y(200, 2);
  for (int i = 0; i < 200; ++i) {
    const double a = 2 * 3.14159265358979323846 * i / 200;
    Y.row(i) << 30 * std::cos(a) * (1 + 0.3 * std::cos(3 * a)), 20 * std::sin(a) + 5 * std::cos(2 * a);
  }
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(40 * kDeg).toRotationMatrix();
  const PointSet X = (Y * R.transpose()).rowwise() + Eigen::RowVector2d(5, -7);
  RigidOptions o;
  o.w = 0;
  const RigidResult r = cpdRigid(X, Y, o);
  const double ang = std::abs(std::atan2(r.R(1, 0), r.R(0, 0)) / kDeg - 40);
  std::printf("2D rigid, 40 deg: rotation error %.2e deg, translation error %.2e\n", ang,
              (r.t - Eigen::Vector2d(5, -7)).norm());
  EXPECT_LT(ang, 0.1);
  EXPECT_LT((r.t - Eigen::Vector2d(5, -7)).norm(), 0.01);

  PointSet bad = Y;
  bad(17, 1) = std::nan("");
  EXPECT_NE(inputErrorMessage([&] { cpdRigid(bad, Y); }).find("data set X: point 17 has a non-finite coordinate"), std::string::npos);
  EXPECT_NE(inputErrorMessage([&] { cpdRigid(PointSet(10, 3).setZero(), Y); }).find("3 coordinates per point, moving set Y 2"),
            std::string::npos);
  RigidOptions w1;
  w1.w = 1.0;
  EXPECT_NE(inputErrorMessage([&] { cpdRigid(X, Y, w1); }).find("outlier weight w must be in [0, 1)"), std::string::npos);
  NonRigidOptions nb;
  nb.beta = -1;
  EXPECT_NE(inputErrorMessage([&] { cpdNonRigid(X, Y, nb); }).find("beta must be > 0"), std::string::npos);
}
