// The blockwise / grid-truncated E-step against the posterior matrix written out from eq. 7,
// and the low-rank kernels against a dense eigendecomposition.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <random>

#include "registration/cpd_estep.h"
#include "registration/gaussian_kernel.h"

using namespace orosim::registration;

namespace {

PointSet randomPoints(int n, int d, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd;
  PointSet p(n, d);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) p(i, j) = nd(rng);
  return p;
}

// P(m, n) straight from Myronenko & Song eq. 7, one entry at a time.
Eigen::MatrixXd posteriorByDefinition(const PointSet& X, const PointSet& T, double s2, double w) {
  const double pi = 3.14159265358979323846;
  const int N = static_cast<int>(X.rows()), M = static_cast<int>(T.rows()), D = static_cast<int>(X.cols());
  const double c = std::pow(2 * pi * s2, D / 2.0) * w / (1 - w) * M / N;
  Eigen::MatrixXd P(M, N);
  for (int n = 0; n < N; ++n) {
    double den = c;
    for (int m = 0; m < M; ++m) den += std::exp(-(X.row(n) - T.row(m)).squaredNorm() / (2 * s2));
    for (int m = 0; m < M; ++m) P(m, n) = std::exp(-(X.row(n) - T.row(m)).squaredNorm() / (2 * s2)) / den;
  }
  return P;
}

}  // namespace

TEST(CpdEStep, DenseAndGridMatchTheDefinition) {
  for (int D : {2, 3}) {
    const PointSet X = randomPoints(300, D, 1), T = randomPoints(250, D, 2);
    for (double s2 : {4.0, 0.05, 0.002}) {
      const Eigen::MatrixXd P = posteriorByDefinition(X, T, s2, 0.1);
      for (double trunc : {0.0, 1e-12}) {
        const EStep e = cpdEStep(X, T, s2, 0.1, trunc, true);
        const double eP1 = (e.P1 - P.rowwise().sum()).cwiseAbs().maxCoeff();
        const double ePt1 = (e.Pt1 - P.colwise().sum().transpose()).cwiseAbs().maxCoeff();
        const double ePX = (e.PX - P * X).cwiseAbs().maxCoeff();
        std::printf("D=%d sigma2=%g truncation=%g grid=%d pairs=%.0f: |dP1| %.1e |dPt1| %.1e |dPX| %.1e\n", D, s2,
                    trunc, e.grid, e.pairs, eP1, ePt1, ePX);
        EXPECT_LT(eP1, 1e-9);
        EXPECT_LT(ePt1, 1e-9);
        EXPECT_LT(ePX, 1e-9);
        EXPECT_NEAR(e.Np, P.sum(), 1e-9);
        if (trunc == 0) {
          EXPECT_FALSE(e.grid);
        }
        for (int n = 0; n < X.rows(); ++n) {
          Eigen::Index m;
          const double pm = P.col(n).maxCoeff(&m);
          EXPECT_NEAR(e.bestP[n], pm, 1e-9);
          if (pm > 1e-6) {
            EXPECT_EQ(e.best[n], m);
          }
        }
      }
      EXPECT_LT((cpdPosterior(X, T, s2, 0.1) - P).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
  // Small sigma2 takes the grid path and visits a small fraction of the pairs.
  const EStep e = cpdEStep(randomPoints(2000, 3, 3), randomPoints(2000, 3, 4), 1e-3, 0.1, 1e-12);
  std::printf("sigma2 1e-3, 2000 x 2000: grid %d, %.2f %% of the pairs evaluated\n", e.grid, 100 * e.pairs / 4e6);
  EXPECT_TRUE(e.grid);
  EXPECT_LT(e.pairs, 0.05 * 4e6);
}

TEST(CpdEStep, NegativeLogLikelihoodTerm) {
  const PointSet X = randomPoints(40, 3, 5), T = randomPoints(30, 3, 6);
  const double s2 = 0.3, w = 0.2, pi = 3.14159265358979323846;
  const double c = std::pow(2 * pi * s2, 1.5) * w / (1 - w) * 30 / 40;
  double L = 0;
  for (int n = 0; n < 40; ++n) {
    double den = c;
    for (int m = 0; m < 30; ++m) den += std::exp(-(X.row(n) - T.row(m)).squaredNorm() / (2 * s2));
    L += std::log(den);
  }
  EXPECT_NEAR(cpdEStep(X, T, s2, w, 0).sumLogDen, L, 1e-10);
  EXPECT_NEAR(cpdEStep(X, T, s2, w, 1e-12).sumLogDen, L, 1e-9);
}

TEST(GaussianKernel, LowRankAgainstDenseEigendecomposition) {
  const PointSet Y = randomPoints(700, 3, 7);
  const double beta = 1.0;
  const Eigen::MatrixXd G = gaussianKernel(Y, Y, beta);
  EXPECT_NEAR(G(3, 5), std::exp(-(Y.row(3) - Y.row(5)).squaredNorm() / 2), 1e-15);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G);
  const Eigen::VectorXd ev = es.eigenvalues().reverse();
  const Eigen::MatrixXd V = Eigen::MatrixXd::Random(700, 3);
  EXPECT_LT((gaussianKernelTimes(Y, Y, beta, V) - G * V).cwiseAbs().maxCoeff(), 1e-10);
  for (LowRankMethod method : {LowRankMethod::Nystrom, LowRankMethod::Randomized}) {
    LowRankSettings s;
    s.method = method;
    s.maxRank = 60;
    const LowRankKernel lr = lowRankGaussianKernel(Y, beta, s);
    const Eigen::Index K = lr.lambda.size();
    const double eigErr = ((lr.lambda - ev.head(K)).array() / ev.head(K).array()).abs().head(20).maxCoeff();
    const Eigen::MatrixXd Gk = lr.Q * lr.lambda.asDiagonal() * lr.Q.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> er(G - Gk);
    const double spec = er.eigenvalues().cwiseAbs().maxCoeff();
    std::printf("%s: K=%ld, max rel. error of the top 20 eigenvalues %.2e, ||G - QLQ'||_2 = %.3e "
                "(lambda_61 of G = %.3e, trace bound %.3e), orthonormality %.1e\n",
                method == LowRankMethod::Nystrom ? "Nystrom" : "randomized", static_cast<long>(K), eigErr, spec,
                ev[60], lr.traceResidual,
                (lr.Q.transpose() * lr.Q - Eigen::MatrixXd::Identity(K, K)).cwiseAbs().maxCoeff());
    EXPECT_EQ(K, 60);
    EXPECT_LT(eigErr, method == LowRankMethod::Nystrom ? 1e-2 : 1e-5);
    EXPECT_LT(spec, 5 * ev[60]);
    EXPECT_LE(spec, lr.traceResidual * 1.0001);
    EXPECT_LT((lr.Q.transpose() * lr.Q - Eigen::MatrixXd::Identity(K, K)).cwiseAbs().maxCoeff(), 1e-8);
    // The continuation off the set reproduces Q L Q' on it: exactly for Nystrom, within the
    // eigen-residual |(G Q - Q L) Q' w| <= ||G - Q L Q'||_2 |w| for the randomized method.
    const Eigen::MatrixXd W = Eigen::MatrixXd::Random(700, 3);
    const Eigen::MatrixXd onSet = gaussianKernelTimes(Y, lr.centres, beta, lr.extension * (lr.Q.transpose() * W));
    const double off = (onSet - Gk * W).cwiseAbs().maxCoeff();
    std::printf("  continuation on the set: max |G~ W - Q L Q' W| = %.2e\n", off);
    if (method == LowRankMethod::Nystrom) {
      EXPECT_LT(off, 1e-9 * (Gk * W).cwiseAbs().maxCoeff());
    } else {
      EXPECT_LT(off, spec * W.colwise().norm().maxCoeff());
    }
  }
}
