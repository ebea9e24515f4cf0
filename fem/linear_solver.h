// Sparse symmetric solves for the FE system: CHOLMOD supernodal Cholesky (on OpenBLAS) with
// the pattern analysed once, and UMFPACK LU as the fall-back when the matrix is not
// positive definite (e.g. geometric softening under compression).
//
// Threads: CHOLMOD's supernodal factorisation opens OpenMP regions with a fixed team of 4
// (CHOLMOD_OMP_NUM_THREADS) whatever OMP_NUM_THREADS says. On this project's 2-core
// machines the team's wake-ups cost more than the work: one factorisation of the tongue
// took 23 ms with them and 9 ms without. factorize() therefore runs with at most
// `threads()` OpenMP threads (default 1: dynamic teams capped at that size), and restores
// the caller's OpenMP settings afterwards.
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
  void setThreads(int n) { threads_ = n < 1 ? 1 : n; }
  int threads() const { return threads_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool fallback_ = false;
  int count_ = 0;
  double seconds_ = 0;
  int threads_ = 1;
};

}  // namespace orosim::fem
