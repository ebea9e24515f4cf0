// The fast opt-in solver of the inverse QP: a projected Newton method for dense
// box-constrained convex QPs (after Bertsekas 1982). Each iteration splits the variables
// into a binding set (within eps of a bound with the gradient pushing outwards) and a free
// set, takes a Newton step on the free set (Cholesky of Q_FF) and a diagonally scaled
// gradient step on the binding set, and searches along the projection arc P(x + t d) with
// an Armijo test. Once the optimal active set is identified the full step lands on the
// minimiser of that face, so it terminates exactly on the KKT conditions:
//   free: |g_i| <= tol,  at lower: g_i >= -tol,  at upper: g_i <= tol,   g = Qa + c,
// with tol = tolerance * max(1, ||c||_inf, max_i Q_ii). Deterministic. Not thread-safe (it
// keeps work buffers): use one solver per thread.
//
// When the projected Newton iteration stalls (iteration limit or a failed arc search, seen
// on near-degenerate faces where variables hover at a bound), the solve continues from the
// point reached with a primal active-set method, which terminates finitely on strictly
// convex problems; status "Converged (active set)".
#pragma once
#include "inverse/qp.h"

namespace orosim::inverse {

struct BoxQpOptions {
  double tolerance = 1e-10;    // relative KKT tolerance (see above)
  int maxIterations = 200;     // Newton iterations
  double activeEpsilon = 1e-3; // upper limit of the binding-set width eps (variable units)
};

// Primal active-set method for a strictly convex box QP from a0 (size n, clipped into the
// box; empty: from the projection of 0):
// equality-constrained Newton steps on the free set, blocking bounds added, the bound with
// the most negative multiplier released; KKT tolerance as above. NumericalError when Q_FF is
// not positive definite or the iteration limit (10 n + 100) is reached.
QpResult solveBoxQpActiveSet(const BoxQp& qp, const Eigen::VectorXd& a0, double tolerance = 1e-10);

class ProjectedNewtonQpSolver {
 public:
  explicit ProjectedNewtonQpSolver(const BoxQpOptions& options = {}) : options_(options) {}

  // Validates qp (validateBoxQp), then solves it from a0 (size n, clipped into the box) or,
  // when a0 is empty, from the projection of 0. Returns converged = true with status
  // "Converged" (or "Converged (active set)" after the fall-back); throws NumericalError
  // only when the fall-back fails too (Q not positive definite on a face).
  QpResult solve(const BoxQp& qp, const Eigen::VectorXd& a0 = Eigen::VectorXd());

 private:
  BoxQpOptions options_;
  Eigen::MatrixXd qff_;
  Eigen::VectorXd g_, d_, x_, trial_, rhs_;
  Eigen::VectorXi free_, isFree_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace orosim::inverse
