// Non-rigid CPD (Myronenko & Song 2010, fig. 4): T = Y + G W with
//   (G + lambda sigma2 d(P1)^-1) W = d(P1)^-1 P X - Y,
// solved densely as (d(P1) G + lambda sigma2 I) W = P X - d(P1) Y for small M, and through
// the low-rank kernel G ~ Q L Q' by the Woodbury identity for large M (sec. 6):
//   W = (R - d(P1) Q (lambda sigma2 L^-1 + Q' d(P1) Q)^-1 Q' R) / (lambda sigma2),
//   R = P X - d(P1) Y, and G W ~ Q L (Q' W) in O(M K^2).
#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "registration/cpd.h"
#include "registration/cpd_em.h"
#include "src/core/error.h"
#include "src/core/log.h"

namespace orosim::registration {

PointSet DisplacementField::displacement(const PointSet& z) const {
  if (z.cols() != centres.cols())
    throw InputError("DisplacementField: points have " + std::to_string(z.cols()) + " coordinates, the field " +
                     std::to_string(centres.cols()));
  return normalisation.scale * gaussianKernelTimes(normalisation.apply(z), centres, beta, coefficients);
}

NonRigidResult cpdNonRigid(const PointSet& X, const PointSet& Y, const NonRigidOptions& o) {
  if (!(o.beta > 0) || !std::isfinite(o.beta)) throw InputError("cpdNonRigid: beta must be > 0, got " + std::to_string(o.beta));
  if (!(o.lambda > 0) || !std::isfinite(o.lambda))
    throw InputError("cpdNonRigid: lambda must be > 0, got " + std::to_string(o.lambda));
  const detail::Problem pb = detail::prepare(X, Y, o, "cpdNonRigid");
  const Normalisation& nz = pb.nz;
  const PointSet &Xn = pb.Xn, &Yn = pb.Yn;
  const Eigen::Index M = Y.rows(), D = Y.cols();
  double sigma2 = pb.sigma2;
  const bool dense = o.kernel == KernelMode::Dense || (o.kernel == KernelMode::Auto && M <= o.denseLimit);

  NonRigidResult r;
  Eigen::MatrixXd G;
  LowRankKernel lr;
  if (dense) {
    G = gaussianKernel(Yn, Yn, o.beta);
    r.rank = static_cast<int>(M);
  } else {
    lr = lowRankGaussianKernel(Yn, o.beta, o.lowRank);
    r.rank = static_cast<int>(lr.lambda.size());
    r.lowRankTraceResidual = lr.traceResidual;
    if (r.rank >= o.lowRank.maxRank && lr.traceResidual > 1e-3 * static_cast<double>(M))
      core::logWarn() << "cpdNonRigid: the low-rank kernel stopped at maxRank " << o.lowRank.maxRank
                      << " with trace residual " << lr.traceResidual << " (of " << M
                      << "): beta " << o.beta << " needs more eigenpairs for an accurate kernel";
  }
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(M, D);
  PointSet T = Yn;
  r.stats = detail::runEm(Xn, T, sigma2, o, [&](const EStep& e, PointSet& Tm, double& s2) {
    const double c = o.lambda * s2;
    const Eigen::MatrixXd Rhs = e.PX - e.P1.asDiagonal() * Yn;
    Eigen::MatrixXd GW;
    if (dense) {
      Eigen::MatrixXd A = e.P1.asDiagonal() * G;
      A.diagonal().array() += c;
      W = A.partialPivLu().solve(Rhs);
      GW = G * W;
    } else {
      const Eigen::MatrixXd PQ = e.P1.asDiagonal() * lr.Q;
      Eigen::MatrixXd S = lr.Q.transpose() * PQ;
      S.diagonal() += c * lr.lambda.cwiseInverse();
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
      if (ldlt.info() != Eigen::Success) throw NumericalError("cpdNonRigid: low-rank M-step system is singular");
      W = (Rhs - PQ * ldlt.solve(lr.Q.transpose() * Rhs)) / c;
      GW = lr.Q * (lr.lambda.asDiagonal() * (lr.Q.transpose() * W));
    }
    Tm = Yn + GW;
    // sigma2 = (tr(X' d(Pt1) X) - 2 tr((PX)' T) + tr(T' d(P1) T)) / (Np D)
    const double xPx = (Xn.array().square().colwise() * e.Pt1.array()).sum();
    const double tPt = (Tm.array().square().colwise() * e.P1.array()).sum();
    s2 = (xPx - 2 * (e.PX.array() * Tm.array()).sum() + tPt) / (e.Np * static_cast<double>(D));
    if (s2 <= 0) s2 = o.minSigma2;  // round-off at an exact fit: ends the loop at the floor
    return 0.5 * o.lambda * (W.array() * GW.array()).sum();
  });
  detail::finishStats(r.stats, Xn, T, sigma2, o, nz);
  r.W = W;
  r.field.normalisation = nz;
  r.field.beta = o.beta;
  if (dense) {
    r.field.centres = Yn;
    r.field.coefficients = W;
  } else {
    r.field.centres = lr.centres;
    r.field.coefficients = lr.extension * (lr.Q.transpose() * W);
  }
  r.moved = nz.undo(T);
  return r;
}

}  // namespace orosim::registration
