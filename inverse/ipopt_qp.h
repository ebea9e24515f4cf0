// The default solver of the inverse QP: Ipopt (interior point) on the BoxQp as an NLP with
// bounds only, a constant dense Hessian (the lower triangle of Q) and no constraints.
// One Ipopt application is built per solver object and reused by every solve (options are
// parsed once). Not thread-safe: use one solver per thread.
#pragma once
#include <memory>

#include "inverse/qp.h"

namespace orosim::inverse {

struct IpoptQpOptions {
  double tolerance = 1e-10;  // Ipopt "tol"
  int maxIterations = 3000;  // Ipopt "max_iter"
  int printLevel = 0;        // Ipopt "print_level" (0 = silent)
  // Ipopt "mehrotra_algorithm": Mehrotra's predictor-corrector, which Ipopt recommends for
  // convex QPs (the tracking QP is one). bench_inverse_qp: 8.7 instead of 11.6 iterations and
  // 6.6 instead of 12.2 ms per solve, the same accuracy (docs/inverse.md).
  bool mehrotra = true;
};

class IpoptQpSolver {
 public:
  explicit IpoptQpSolver(const IpoptQpOptions& options = {});
  ~IpoptQpSolver();
  IpoptQpSolver(const IpoptQpSolver&) = delete;
  IpoptQpSolver& operator=(const IpoptQpSolver&) = delete;

  // Validates qp (validateBoxQp), then solves it. a0 (size n, or empty) is the starting
  // point, clipped into the box (Ipopt then pushes it bound_push inside). Returns with
  // converged = true on Solve_Succeeded, converged = false on Solved_To_Acceptable_Level;
  // every other Ipopt status throws NumericalError naming the status.
  QpResult solve(const BoxQp& qp, const Eigen::VectorXd& a0 = Eigen::VectorXd());

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace orosim::inverse
