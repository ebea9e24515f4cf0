#include "inverse/box_qp.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "src/core/error.h"

namespace orosim::inverse {

namespace {

// Sign-based KKT violation of a point inside the box (projection puts active variables
// exactly on their bounds, so "at a bound" is an exact comparison here).
double kktViolation(const Eigen::VectorXd& x, const Eigen::VectorXd& g, const BoxQp& qp) {
  double v = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double l = qp.lower[i], u = qp.upper[i];
    double e;
    if (l == u) e = 0;
    else if (x[i] <= l) e = std::max(0.0, -g[i]);
    else if (x[i] >= u) e = std::max(0.0, g[i]);
    else e = std::abs(g[i]);
    v = std::max(v, e);
  }
  return v;
}

double kktScale(const BoxQp& qp) {
  return std::max({1.0, qp.c.cwiseAbs().maxCoeff(), qp.Q.diagonal().cwiseAbs().maxCoeff()});
}

}  // namespace

QpResult solveBoxQpActiveSet(const BoxQp& qp, const Eigen::VectorXd& a0, double tolerance) {
  validateBoxQp(qp, a0);
  const Eigen::Index n = qp.c.size();
  const Eigen::MatrixXd Q = qp.Q.selfadjointView<Eigen::Lower>();
  const double tol = tolerance * kktScale(qp);
  Eigen::VectorXd x = a0.size() == n ? a0 : Eigen::VectorXd::Zero(n);
  x = x.cwiseMax(qp.lower).cwiseMin(qp.upper);
  // -1 at lower, +1 at upper, 0 free.
  Eigen::VectorXi at(n);
  for (Eigen::Index i = 0; i < n; ++i) at[i] = x[i] <= qp.lower[i] ? -1 : (x[i] >= qp.upper[i] ? 1 : 0);
  const int maxIterations = static_cast<int>(10 * n + 100);
  for (int it = 0; it < maxIterations; ++it) {
    std::vector<Eigen::Index> F;
    for (Eigen::Index i = 0; i < n; ++i)
      if (at[i] == 0) F.push_back(i);
    const Eigen::Index nf = static_cast<Eigen::Index>(F.size());
    if (nf > 0) {
      // Minimiser of the face: Q_FF y = -(c_F + Q_FW x_W).
      Eigen::MatrixXd QFF(nf, nf);
      Eigen::VectorXd rhs(nf);
      const Eigen::VectorXd g = Q * x + qp.c;
      for (Eigen::Index a = 0; a < nf; ++a) {
        rhs[a] = -g[F[a]];
        for (Eigen::Index b = 0; b < nf; ++b) QFF(a, b) = Q(F[a], F[b]);
      }
      const Eigen::LLT<Eigen::MatrixXd> llt(QFF);
      if (llt.info() != Eigen::Success) throw NumericalError("inverse QP: active set: Q is not positive definite on a face");
      const Eigen::VectorXd p = llt.solve(rhs);  // step from x on the free set
      double alpha = 1;
      Eigen::Index block = -1;
      int side = 0;
      for (Eigen::Index a = 0; a < nf; ++a) {
        const Eigen::Index i = F[a];
        if (p[a] < 0 && x[i] + p[a] < qp.lower[i]) {
          const double s = (qp.lower[i] - x[i]) / p[a];
          if (s < alpha) alpha = s, block = i, side = -1;
        } else if (p[a] > 0 && x[i] + p[a] > qp.upper[i]) {
          const double s = (qp.upper[i] - x[i]) / p[a];
          if (s < alpha) alpha = s, block = i, side = 1;
        }
      }
      for (Eigen::Index a = 0; a < nf; ++a) x[F[a]] += alpha * p[a];
      if (block >= 0) {
        x[block] = side < 0 ? qp.lower[block] : qp.upper[block];
        at[block] = side;
        continue;
      }
    }
    // On the face's minimiser: release the bound with the most negative multiplier.
    const Eigen::VectorXd g = Q * x + qp.c;
    Eigen::Index worst = -1;
    double most = -tol;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (at[i] == 0 || qp.lower[i] == qp.upper[i]) continue;
      const double lambda = at[i] < 0 ? g[i] : -g[i];
      if (lambda < most) most = lambda, worst = i;
    }
    if (worst < 0) {
      QpResult r;
      r.a = x;
      r.iterations = it + 1;
      r.converged = true;
      r.status = "Converged (active set)";
      r.objective = qpObjective(qp, r.a);
      r.kktResidual = qpKktResidual(qp, r.a);
      return r;
    }
    at[worst] = 0;
  }
  throw NumericalError("inverse QP: active set did not terminate in " + std::to_string(maxIterations) + " iterations");
}

QpResult ProjectedNewtonQpSolver::solve(const BoxQp& qp, const Eigen::VectorXd& a0) {
  validateBoxQp(qp, a0);
  const Eigen::Index n = qp.c.size();
  const auto Q = qp.Q.selfadjointView<Eigen::Lower>();
  const double scale = kktScale(qp);
  const double tol = options_.tolerance * scale;
  constexpr double sigma = 1e-4;  // Armijo fraction
  constexpr int maxHalvings = 60;

  if (a0.size() == n) x_ = a0;
  else x_.setZero(n);
  x_ = x_.cwiseMax(qp.lower).cwiseMin(qp.upper);
  g_.noalias() = Q * x_;
  g_ += qp.c;
  d_.resize(n);
  free_.resize(n);
  isFree_.resize(n);

  QpResult r;
  int it = 0;
  double viol = kktViolation(x_, g_, qp);
  for (; viol > tol; ++it) {
    if (it >= options_.maxIterations) {
      QpResult r = solveBoxQpActiveSet(qp, x_, options_.tolerance);  // stalled: finish exactly
      r.iterations += it;
      return r;
    }
    // Width of the binding zone: shrinks with the projected gradient near the solution.
    double w = 0;
    for (Eigen::Index i = 0; i < n; ++i)
      w = std::max(w, std::abs(x_[i] - std::clamp(x_[i] - g_[i], qp.lower[i], qp.upper[i])));
    const double eps = std::min(options_.activeEpsilon, w);

    Eigen::Index nf = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double l = qp.lower[i], u = qp.upper[i];
      const bool binding = l == u || (x_[i] <= l + eps && g_[i] > 0) || (x_[i] >= u - eps && g_[i] < 0);
      isFree_[i] = !binding;
      if (binding) {
        const double qii = qp.Q(i, i);
        d_[i] = l == u ? 0.0 : -g_[i] / (qii > 0 ? qii : scale);
      } else {
        free_[nf++] = static_cast<int>(i);
      }
    }
    // Newton step on the free set: Q_FF d_F = -g_F (Levenberg shift if Q_FF is singular).
    double newtonDecrease = 0;  // -g_F' d_F
    if (nf > 0) {
      qff_.resize(nf, nf);
      rhs_.resize(nf);
      for (Eigen::Index b = 0; b < nf; ++b) {
        rhs_[b] = -g_[free_[b]];
        for (Eigen::Index a = b; a < nf; ++a) qff_(a, b) = qp.Q(free_[a], free_[b]);
      }
      llt_.compute(qff_);
      double shift = 1e-12 * scale;
      while (llt_.info() != Eigen::Success) {
        if (shift > 1e6 * scale) throw NumericalError("inverse QP: projected Newton: Q_FF cannot be factored");
        for (Eigen::Index a = 0; a < nf; ++a) qff_(a, a) += shift;
        llt_.compute(qff_);
        shift *= 100;
      }
      llt_.solveInPlace(rhs_);
      for (Eigen::Index b = 0; b < nf; ++b) {
        d_[free_[b]] = rhs_[b];
        newtonDecrease -= g_[free_[b]] * rhs_[b];
      }
    }
    // Armijo search along the projection arc; the change of f is evaluated as
    // g's + 1/2 s'Qs (s = trial - x), free of the cancellation in f(trial) - f(x).
    double t = 1;
    bool accepted = false;
    for (int k = 0; k < maxHalvings && !accepted; ++k, t *= 0.5) {
      trial_ = (x_ + t * d_).cwiseMax(qp.lower).cwiseMin(qp.upper);
      const Eigen::VectorXd s = trial_ - x_;
      double predicted = t * newtonDecrease;
      for (Eigen::Index i = 0; i < n; ++i)  // binding variables contribute g_i (x_i - trial_i)
        if (!isFree_[i]) predicted -= g_[i] * s[i];
      const double change = g_.dot(s) + 0.5 * s.dot(Q * s);
      if (-change >= sigma * predicted && s.cwiseAbs().maxCoeff() > 0) accepted = true;
      if (accepted) break;
    }
    if (!accepted) {
      QpResult r = solveBoxQpActiveSet(qp, x_, options_.tolerance);
      r.iterations += it;
      return r;
    }
    x_.swap(trial_);
    g_.noalias() = Q * x_;
    g_ += qp.c;
    viol = kktViolation(x_, g_, qp);
  }
  r.a = x_;
  r.iterations = it;
  r.converged = true;
  r.status = "Converged";
  r.objective = qpObjective(qp, r.a);
  r.kktResidual = qpKktResidual(qp, r.a);
  return r;
}

}  // namespace orosim::inverse
