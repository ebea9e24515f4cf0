// Sparse symmetric solves for the FE system: CHOLMOD supernodal Cholesky (on OpenBLAS) with
// the pattern analysed once, and UMFPACK LU as the fall-back when the matrix is not
// positive definite (e.g. geometric softening under compression).
#pragma once
#include <Eigen/SparseCore>
#include <memory>

namespace orosim::fem {

class LinearSolver {
 public:
  LinearSolver();
  ~LinearSolver();
  // Factorises A (same pattern every call; the symbolic analysis is done on the first
  // call). Returns false only when both Cholesky and LU fail.
  bool factorize(const Eigen::SparseMatrix<double>& A);
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;  // several right-hand sides at once
  bool usedFallback() const { return fallback_; }
  int factorizations() const { return count_; }
  double factorizationSeconds() const { return seconds_; }
  void reset();  // forget the analysed pattern (call when the pattern changes)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool fallback_ = false;
  int count_ = 0;
  double seconds_ = 0;
};

}  // namespace orosim::fem
