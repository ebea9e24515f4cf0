// Per-exciter activation weights in the tracking QP: Q gains wa * r_k on its diagonal (and
// nothing else changes), a large r_k drives that exciter's activation towards 0 while the
// others take over, and wrong sizes or negative weights are InputErrors.
#include <gtest/gtest.h>

#include "inverse/box_qp.h"
#include "inverse/qp.h"
#include "src/core/error.h"

using namespace orosim;

TEST(InverseWeights, PerExciterActivationWeightsScaleWaOnQsDiagonal) {
  // Two exciters with the same response: without weights they share the work equally.
  Eigen::MatrixXd H(3, 2);
  H << 1, 1, 2, 2, 0.5, 0.5;
  const Eigen::VectorXd b = H.col(0) * 0.6;
  inverse::TrackingQpParams p;
  p.wm = 1;
  p.wa = 1e-3;
  const inverse::BoxQp q0 = inverse::formTrackingQp(H, b, Eigen::VectorXd(), Eigen::VectorXd(), p);
  p.activationWeights = Eigen::Vector2d(1.0, 50.0);
  const inverse::BoxQp q1 = inverse::formTrackingQp(H, b, Eigen::VectorXd(), Eigen::VectorXd(), p);
  EXPECT_NEAR(q1.Q(0, 0) - q0.Q(0, 0), 0.0, 1e-15);
  EXPECT_NEAR(q1.Q(1, 1) - q0.Q(1, 1), 49 * 1e-3, 1e-15);
  EXPECT_EQ(q1.Q(0, 1), q0.Q(0, 1));
  EXPECT_EQ(q1.c, q0.c);
  inverse::ProjectedNewtonQpSolver s;
  const Eigen::VectorXd a0 = s.solve(q0).a, a1 = s.solve(q1).a;
  EXPECT_NEAR(a0[0], a0[1], 1e-12);
  // Minimiser by hand: stationarity k (a0 + a1 - 0.6) + wa r_i a_i = 0 with k = |h|^2.
  const double k = H.col(0).squaredNorm(), wa = 1e-3;
  // The 2 x 2 stationarity system, solved directly (both activations are inside the box).
  Eigen::Matrix2d M;
  M << k + wa, k, k, k + 50 * wa;
  const Eigen::Vector2d exact = M.ldlt().solve(Eigen::Vector2d(0.6 * k, 0.6 * k));
  EXPECT_NEAR(a1[0], exact[0], 1e-12);
  EXPECT_NEAR(a1[1], exact[1], 1e-12);
  EXPECT_LT(a1[1], 0.05 * a1[0]);
  p.activationWeights = Eigen::Vector3d(1, 1, 1);
  EXPECT_THROW(inverse::formTrackingQp(H, b, Eigen::VectorXd(), Eigen::VectorXd(), p), InputError);
  p.activationWeights = Eigen::Vector2d(1, -1);
  EXPECT_THROW(inverse::formTrackingQp(H, b, Eigen::VectorXd(), Eigen::VectorXd(), p), InputError);
}
