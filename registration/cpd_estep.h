// The CPD E-step without the M x N posterior matrix. For data X (N x D), GMM centroids T
// (M x D), variance sigma2 and outlier weight w (Myronenko & Song 2010, eq. 7):
//   P(m|x_n) = exp(-|x_n - t_m|^2 / 2 sigma2) / (sum_k exp(-|x_n - t_k|^2 / 2 sigma2) + c),
//   c = (2 pi sigma2)^(D/2) w / (1 - w) M / N,
// it returns P1 = P 1 (M), Pt1 = P' 1 (N), PX = P X (M x D) and Np = 1' P 1, accumulated one
// data point at a time. Gaussian terms below `truncation` times min(1, c) (so below that
// fraction of their point's denominator) are dropped by
// searching a uniform grid on T when that visits fewer pairs than the dense sweep; with
// truncation = 0 every pair is evaluated. A data point whose every term underflows (only
// possible with w = 0) gets no correspondence (Pt1 = 0).
#pragma once
#include <Eigen/Core>

#include "registration/point_set.h"

namespace orosim::registration {

struct EStep {
  Eigen::VectorXd P1;   // M: total posterior of each centroid
  Eigen::VectorXd Pt1;  // N: probability that x_n is not an outlier
  Eigen::MatrixXd PX;   // M x D
  double Np = 0;        // sum of P1
  double sumLogDen = 0; // sum_n log(sum_m exp(.) + c): the data term of the negative log-likelihood
  // With wantBest: the most probable centroid of each data point and its posterior (-1 / 0
  // when the point has no correspondence).
  Eigen::VectorXi best;
  Eigen::VectorXd bestP;
  bool grid = false;        // true when the truncated grid search was used
  double pairs = 0;         // kernel evaluations
};

EStep cpdEStep(const PointSet& X, const PointSet& T, double sigma2, double w, double truncation,
               bool wantBest = false);

// The dense M x N posterior matrix (for small sets and tests; 8 M N bytes).
Eigen::MatrixXd cpdPosterior(const PointSet& X, const PointSet& T, double sigma2, double w);

// Outlier constant c of the denominator.
double cpdOutlierConstant(int D, int M, int N, double sigma2, double w);

}  // namespace orosim::registration
