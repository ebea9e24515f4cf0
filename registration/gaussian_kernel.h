// The Gaussian kernel of non-rigid CPD, G(a, b) = exp(-|a - b|^2 / (2 beta^2)), its dense
// matrix, products computed in row blocks without storing G, and low-rank approximations
// G ~ Q diag(lambda) Q' of the M x M kernel of one point set (Myronenko & Song 2010, sec. 6):
//   Nystrom:     farthest-point samples S of Y, G ~ G(Y,S) G(S,S)^+ G(S,Y), eigenpairs of that
//                (M s kernel evaluations; no M x M product);
//   Randomized:  subspace iteration with exact blockwise products G V (Halko et al. 2011),
//                Rayleigh-Ritz on the subspace.
// Both approximations are below G in the PSD order up to round-off, so trace(G) - sum(lambda)
// = M - sum(lambda) bounds the spectral error of the approximation from above.
#pragma once
#include <Eigen/Core>

#include "registration/point_set.h"

namespace orosim::registration {

Eigen::MatrixXd gaussianKernel(const PointSet& A, const PointSet& B, double beta);
// G(A, B) V, G evaluated in blocks of rows.
Eigen::MatrixXd gaussianKernelTimes(const PointSet& A, const PointSet& B, double beta, const Eigen::MatrixXd& V);

enum class LowRankMethod { Nystrom, Randomized };

struct LowRankKernel {
  Eigen::MatrixXd Q;       // M x K, orthonormal columns
  Eigen::VectorXd lambda;  // K, descending, positive
  double traceResidual = 0;  // M - sum(lambda) >= ||G - Q diag(lambda) Q'||_2 (approximately)
  // The approximation continued to any point z: G~(z, Y) = G(z, centres) extension Q', so a
  // CPD displacement field G~(z, Y) W = G(z, centres) (extension (Q' W)) is smooth everywhere
  // and equals Q diag(lambda) Q' W on Y (exactly for Nystrom, where centres are the samples
  // and extension is s x K; up to the eigenvector residual for Randomized, centres = Y).
  PointSet centres;
  Eigen::MatrixXd extension;
};

struct LowRankSettings {
  LowRankMethod method = LowRankMethod::Nystrom;
  int maxRank = 200;              // K at most
  double relativeTolerance = 1e-8;  // eigenvalues below this times the largest are dropped
  int samples = 0;                // Nystrom samples (0: min(M, 2 maxRank)); Randomized: oversampling
  int powerIterations = 2;        // Randomized only
};

LowRankKernel lowRankGaussianKernel(const PointSet& Y, double beta, const LowRankSettings& s);

}  // namespace orosim::registration
