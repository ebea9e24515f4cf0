#include "inverse/qp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "src/core/error.h"

namespace orosim::inverse {

namespace {

std::string sizeText(Eigen::Index r, Eigen::Index c) {
  std::ostringstream s;
  s << r << " x " << c;
  return s.str();
}

void requireFinite(const Eigen::MatrixXd& M, const char* what) {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (!std::isfinite(M(i, j))) {
        std::ostringstream s;
        s << "inverse QP: " << what << " has a non-finite entry (" << M(i, j) << ") at ("
          << i << ", " << j << ")";
        throw InputError(s.str());
      }
}

void requireFinite(const Eigen::VectorXd& v, const char* what) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) {
      std::ostringstream s;
      s << "inverse QP: " << what << " has a non-finite entry (" << v[i] << ") at index " << i;
      throw InputError(s.str());
    }
}

void requireWeight(double x, const char* name) {
  if (!std::isfinite(x) || x < 0) {
    std::ostringstream s;
    s << "inverse QP: weight " << name << " must be finite and >= 0, got " << x;
    throw InputError(s.str());
  }
}

}  // namespace

double trackingNormalisationFactor(const Eigen::MatrixXd& H, const Eigen::VectorXd& w) {
  if (w.size() != 0 && w.size() != H.rows())
    throw InputError("inverse QP: W has " + std::to_string(w.size()) + " weights, expected " +
                     std::to_string(H.rows()) + " (one per row of H) or none");
  const double fro2 = w.size() == 0 ? H.squaredNorm() : (w.asDiagonal() * H).squaredNorm();
  if (!(fro2 > 0) || !std::isfinite(fro2))
    throw InputError("inverse QP: cannot normalise the tracking weight: ||W H||_F^2 = " +
                     std::to_string(fro2) + " (expected finite and > 0)");
  return static_cast<double>(H.cols()) / fro2;
}

BoxQp formTrackingQp(const Eigen::MatrixXd& H, const Eigen::VectorXd& b,
                     const Eigen::VectorXd& w, const Eigen::VectorXd& aPrev,
                     const TrackingQpParams& p) {
  const Eigen::Index m = H.rows(), n = H.cols();
  if (n < 1) throw InputError("inverse QP: H has no columns (expected one per exciter)");
  if (b.size() != m)
    throw InputError("inverse QP: b has " + std::to_string(b.size()) + " entries, expected " +
                     std::to_string(m) + " (rows of H, which is " + sizeText(m, n) + ")");
  if (w.size() != 0 && w.size() != m)
    throw InputError("inverse QP: W has " + std::to_string(w.size()) + " weights, expected " +
                     std::to_string(m) + " (one per row of H) or none");
  requireWeight(p.wm, "wm");
  requireWeight(p.wa, "wa");
  requireWeight(p.wd, "wd");
  if (p.wd > 0 && !(std::isfinite(p.h) && p.h > 0))
    throw InputError("inverse QP: step h must be finite and > 0 when wd > 0, got " +
                     std::to_string(p.h));
  if (aPrev.size() != n && !(p.wd == 0 && aPrev.size() == 0))
    throw InputError("inverse QP: a_prev has " + std::to_string(aPrev.size()) +
                     " entries, expected " + std::to_string(n) + " (columns of H)");
  if (std::isnan(p.lower) || std::isnan(p.upper) || p.lower > p.upper ||
      p.lower == std::numeric_limits<double>::infinity() ||
      p.upper == -std::numeric_limits<double>::infinity())
    throw InputError("inverse QP: activation bounds must satisfy lower <= upper, got [" +
                     std::to_string(p.lower) + ", " + std::to_string(p.upper) + "]");
  requireFinite(H, "H");
  requireFinite(b, "b");
  for (Eigen::Index i = 0; i < w.size(); ++i)
    if (!std::isfinite(w[i]) || w[i] < 0)
      throw InputError("inverse QP: W weight " + std::to_string(i) + " must be finite and >= 0, got " +
                       std::to_string(w[i]));
  requireFinite(aPrev, "a_prev");
  if (p.activationWeights.size() != 0 && p.activationWeights.size() != n)
    throw InputError("inverse QP: " + std::to_string(p.activationWeights.size()) + " per-exciter activation weights, expected " +
                     std::to_string(n) + " (columns of H) or none");
  for (Eigen::Index i = 0; i < p.activationWeights.size(); ++i)
    if (!std::isfinite(p.activationWeights[i]) || p.activationWeights[i] < 0)
      throw InputError("inverse QP: per-exciter activation weight " + std::to_string(i) + " must be finite and >= 0, got " +
                       std::to_string(p.activationWeights[i]));

  // A = W H and W b, formed once.
  Eigen::MatrixXd A;
  Eigen::VectorXd wb;
  if (w.size() == 0) {
    A = H;
    wb = b;
  } else {
    A = w.asDiagonal() * H;
    wb = w.cwiseProduct(b);
  }

  BoxQp qp;
  qp.Q = Eigen::MatrixXd::Zero(n, n);
  qp.Q.selfadjointView<Eigen::Lower>().rankUpdate(A.transpose());  // A'A, lower triangle
  double wm = p.wm;
  if (p.normalisation == TrackingNormalisation::ResponseNorm) {
    const double fro2 = qp.Q.diagonal().sum();  // trace(A'A) = ||W H||_F^2
    if (!(fro2 > 0) || !std::isfinite(fro2))
      throw InputError("inverse QP: cannot normalise the tracking weight: ||W H||_F^2 = " +
                       std::to_string(fro2) + " (expected finite and > 0)");
    wm *= static_cast<double>(n) / fro2;
  }
  const double rate = p.wd > 0 ? p.wd / (p.h * p.h) : 0.0;
  qp.Q.triangularView<Eigen::Lower>() *= wm;
  if (p.activationWeights.size() == n)
    qp.Q.diagonal().array() += p.wa * p.activationWeights.array() + rate;
  else
    qp.Q.diagonal().array() += p.wa + rate;
  qp.Q.triangularView<Eigen::StrictlyUpper>() = qp.Q.transpose().triangularView<Eigen::StrictlyUpper>();

  qp.c.noalias() = -wm * (A.transpose() * wb);
  qp.constant = 0.5 * wm * wb.squaredNorm();
  if (rate > 0) {
    qp.c.noalias() -= rate * aPrev;
    qp.constant += 0.5 * rate * aPrev.squaredNorm();
  }
  qp.lower = Eigen::VectorXd::Constant(n, p.lower);
  qp.upper = Eigen::VectorXd::Constant(n, p.upper);
  requireFinite(qp.Q, "Q (formed)");
  requireFinite(qp.c, "c (formed)");
  return qp;
}

void validateBoxQp(const BoxQp& qp, const Eigen::VectorXd& a0) {
  validateBoxQp(qp);
  if (a0.size() != 0 && a0.size() != qp.c.size())
    throw InputError("inverse QP: starting point has " + std::to_string(a0.size()) + " entries, expected " +
                     std::to_string(qp.c.size()));
}

void validateBoxQp(const BoxQp& qp) {
  const Eigen::Index n = qp.Q.rows();
  if (n < 1) throw InputError("inverse QP: Q is empty (expected n x n with n >= 1)");
  if (qp.Q.cols() != n)
    throw InputError("inverse QP: Q is " + sizeText(qp.Q.rows(), qp.Q.cols()) + ", expected square");
  if (qp.c.size() != n)
    throw InputError("inverse QP: c has " + std::to_string(qp.c.size()) + " entries, expected " +
                     std::to_string(n));
  if (qp.lower.size() != n)
    throw InputError("inverse QP: lower has " + std::to_string(qp.lower.size()) +
                     " entries, expected " + std::to_string(n));
  if (qp.upper.size() != n)
    throw InputError("inverse QP: upper has " + std::to_string(qp.upper.size()) +
                     " entries, expected " + std::to_string(n));
  requireFinite(qp.Q, "Q");
  requireFinite(qp.c, "c");
  const double inf = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double l = qp.lower[i], u = qp.upper[i];
    if (std::isnan(l) || std::isnan(u) || l > u || l == inf || u == -inf) {
      std::ostringstream s;
      s << "inverse QP: bounds of variable " << i << " are [" << l << ", " << u
        << "], expected lower <= upper, lower < +inf, upper > -inf";
      throw InputError(s.str());
    }
  }
  const double scale = std::max(1e-300, qp.Q.cwiseAbs().maxCoeff());
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 1; i < n; ++i)
      if (std::abs(qp.Q(i, j) - qp.Q(j, i)) > 1e-10 * scale) {
        std::ostringstream s;
        s << "inverse QP: Q is not symmetric: Q(" << i << ", " << j << ") = " << qp.Q(i, j)
          << " but Q(" << j << ", " << i << ") = " << qp.Q(j, i);
        throw InputError(s.str());
      }
  const double diagScale = std::max(1e-300, qp.Q.diagonal().cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < n; ++i)
    if (qp.Q(i, i) < -1e-10 * diagScale) {
      std::ostringstream s;
      s << "inverse QP: Q is not positive semi-definite: Q(" << i << ", " << i
        << ") = " << qp.Q(i, i);
      throw InputError(s.str());
    }
  Eigen::LDLT<Eigen::MatrixXd> ldlt(qp.Q);
  if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() < -1e-10 * diagScale) {
    std::ostringstream s;
    s << "inverse QP: Q is not positive semi-definite (an LDLT pivot is "
      << ldlt.vectorD().minCoeff() << ", max |Q_ii| is " << diagScale << ")";
    throw InputError(s.str());
  }
}

double qpObjective(const BoxQp& qp, const Eigen::VectorXd& a) {
  return 0.5 * a.dot(qp.Q.selfadjointView<Eigen::Lower>() * a) + qp.c.dot(a);
}

double qpKktResidual(const BoxQp& qp, const Eigen::VectorXd& a) {
  const Eigen::Index n = qp.c.size();
  if (a.size() != n) return std::numeric_limits<double>::infinity();
  const Eigen::VectorXd g = qp.Q.selfadjointView<Eigen::Lower>() * a + qp.c;
  double r = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double l = qp.lower[i], u = qp.upper[i];
    if (!std::isfinite(a[i]) || a[i] < l - 1e-12 * std::max(1.0, std::abs(l)) ||
        a[i] > u + 1e-12 * std::max(1.0, std::abs(u)))
      return std::numeric_limits<double>::infinity();
    const double p = std::clamp(a[i] - g[i], l, u);
    r = std::max(r, std::abs(a[i] - p));
  }
  return r;
}

}  // namespace orosim::inverse
