#include "inverse/qp_backend.h"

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
  const BoxQp qp = formTrackingQp(H, b, w, aPrev, p);
  if (solver == QpSolver::BoxQp) {
    if (!boxqp) boxqp = std::make_unique<ProjectedNewtonQpSolver>();
    return boxqp->solve(qp, a0).a;
  }
  if (!ipopt) ipopt = std::make_unique<IpoptQpSolver>();
  return ipopt->solve(qp, a0).a;
}

}  // namespace orosim::inverse
