// Coherent Point Drift (Myronenko & Song 2010): rigid (with optional scale), affine and
// non-rigid registration of a moving point set Y (M x D, the GMM centroids, e.g. a template)
// to a data set X (N x D, e.g. a partial noisy segmentation), D = 2 or 3.
//
// Units: any, the same for X and Y (mm typical). Both sets are normalised with Y's centroid
// and RMS radius (registration/point_set.h) and every result is returned in the input unit;
// beta is relative to Y's RMS radius, sigma2 options and results are in input units squared.
// The E-step never stores the M x N posterior (registration/cpd_estep.h). Deterministic.
#pragma once
#include <Eigen/Core>
#include <string>

#include "registration/cpd_estep.h"
#include "registration/gaussian_kernel.h"
#include "registration/point_set.h"

namespace orosim::registration {

struct CpdOptions {
  double w = 0.1;             // outlier weight, 0 <= w < 1
  int maxIterations = 150;
  double tolerance = 1e-5;    // stop when |L - L_prev| <= tolerance |L| (L: negative log-likelihood)
  double sigma2 = 0;          // initial variance (input unit^2); 0: sum |x_n - y_m|^2 / (D M N)
  double minSigma2 = 1e-10;   // normalised units: stop once sigma2 falls below (an exact fit)
  double truncation = 1e-12;  // E-step: terms below truncation * min(1, c) are dropped (0: none)
  bool correspondences = true;  // fill CpdStats' best / bestP with a final E-step
};

struct RigidOptions : CpdOptions {
  bool scale = true;  // estimate the similarity scale s (false: s = 1)
};

struct AffineOptions : CpdOptions {};

enum class KernelMode { Auto, Dense, LowRank };

struct NonRigidOptions : CpdOptions {
  double beta = 2.0;    // kernel width, relative to Y's RMS radius (the paper's normalised units)
  double lambda = 3.0;  // regularisation weight
  KernelMode kernel = KernelMode::Auto;  // Auto: dense G when M <= denseLimit, else low rank
  int denseLimit = 600;
  LowRankSettings lowRank;
};

// What every registration reports. Probabilities refer to the final parameters.
struct CpdStats {
  int iterations = 0;
  bool converged = false;          // tolerance or sigma2 floor reached before maxIterations
  std::string stop;                // "tolerance", "sigma2 floor" or "max iterations"
  double sigma2 = 0;               // final variance, input unit^2
  double negLogLikelihood = 0;     // last objective (normalised units)
  Eigen::VectorXd P1;              // M: posterior mass of each centroid (~0 where data are missing)
  Eigen::VectorXd Pt1;             // N: 1 - outlier probability of each data point
  Eigen::VectorXi best;            // N: most probable centroid of each data point (-1: none)
  Eigen::VectorXd bestP;           // N: its posterior
};

struct RigidResult {
  Eigen::MatrixXd R;     // D x D rotation (det +1)
  double s = 1;          // scale
  Eigen::VectorXd t;     // translation, input unit
  PointSet moved;        // s Y R' + t
  CpdStats stats;
  PointSet apply(const PointSet& p) const;  // s R p + t for each row
};

struct AffineResult {
  Eigen::MatrixXd B;     // D x D
  Eigen::VectorXd t;
  PointSet moved;
  CpdStats stats;
  PointSet apply(const PointSet& p) const;
};

// v(z) = scale * G((z - shift) / scale, centres) coefficients: the non-rigid displacement
// G(z, Y) W of CPD (low rank: its continuation, see gaussian_kernel.h), defined everywhere.
struct DisplacementField {
  Normalisation normalisation;
  double beta = 1;           // normalised units
  PointSet centres;          // normalised
  Eigen::MatrixXd coefficients;
  PointSet displacement(const PointSet& z) const;
  PointSet apply(const PointSet& z) const { return z + displacement(z); }
};

struct NonRigidResult {
  PointSet moved;            // Y + G W
  DisplacementField field;
  Eigen::MatrixXd W;         // M x D kernel weights (normalised units)
  int rank = 0;              // eigenpairs used (M when dense)
  double lowRankTraceResidual = 0;  // M - sum(lambda): error bound of the low-rank kernel
  CpdStats stats;
};

RigidResult cpdRigid(const PointSet& X, const PointSet& Y, const RigidOptions& o = {});
AffineResult cpdAffine(const PointSet& X, const PointSet& Y, const AffineOptions& o = {});
NonRigidResult cpdNonRigid(const PointSet& X, const PointSet& Y, const NonRigidOptions& o = {});

}  // namespace orosim::registration
