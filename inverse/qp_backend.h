// The controller's QP step: forms the tracking QP (normalised tracking weight, see
// docs/inverse.md) and solves it with the chosen solver, warm-started at the current
// activations; solvers are kept between steps.
#pragma once
#include <memory>

#include "inverse/box_qp.h"
#include "inverse/ipopt_qp.h"
#include "inverse/qp.h"

namespace orosim::inverse {

enum class QpSolver;

struct QpSolve {
  QpResult result;
  double gradientAtZero = 0;  // ||Q 0 + c||_inf = ||c||_inf: the scale of the projected gradient
};

struct QpBackend {
  QpSolver solver;
  std::unique_ptr<IpoptQpSolver> ipopt;
  std::unique_ptr<ProjectedNewtonQpSolver> boxqp;
  double trustRadius = 0;  // > 0: each activation moves at most this far from a0 per solve
  bool polishIpopt = true;  // finish Ipopt's answer with the active-set method (exact KKT)
  // H: target-velocity response (m x n); b: velocity to supply; w: per-row weights; p: the
  // weights (normalisation is set here: ResponseNorm).
  QpSolve solve(const Eigen::MatrixXd& H, const Eigen::VectorXd& b, const Eigen::VectorXd& w, TrackingQpParams p,
                const Eigen::VectorXd& aPrev, const Eigen::VectorXd& a0);
};

}  // namespace orosim::inverse
