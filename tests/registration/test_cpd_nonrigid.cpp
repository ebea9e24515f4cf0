// Non-rigid CPD recovers known thin-plate-spline warps of a 2D contour and a 3D closed surface
// from data with 30 % of the points missing and 10 % outliers; dense and low-rank kernels agree.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "registration/cpd.h"
#include "registration_test_util.h"
#include "src/core/log.h"

using namespace orosim::registration;
using namespace orosim::registration::testing;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A closed, non-convex contour of about 70 x 60 mm with three lobes and two narrow bumps.
PointSet contour(int n) {
  PointSet p(n, 2);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    const double r = 25 * (1 + 0.25 * std::cos(3 * a) + 0.1 * std::sin(5 * a) +
                           0.3 * std::exp(-20 * (1 - std::cos(a - 1.0))) + 0.2 * std::exp(-40 * (1 - std::cos(a + 2.0))));
    p.row(i) << 1.2 * r * std::cos(a), r * std::sin(a);
  }
  return p;
}

// A closed surface: an ellipsoid (25 x 20 x 15 mm semi-axes) with five Gaussian bumps,
// Fibonacci-sampled (features keep the tangential sliding of a smooth blob out of the error).
PointSet bumpySurface(int n) {
  PointSet p(n, 3);
  const double golden = kPi * (3 - std::sqrt(5.0));
  Eigen::MatrixXd b(5, 3);
  b << 0.8, 0.3, 0.5, -0.5, 0.7, -0.5, 0.1, -0.9, 0.4, -0.6, -0.3, 0.74, 0.3, 0.2, -0.93;
  b.rowwise().normalize();
  for (int i = 0; i < n; ++i) {
    const double z = 1 - 2 * (i + 0.5) / n, rho = std::sqrt(1 - z * z), phi = golden * i;
    const Eigen::RowVector3d u(rho * std::cos(phi), rho * std::sin(phi), z);
    double r = 1;
    for (int k = 0; k < b.rows(); ++k) r += 0.35 * std::exp(-12 * (1 - u.dot(b.row(k))));
    p.row(i) << 25 * r * u[0], 20 * r * u[1], 15 * r * u[2];
  }
  return p;
}

struct Recovery {
  double before = 0, after = 0;
  NonRigidResult r;
};

Recovery recover(const PointSet& Y, const ThinPlateWarp& warp, const NonRigidOptions& o, unsigned seed) {
  const PointSet truth = warp(Y);
  const PointSet X = addOutliers(dropRandom(truth, 0.3, seed), truth, 0.1, seed + 1);
  Recovery rec;
  rec.r = cpdNonRigid(X, Y, o);
  rec.before = meanRowDistance(Y, truth);
  rec.after = meanRowDistance(rec.r.moved, truth);
  return rec;
}

}  // namespace

TEST(CpdNonRigid, RecoversAThinPlateWarpOfAContour2D) {
  const PointSet Y = contour(300);
  const ThinPlateWarp warp = randomWarp(Y, 6, 4.0, 31);
  const Recovery rec = recover(Y, warp, NonRigidOptions{}, 4);
  std::printf("2D contour, 300 points, 30 %% missing, 10 %% outliers: mean error %.3f mm -> %.3f mm "
              "(%d iterations, %s, sigma2 %.3g mm^2, rank %d)\n",
              rec.before, rec.after, rec.r.stats.iterations, rec.r.stats.stop.c_str(), rec.r.stats.sigma2,
              rec.r.rank);
  EXPECT_NEAR(rec.before, 4.0, 1e-9);
  EXPECT_LT(rec.after, 1.0);  // measured 0.73 mm: what remains is mostly sliding along the contour
  // The field reproduces the moved points and is defined off the set.
  EXPECT_LT((rec.r.field.apply(Y) - rec.r.moved).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(CpdNonRigid, RecoversAThinPlateWarpOfASurface3D) {
  const PointSet Y = bumpySurface(1200);  // low-rank kernel (M > denseLimit)
  const ThinPlateWarp warp = randomWarp(Y, 8, 4.0, 31);
  NonRigidOptions o;
  const Recovery rec = recover(Y, warp, o, 4);
  std::printf("3D surface, 1200 points, 30 %% missing, 10 %% outliers: mean error %.3f mm -> %.3f mm "
              "(%d iterations, %s, sigma2 %.3g mm^2, rank %d, trace residual %.2e)\n",
              rec.before, rec.after, rec.r.stats.iterations, rec.r.stats.stop.c_str(), rec.r.stats.sigma2,
              rec.r.rank, rec.r.lowRankTraceResidual);
  EXPECT_NEAR(rec.before, 4.0, 1e-9);
  EXPECT_LT(rec.after, 1.0);  // measured 0.72 mm
  EXPECT_LT(rec.r.rank, 1200);
  EXPECT_LT((rec.r.field.apply(Y) - rec.r.moved).cwiseAbs().maxCoeff(), 1e-9);
  // Points off the set (midpoints between each sample and its nearest neighbour) move like
  // their neighbours.
  PointSet mid(Y.rows(), 3);
  for (Eigen::Index i = 0; i < Y.rows(); ++i) {
    Eigen::VectorXd d2 = (Y.rowwise() - Y.row(i)).rowwise().squaredNorm();
    d2[i] = 1e300;
    Eigen::Index j;
    d2.minCoeff(&j);
    mid.row(i) = 0.5 * (Y.row(i) + Y.row(j));
  }
  const double offErr = meanRowDistance(rec.r.field.apply(mid), warp(mid));
  std::printf("  field at 1200 points off the set: mean error %.3f mm\n", offErr);
  EXPECT_LT(offErr, 1.2 * rec.after);
}

TEST(CpdNonRigid, DenseAndLowRankKernelsAgree) {
  const PointSet Y = bumpySurface(500);
  const ThinPlateWarp warp = randomWarp(Y, 8, 4.0, 41);
  NonRigidOptions dense, nys, rnd;
  dense.kernel = KernelMode::Dense;
  nys.kernel = rnd.kernel = KernelMode::LowRank;
  nys.lowRank.maxRank = rnd.lowRank.maxRank = 100;
  rnd.lowRank.method = LowRankMethod::Randomized;
  const Recovery a = recover(Y, warp, dense, 42), b = recover(Y, warp, nys, 42), c = recover(Y, warp, rnd, 42);
  const double dn = meanRowDistance(a.r.moved, b.r.moved), dr = meanRowDistance(a.r.moved, c.r.moved);
  std::printf("500 points: dense error %.4f mm (%d it), Nystrom %.4f mm (rank %d, %d it), randomized %.4f mm "
              "(rank %d, %d it); mean |dense - Nystrom| %.2e mm, |dense - randomized| %.2e mm\n",
              a.after, a.r.stats.iterations, b.after, b.r.rank, b.r.stats.iterations, c.after, c.r.rank,
              c.r.stats.iterations, dn, dr);
  EXPECT_LT(dn, 0.02);
  EXPECT_LT(dr, 0.02);
}

TEST(CpdNonRigid, ResultsDoNotDependOnTheUnit) {
  // The same contour and data in mm and in m: CPD normalises internally, so the moved points
  // scale by 1000 and sigma2 by 1e6 up to round-off.
  const PointSet Y = contour(200);
  const PointSet X = addOutliers(dropRandom(randomWarp(Y, 6, 4.0, 51)(Y), 0.3, 52), Y, 0.1, 53);
  const NonRigidResult mm = cpdNonRigid(X, Y), m = cpdNonRigid(X * 1e-3, Y * 1e-3);
  const double dMoved = (m.moved * 1e3 - mm.moved).cwiseAbs().maxCoeff();
  const double dField = (m.field.displacement(X * 1e-3) * 1e3 - mm.field.displacement(X)).cwiseAbs().maxCoeff();
  std::printf("mm vs m: %d / %d iterations, max |moved_m * 1000 - moved_mm| = %.2e mm, field %.2e mm, sigma2 ratio %.12f\n",
              mm.stats.iterations, m.stats.iterations, dMoved, dField, m.stats.sigma2 * 1e6 / mm.stats.sigma2);
  EXPECT_EQ(mm.stats.iterations, m.stats.iterations);
  EXPECT_LT(dMoved, 1e-8);
  EXPECT_LT(dField, 1e-8);
  EXPECT_NEAR(m.stats.sigma2 * 1e6 / mm.stats.sigma2, 1.0, 1e-9);
  RigidOptions ro;
  const RigidResult rmm = cpdRigid(X, Y, ro), rm = cpdRigid(X * 1e-3, Y * 1e-3, ro);
  EXPECT_LT((rm.R - rmm.R).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((rm.t * 1e3 - rmm.t).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(CpdNonRigid, WarnsWhenTheLowRankKernelIsTooShort) {
  const PointSet Y = bumpySurface(800);
  NonRigidOptions o;
  o.beta = 0.3;
  o.kernel = KernelMode::LowRank;
  o.lowRank.maxRank = 20;
  o.maxIterations = 3;
  std::ostringstream log;
  std::ostream* old = orosim::core::setLogStream(&log);
  const NonRigidResult r = cpdNonRigid(Y, Y, o);
  orosim::core::setLogStream(old);
  std::printf("beta 0.3, 20 eigenpairs of 800: trace residual %.1f; log: %s", r.lowRankTraceResidual, log.str().c_str());
  EXPECT_EQ(r.rank, 20);
  EXPECT_GT(r.lowRankTraceResidual, 0.8);  // 1e-3 M, the warning threshold
  EXPECT_NE(log.str().find("stopped at maxRank 20"), std::string::npos);
}
