#include "fem/linear_solver.h"

#include <Eigen/CholmodSupport>
#include <chrono>
#include <Eigen/UmfPackSupport>

#include "src/core/error.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace orosim::fem {

namespace {
// Caps the OpenMP teams of the calling thread for one scope. One thread: no nested level may
// be active (max-active-levels 0), so every region runs on the calling thread without
// asking the system anything. More: dynamic teams of at most n (the num_threads clause of
// CHOLMOD's regions is bounded by the dynamic-team limit, which is at most max-threads);
// libgomp then reads the load average and the CPU affinity at every region.
class OpenMpCap {
 public:
  explicit OpenMpCap(int n) {
#ifdef _OPENMP
    dynamic_ = omp_get_dynamic();
    threads_ = omp_get_max_threads();
    levels_ = omp_get_max_active_levels();
    if (n <= 1) {
      omp_set_max_active_levels(0);
    } else {
      omp_set_dynamic(1);
      omp_set_num_threads(n);
    }
#endif
  }
  ~OpenMpCap() {
#ifdef _OPENMP
    omp_set_max_active_levels(levels_);
    omp_set_num_threads(threads_);
    omp_set_dynamic(dynamic_);
#endif
  }
  OpenMpCap(const OpenMpCap&) = delete;
  OpenMpCap& operator=(const OpenMpCap&) = delete;

 private:
  int dynamic_ = 0, threads_ = 1, levels_ = 1;
};
}  // namespace

struct LinearSolver::Impl {
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
  Eigen::UmfPackLU<Eigen::SparseMatrix<double>> lu;
  bool analysed = false, luAnalysed = false;
  Impl() { llt.cholmod().print = 0; }  // indefinite matrices are handled by the LU fall-back
};

LinearSolver::LinearSolver() : impl_(std::make_unique<Impl>()) {}
LinearSolver::~LinearSolver() = default;

void LinearSolver::reset() {
  impl_ = std::make_unique<Impl>();
  fallback_ = false;
}

bool LinearSolver::factorize(const Eigen::SparseMatrix<double>& A) {
  ++count_;
  const auto start = std::chrono::steady_clock::now();
  struct Timer {
    double& acc;
    std::chrono::steady_clock::time_point t;
    ~Timer() { acc += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count(); }
  } timer{seconds_, start};
  const OpenMpCap cap(threads_);
  if (!impl_->analysed) {
    impl_->llt.analyzePattern(A);
    impl_->analysed = true;
  }
  impl_->llt.factorize(A);
  fallback_ = impl_->llt.info() != Eigen::Success;
  if (!fallback_) return true;
  if (!impl_->luAnalysed) {
    impl_->lu.analyzePattern(A);
    impl_->luAnalysed = true;
  }
  impl_->lu.factorize(A);
  return impl_->lu.info() == Eigen::Success;
}

Eigen::VectorXd LinearSolver::solve(const Eigen::VectorXd& b) const {
  Eigen::VectorXd x = fallback_ ? Eigen::VectorXd(impl_->lu.solve(b)) : Eigen::VectorXd(impl_->llt.solve(b));
  if (!x.allFinite()) throw NumericalError("linear solve produced non-finite values (singular FE system?)");
  return x;
}

Eigen::MatrixXd LinearSolver::solve(const Eigen::MatrixXd& B) const {
  Eigen::MatrixXd X = fallback_ ? Eigen::MatrixXd(impl_->lu.solve(B)) : Eigen::MatrixXd(impl_->llt.solve(B));
  if (!X.allFinite()) throw NumericalError("linear solve produced non-finite values (singular FE system?)");
  return X;
}

}  // namespace orosim::fem
