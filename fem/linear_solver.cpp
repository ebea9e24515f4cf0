#include "fem/linear_solver.h"

#include <Eigen/CholmodSupport>
#include <chrono>
#include <Eigen/UmfPackSupport>

#include "src/core/error.h"

#ifdef _OPENMP
#include <dlfcn.h>
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#endif

#ifdef _OPENMP
namespace {
// Set while a factorisation runs on one thread: CHOLMOD's parallel regions then run their
// body directly on the calling thread.
thread_local bool serialRegions = false;
}  // namespace

// libgomp's entry for every parallel region, interposed (the definition in the executable
// takes precedence over libgomp's for CHOLMOD's calls too). A region that would run on one
// thread anyway runs its outlined body here as the initial thread, which is what a team of
// one does (omp_get_num_threads() is 1 and omp_get_thread_num() 0 there; CHOLMOD's regions are
// static-schedule loops); libgomp's own region setup and teardown cost a futex system call
// per region, which in CHOLMOD's supernodal factorisation of the tongue (thousands of small
// regions) was about 20 % of its time on this project's virtual machines. Every other
// region goes to libgomp unchanged.
extern "C" void GOMP_parallel(void (*fn)(void*), void* data, unsigned numThreads, unsigned flags) {
  if (serialRegions) {
    fn(data);
    return;
  }
  using Entry = void (*)(void (*)(void*), void*, unsigned, unsigned);
  static const Entry next = reinterpret_cast<Entry>(dlsym(RTLD_NEXT, "GOMP_parallel"));
  if (!next) {  // no exception through CHOLMOD's C frames
    std::fputs("orosim: libgomp's GOMP_parallel not found\n", stderr);
    std::abort();
  }
  next(fn, data, numThreads, flags);
}
#endif

namespace orosim::fem {

namespace {
// Caps the OpenMP teams of the calling thread for one scope. One thread: regions run their
// body directly (GOMP_parallel above), and should that interposition not be in effect, no
// nested level may be active (max-active-levels 0), so libgomp makes teams of one. More: dynamic teams of at most n (the num_threads clause of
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
      serial_ = serialRegions;
      serialRegions = true;
    } else {
      omp_set_dynamic(1);
      omp_set_num_threads(n);
    }
#endif
  }
  ~OpenMpCap() {
#ifdef _OPENMP
    serialRegions = serial_;
    omp_set_max_active_levels(levels_);
    omp_set_num_threads(threads_);
    omp_set_dynamic(dynamic_);
#endif
  }
  OpenMpCap(const OpenMpCap&) = delete;
  OpenMpCap& operator=(const OpenMpCap&) = delete;

 private:
  int dynamic_ = 0, threads_ = 1, levels_ = 1;
  bool serial_ = false;
};
}  // namespace

struct LinearSolver::Impl {
  // The upper triangle: CHOLMOD then makes one permuted transpose of it per factorisation (a
  // lower-triangle input takes two).
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Upper> llt;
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
