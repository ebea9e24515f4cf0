#include "inverse/qp_backend.h"

#include <algorithm>

#include "inverse/controller.h"

namespace orosim::inverse {

Eigen::VectorXd QpBackend::solve(const Eigen::MatrixXd& H, const Eigen::VectorXd& b, const Eigen::VectorXd& w, double wm,
                                 double wa, double wd, double h, const Eigen::VectorXd& aPrev, const Eigen::VectorXd& a0) {
  TrackingQpParams p;
  p.wm = wm;
  p.wa = wa;
  p.wd = wd;
  p.h = h;
  p.normalisation = TrackingNormalisation::ResponseNorm;
  BoxQp qp = formTrackingQp(H, b, w, aPrev, p);
  if (trustRadius > 0)  // the linear model is trusted only this far from where it was taken
    for (Eigen::Index i = 0; i < qp.lower.size(); ++i) {
      qp.lower[i] = std::max(qp.lower[i], a0[i] - trustRadius);
      qp.upper[i] = std::min(qp.upper[i], a0[i] + trustRadius);
    }
  if (solver == QpSolver::BoxQp) {
    if (!boxqp) boxqp = std::make_unique<ProjectedNewtonQpSolver>();
    return boxqp->solve(qp, a0).a;
  }
  if (!ipopt) ipopt = std::make_unique<IpoptQpSolver>();
  return ipopt->solve(qp, a0).a;
}

}  // namespace orosim::inverse
