#include "inverse/qp_backend.h"

#include <algorithm>

#include "inverse/controller.h"

namespace orosim::inverse {

QpSolve QpBackend::solve(const Eigen::MatrixXd& H, const Eigen::VectorXd& b, const Eigen::VectorXd& w, TrackingQpParams p,
                         const Eigen::VectorXd& aPrev, const Eigen::VectorXd& a0) {
  p.normalisation = TrackingNormalisation::ResponseNorm;
  BoxQp qp = formTrackingQp(H, b, w, aPrev, p);
  if (trustRadius > 0)  // the linear model is trusted only this far from where it was taken
    for (Eigen::Index i = 0; i < qp.lower.size(); ++i) {
      qp.lower[i] = std::max(qp.lower[i], a0[i] - trustRadius);
      qp.upper[i] = std::min(qp.upper[i], a0[i] + trustRadius);
    }
  QpSolve out;
  out.gradientAtZero = qp.c.lpNorm<Eigen::Infinity>();
  if (solver == QpSolver::BoxQp) {
    if (!boxqp) boxqp = std::make_unique<ProjectedNewtonQpSolver>();
    out.result = boxqp->solve(qp, a0);
  } else {
    if (!ipopt) ipopt = std::make_unique<IpoptQpSolver>();
    out.result = ipopt->solve(qp, a0);
    if (polishIpopt) {
      // Crossover: the interior point stops a few 1e-6 inside nearly degenerate bounds
      // (relative projected gradient up to ~1e-5 measured); the primal active-set method from
      // Ipopt's point lands on the exact face minimiser (usually in one or two iterations).
      const std::string status = out.result.status;
      const int its = out.result.iterations;
      out.result = solveBoxQpActiveSet(qp, out.result.a);
      out.result.status = status + " + active-set polish";
      out.result.iterations += its;
    }
  }
  return out;
}

}  // namespace orosim::inverse
