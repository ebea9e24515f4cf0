// Rigid (similarity) and affine CPD, Myronenko & Song 2010 figs. 2 and 3, plus the helpers
// shared with the non-rigid variant.
#include <Eigen/LU>
#include <Eigen/SVD>

#include "registration/cpd.h"
#include "registration/cpd_em.h"
#include "src/core/error.h"

namespace orosim::registration {

namespace detail {

void validateCpd(const PointSet& X, const PointSet& Y, const CpdOptions& o, const std::string& what) {
  validatePointSet(X, what + " data set X", 1);
  validatePointSet(Y, what + " moving set Y", 2);
  if (X.cols() != Y.cols())
    throw InputError(what + ": data set X has " + std::to_string(X.cols()) + " coordinates per point, moving set Y " +
                     std::to_string(Y.cols()));
  if (!(o.w >= 0 && o.w < 1)) throw InputError(what + ": outlier weight w must be in [0, 1), got " + std::to_string(o.w));
  if (o.maxIterations < 1) throw InputError(what + ": maxIterations must be >= 1");
  if (!(o.tolerance >= 0)) throw InputError(what + ": tolerance must be >= 0");
  if (!(o.sigma2 >= 0) || !std::isfinite(o.sigma2)) throw InputError(what + ": initial sigma2 must be finite and >= 0");
  if (!(o.minSigma2 > 0)) throw InputError(what + ": minSigma2 must be > 0");
  if (!(o.truncation >= 0 && o.truncation < 1)) throw InputError(what + ": truncation must be in [0, 1)");
}

double initialSigma2(const PointSet& X, const PointSet& Y) {
  const double N = static_cast<double>(X.rows()), M = static_cast<double>(Y.rows());
  const Eigen::RowVectorXd sx = X.colwise().sum(), sy = Y.colwise().sum();
  const double s = M * X.squaredNorm() + N * Y.squaredNorm() - 2 * sx.dot(sy);
  return s / (static_cast<double>(X.cols()) * M * N);
}

double startSigma2(const PointSet& Xn, const PointSet& Yn, const CpdOptions& o, const Normalisation& nz) {
  const double s2 = o.sigma2 > 0 ? o.sigma2 / (nz.scale * nz.scale) : initialSigma2(Xn, Yn);
  if (!(s2 > 0)) throw InputError("CPD: initial sigma2 is 0 (X and Y are one and the same point)");
  return s2;
}

Problem prepare(const PointSet& X, const PointSet& Y, const CpdOptions& o, const std::string& what) {
  validateCpd(X, Y, o, what);
  Problem p;
  p.nz = Normalisation::of(Y);
  p.Xn = p.nz.apply(X);
  p.Yn = p.nz.apply(Y);
  p.sigma2 = startSigma2(p.Xn, p.Yn, o, p.nz);
  return p;
}

void finishStats(CpdStats& st, const PointSet& Xn, const PointSet& T, double sigma2, const CpdOptions& o,
                 const Normalisation& nz) {
  if (o.correspondences) {
    EStep e = cpdEStep(Xn, T, sigma2, o.w, o.truncation, true);
    st.P1 = std::move(e.P1);
    st.Pt1 = std::move(e.Pt1);
    st.best = std::move(e.best);
    st.bestP = std::move(e.bestP);
  }
  st.sigma2 = sigma2 * nz.scale * nz.scale;
}

}  // namespace detail

namespace {

// Weighted centroids and the cross-covariance terms every linear M-step needs.
struct Moments {
  Eigen::RowVectorXd mux, muy;
  Eigen::MatrixXd A;    // X^ P' Y^  (D x D)
  Eigen::MatrixXd YPY;  // Y^' d(P1) Y^
  double xPx = 0;       // tr(X^' d(Pt1) X^)
};

Moments moments(const EStep& e, const PointSet& X, const PointSet& Y) {
  Moments m;
  m.mux = (e.Pt1.transpose() * X) / e.Np;
  m.muy = (e.P1.transpose() * Y) / e.Np;
  m.A = e.PX.transpose() * Y - e.Np * m.mux.transpose() * m.muy;
  m.YPY = Y.transpose() * e.P1.asDiagonal() * Y - e.Np * m.muy.transpose() * m.muy;
  m.xPx = (X.array().square().colwise() * e.Pt1.array()).sum() - e.Np * m.mux.squaredNorm();
  return m;
}

}  // namespace

PointSet RigidResult::apply(const PointSet& p) const { return ((s * p * R.transpose()).rowwise() + t.transpose()); }
PointSet AffineResult::apply(const PointSet& p) const { return ((p * B.transpose()).rowwise() + t.transpose()); }

RigidResult cpdRigid(const PointSet& X, const PointSet& Y, const RigidOptions& o) {
  const detail::Problem pb = detail::prepare(X, Y, o, "cpdRigid");
  const Eigen::Index D = X.cols();
  double sigma2 = pb.sigma2;
  Eigen::MatrixXd R = Eigen::MatrixXd::Identity(D, D);
  double s = 1;
  Eigen::RowVectorXd t = Eigen::RowVectorXd::Zero(D);
  PointSet T = pb.Yn;
  const double ND = static_cast<double>(D);
  RigidResult r;
  r.stats = detail::runEm(pb.Xn, T, sigma2, o, [&](const EStep& e, PointSet& Tm, double& s2) {
    const Moments m = moments(e, pb.Xn, pb.Yn);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(m.A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::MatrixXd C = Eigen::MatrixXd::Identity(D, D);
    C(D - 1, D - 1) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
    R = svd.matrixU() * C * svd.matrixV().transpose();
    const double trAR = (m.A.transpose() * R).trace(), trY = m.YPY.trace();
    if (o.scale) {
      s = trAR / trY;
      s2 = (m.xPx - s * trAR) / (e.Np * ND);
    } else {
      s2 = (m.xPx - 2 * trAR + trY) / (e.Np * ND);
    }
    t = m.mux - s * m.muy * R.transpose();
    Tm = (s * pb.Yn * R.transpose()).rowwise() + t;
    return 0.0;
  });
  detail::finishStats(r.stats, pb.Xn, T, sigma2, o, pb.nz);
  // x = s R y + t in normalised coordinates -> input units.
  r.R = R;
  r.s = s;
  r.t = (pb.nz.scale * t + pb.nz.shift - s * pb.nz.shift * R.transpose()).transpose();
  r.moved = pb.nz.undo(T);
  return r;
}

AffineResult cpdAffine(const PointSet& X, const PointSet& Y, const AffineOptions& o) {
  const detail::Problem pb = detail::prepare(X, Y, o, "cpdAffine");
  const Eigen::Index D = X.cols();
  double sigma2 = pb.sigma2;
  Eigen::MatrixXd B = Eigen::MatrixXd::Identity(D, D);
  Eigen::RowVectorXd t = Eigen::RowVectorXd::Zero(D);
  PointSet T = pb.Yn;
  AffineResult r;
  r.stats = detail::runEm(pb.Xn, T, sigma2, o, [&](const EStep& e, PointSet& Tm, double& s2) {
    const Moments m = moments(e, pb.Xn, pb.Yn);
    Eigen::FullPivLU<Eigen::MatrixXd> lu(m.YPY);
    if (!lu.isInvertible())
      throw NumericalError("cpdAffine: the matched part of Y is degenerate (its weighted covariance is singular)");
    B = m.A * lu.inverse();
    t = m.mux - m.muy * B.transpose();
    s2 = (m.xPx - (m.A * B.transpose()).trace()) / (e.Np * static_cast<double>(D));
    Tm = (pb.Yn * B.transpose()).rowwise() + t;
    return 0.0;
  });
  detail::finishStats(r.stats, pb.Xn, T, sigma2, o, pb.nz);
  r.B = B;
  r.t = (pb.nz.scale * t + pb.nz.shift - pb.nz.shift * B.transpose()).transpose();
  r.moved = pb.nz.undo(T);
  return r;
}

}  // namespace orosim::registration
