#include "registration/gaussian_kernel.h"

#include "registration/fast_exp.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <random>

#include "src/core/error.h"

namespace orosim::registration {

namespace {

// Kernel values of one point a against all rows of B into k.
void kernelRow(const PointSet& B, const double* a, double k2, Eigen::ArrayXd& k) {
  k = (B.col(0).array() - a[0]).square();
  for (Eigen::Index d = 1; d < B.cols(); ++d) k += (B.col(d).array() - a[d]).square();
  k = (k * k2).max(-700.0);
  fastExpInPlace(k.data(), k.size());
}

// Keeps the eigenpairs of a symmetric matrix above tol * largest, at most maxRank, descending.
void topEigenpairs(const Eigen::MatrixXd& S, int maxRank, double tol, Eigen::MatrixXd& V, Eigen::VectorXd& mu) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  if (es.info() != Eigen::Success) throw NumericalError("low-rank Gaussian kernel: eigensolver failed");
  const Eigen::Index n = S.rows();
  const double top = es.eigenvalues()[n - 1];
  Eigen::Index keep = 0;
  while (keep < n && keep < maxRank && es.eigenvalues()[n - 1 - keep] > tol * top) ++keep;
  V = es.eigenvectors().rightCols(keep).rowwise().reverse();
  mu = es.eigenvalues().tail(keep).reverse();
}

}  // namespace

Eigen::MatrixXd gaussianKernel(const PointSet& A, const PointSet& B, double beta) {
  Eigen::MatrixXd G(A.rows(), B.rows());
  Eigen::ArrayXd k;
  const double k2 = -0.5 / (beta * beta);
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    const Eigen::RowVectorXd a = A.row(i);
    kernelRow(B, a.data(), k2, k);
    G.row(i) = k.transpose();
  }
  return G;
}

Eigen::MatrixXd gaussianKernelTimes(const PointSet& A, const PointSet& B, double beta, const Eigen::MatrixXd& V) {
  const Eigen::Index block = 64;
  Eigen::MatrixXd out(A.rows(), V.cols());
  for (Eigen::Index i0 = 0; i0 < A.rows(); i0 += block) {
    const Eigen::Index nb = std::min(block, A.rows() - i0);
    out.middleRows(i0, nb) = gaussianKernel(A.middleRows(i0, nb), B, beta) * V;
  }
  return out;
}

LowRankKernel lowRankGaussianKernel(const PointSet& Y, double beta, const LowRankSettings& s) {
  const Eigen::Index M = Y.rows();
  if (!(beta > 0)) throw InputError("low-rank Gaussian kernel: beta must be > 0, got " + std::to_string(beta));
  if (s.maxRank < 1) throw InputError("low-rank Gaussian kernel: maxRank must be >= 1");
  LowRankKernel lr;
  if (s.method == LowRankMethod::Nystrom) {
    const int ns = s.samples > 0 ? s.samples : static_cast<int>(std::min<Eigen::Index>(M, 2 * s.maxRank));
    lr.centres = selectRows(Y, farthestPointSample(Y, ns));
    const Eigen::MatrixXd C = gaussianKernel(Y, lr.centres, beta);  // M x s
    const Eigen::MatrixXd Wss = gaussianKernel(lr.centres, lr.centres, beta);
    Eigen::MatrixXd V;
    Eigen::VectorXd mu;
    // The pseudo-inverse of the sample kernel keeps what double precision resolves.
    topEigenpairs(Wss, static_cast<int>(Wss.rows()), 1e-12, V, mu);
    const Eigen::MatrixXd Vs = V * mu.cwiseSqrt().cwiseInverse().asDiagonal();  // s x r
    const Eigen::MatrixXd B = C * Vs;                                           // G ~ B B'
    Eigen::MatrixXd U;
    Eigen::VectorXd sig;
    topEigenpairs(B.transpose() * B, s.maxRank, s.relativeTolerance, U, sig);
    lr.extension = Vs * U * sig.cwiseSqrt().cwiseInverse().asDiagonal();  // Q = C extension
    lr.Q = C * lr.extension;
    lr.lambda = sig;
    lr.extension = lr.extension * sig.asDiagonal();  // G~(z, Y) = G(z, S) E Lambda Q'
  } else {
    const int over = s.samples > 0 ? s.samples : 10;
    const Eigen::Index K = std::min<Eigen::Index>(M, s.maxRank + over);
    std::mt19937 rng(20101);
    std::normal_distribution<double> nd;
    Eigen::MatrixXd Om(M, K);
    for (Eigen::Index j = 0; j < K; ++j)
      for (Eigen::Index i = 0; i < M; ++i) Om(i, j) = nd(rng);
    Eigen::MatrixXd Qb = gaussianKernelTimes(Y, Y, beta, Om);
    for (int it = 0; it < s.powerIterations; ++it) {
      Eigen::HouseholderQR<Eigen::MatrixXd> qr(Qb);
      Qb = qr.householderQ() * Eigen::MatrixXd::Identity(M, K);
      Qb = gaussianKernelTimes(Y, Y, beta, Qb);
    }
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(Qb);
    Qb = qr.householderQ() * Eigen::MatrixXd::Identity(M, K);
    const Eigen::MatrixXd S = Qb.transpose() * gaussianKernelTimes(Y, Y, beta, Qb);
    Eigen::MatrixXd U;
    Eigen::VectorXd mu;
    topEigenpairs(0.5 * (S + S.transpose()), s.maxRank, s.relativeTolerance, U, mu);
    lr.Q = Qb * U;
    lr.lambda = mu;
    lr.centres = Y;
    lr.extension = lr.Q;  // G~(z, Y) = G(z, Y) Q Q'
  }
  lr.traceResidual = static_cast<double>(M) - lr.lambda.sum();
  return lr;
}

}  // namespace orosim::registration
