// The per-step quadratic program of the inverse controller: estimate the exciter
// activations a (n of them) that make the predicted motion follow the target.
//
//   f(a) = wm/2 ||W (b - H a)||^2 + wa/2 ||a||^2 + wd/2 ||(a - a_prev)/h||^2,  0 <= a <= 1
//
// with H the excitation response (m x n, m tracked velocity components), b = v* - v0 the
// velocity the activations must supply, W a diagonal weight per tracked component. It is a
// dense convex box-constrained QP, min 1/2 a'Qa + c'a, lower <= a <= upper, held in a
// BoxQp. Two solvers take a BoxQp: IpoptQpSolver (inverse/ipopt_qp.h, the default) and
// ProjectedNewtonQpSolver (inverse/box_qp.h, the fast opt-in). docs/inverse.md has the
// details and the tracking-weight normalisation that makes the weights unit-invariant.
#pragma once
#include <Eigen/Dense>
#include <string>

namespace orosim::inverse {

// min 1/2 a'Qa + c'a subject to lower <= a <= upper. Q is n x n symmetric positive
// semi-definite; bounds may be infinite (-inf / +inf) but not NaN. `constant` is the term
// dropped from the objective, so that 1/2 a'Qa + c'a + constant equals the f(a) the QP was
// formed from (0 for a hand-built QP); solvers ignore it.
struct BoxQp {
  Eigen::MatrixXd Q;
  Eigen::VectorXd c, lower, upper;
  double constant = 0.0;
};

struct QpResult {
  Eigen::VectorXd a;      // the minimiser, inside [lower, upper]
  double objective = 0;   // 1/2 a'Qa + c'a (without BoxQp::constant)
  int iterations = 0;     // the solver's own iteration count
  bool converged = false; // solved to the requested tolerance
  double kktResidual = 0; // qpKktResidual(qp, a), the same measure for every solver
  std::string status;     // solver-specific status name ("Solve_Succeeded", "Converged", ...)
};

// How the tracking weight wm is normalised (docs/inverse.md).
enum class TrackingNormalisation {
  None,          // wm used as given: its meaning depends on the unit of H and b
  ResponseNorm,  // wm_eff = wm * n / ||W H||_F^2: invariant to the length unit and to W's scale
};

struct TrackingQpParams {
  double wm = 1.0;   // tracking weight
  double wa = 0.0;   // activation magnitude weight
  // Per-exciter factors on wa (the seeds' a' Wa a, Wa = wa diag(activationWeights)); empty:
  // all 1. Each must be finite and >= 0.
  Eigen::VectorXd activationWeights;
  double wd = 0.0;   // activation rate weight (times seconds^2 when h is in seconds)
  double h = 0.0;    // step size; must be > 0 when wd > 0
  double lower = 0.0, upper = 1.0;  // the box on every activation
  TrackingNormalisation normalisation = TrackingNormalisation::None;
};

// Forms the BoxQp of f(a) above. w holds the diagonal of W (size m), or is empty for W = I.
// aPrev has size n (it may be empty when wd == 0). Q = wm_eff A'A + wa diag(r) + (wd/h^2) I
// (r: activationWeights, or all 1) and
// c = -wm_eff A'(W b) - (wd/h^2) aPrev with A = W H formed once (one symmetric rank-k
// update, no m x m intermediate). Throws InputError naming the wrong argument.
BoxQp formTrackingQp(const Eigen::MatrixXd& H, const Eigen::VectorXd& b,
                     const Eigen::VectorXd& w, const Eigen::VectorXd& aPrev,
                     const TrackingQpParams& params);

// The factor wm_eff / wm of TrackingNormalisation::ResponseNorm: n / ||W H||_F^2. Throws
// InputError when W H is zero (nothing to normalise by).
double trackingNormalisationFactor(const Eigen::MatrixXd& H, const Eigen::VectorXd& w);

// Checks a BoxQp: consistent sizes, finite Q and c, bounds not NaN with lower <= upper
// (lower < +inf, upper > -inf), Q symmetric (to 1e-10 relative) and positive
// semi-definite (LDLT pivots >= -1e-10 max|Q_ii|). Throws InputError saying what is wrong.
void validateBoxQp(const BoxQp& qp);
// The same, and a starting point a0 that is empty or has n entries.
void validateBoxQp(const BoxQp& qp, const Eigen::VectorXd& a0);

// 1/2 a'Qa + c'a.
double qpObjective(const BoxQp& qp, const Eigen::VectorXd& a);

// First-order optimality of a feasible point: the infinity norm of the projected gradient,
// max_i |a_i - clamp(a_i - g_i, lower_i, upper_i)| with g = Qa + c. It is |g_i| for a
// variable far from its bounds, max(0, -g_i) at a lower bound, max(0, g_i) at an upper one.
// Zero exactly at the minimiser. +inf if a is outside the box by more than 1e-12.
double qpKktResidual(const BoxQp& qp, const Eigen::VectorXd& a);

}  // namespace orosim::inverse
