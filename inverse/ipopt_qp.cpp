#include "inverse/ipopt_qp.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "src/core/error.h"

namespace orosim::inverse {

namespace {

using Ipopt::Index;
using Ipopt::Number;

// Ipopt's "infinite" bound (its default nlp_lower/upper_bound_inf is -/+1e19).
constexpr double kIpoptInf = 2e19;

const char* statusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "Unknown_Ipopt_Status";
}

// The BoxQp as an Ipopt TNLP. It points at the problem of the current solve only.
class BoxQpTnlp : public Ipopt::TNLP {
 public:
  const BoxQp* qp = nullptr;
  const Eigen::VectorXd* a0 = nullptr;
  Eigen::VectorXd x;  // the final iterate
  bool haveSolution = false;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = static_cast<Index>(qp->c.size());
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = n * (n + 1) / 2;
    index_style = TNLP::C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index, Number*, Number*) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = std::isfinite(qp->lower[i]) ? qp->lower[i] : -kIpoptInf;
      x_u[i] = std::isfinite(qp->upper[i]) ? qp->upper[i] : kIpoptInf;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x0, bool init_z, Number*, Number*,
                          Index, bool init_lambda, Number*) override {
    if (init_z || init_lambda) return false;  // no multiplier warm start is offered
    if (!init_x) return true;
    for (Index i = 0; i < n; ++i) {
      double v = (a0 && a0->size() == n) ? (*a0)[i] : 0.0;
      x0[i] = std::clamp(v, qp->lower[i], qp->upper[i]);
    }
    return true;
  }

  // The callbacks copy Ipopt's arrays into owned (aligned) vectors first: vectorised sums
  // over a mapped array depend on its alignment, which differs between Ipopt applications;
  // copied, a solve gives the same bits whatever application runs it (a resumed run
  // continues bit for bit).
  bool eval_f(Index n, const Number* xp, bool, Number& obj) override {
    xbuf = Eigen::Map<const Eigen::VectorXd>(xp, n);
    obj = qpObjective(*qp, xbuf);
    return true;
  }

  bool eval_grad_f(Index n, const Number* xp, bool, Number* grad) override {
    xbuf = Eigen::Map<const Eigen::VectorXd>(xp, n);
    gbuf.noalias() = qp->Q.selfadjointView<Eigen::Lower>() * xbuf;
    gbuf += qp->c;
    std::copy(gbuf.data(), gbuf.data() + n, grad);
    return true;
  }
  Eigen::VectorXd xbuf, gbuf;

  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }

  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override {
    return true;
  }

  bool eval_h(Index n, const Number*, bool, Number obj_factor, Index, const Number*, bool,
              Index nele_hess, Index* iRow, Index* jCol, Number* values) override {
    Index k = 0;
    if (values == nullptr) {
      for (Index i = 0; i < n; ++i)
        for (Index j = 0; j <= i; ++j) {
          iRow[k] = i;
          jCol[k] = j;
          ++k;
        }
    } else {
      for (Index i = 0; i < n; ++i)
        for (Index j = 0; j <= i; ++j) values[k++] = obj_factor * qp->Q(i, j);
    }
    return k == nele_hess;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* xp, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x = Eigen::Map<const Eigen::VectorXd>(xp, n);
    haveSolution = true;
  }
};

}  // namespace

struct IpoptQpSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<BoxQpTnlp> tnlp;
};

IpoptQpSolver::IpoptQpSolver(const IpoptQpOptions& o) : impl_(std::make_unique<Impl>()) {
  impl_->app = new Ipopt::IpoptApplication();
  Ipopt::SmartPtr<Ipopt::OptionsList> opts = impl_->app->Options();
  auto setAll = [&] {
    opts->SetIntegerValue("print_level", o.printLevel);
    opts->SetStringValue("sb", "yes");
    opts->SetNumericValue("tol", o.tolerance);
    opts->SetIntegerValue("max_iter", o.maxIterations);
    opts->SetStringValue("hessian_constant", "yes");
    opts->SetStringValue("jac_c_constant", "yes");
    opts->SetStringValue("jac_d_constant", "yes");
    opts->SetStringValue("mu_strategy", "adaptive");
    if (o.mehrotra) opts->SetStringValue("mehrotra_algorithm", "yes");
    // Ipopt relaxes bounds by 1e-8 by default; the solution would then sit up to 1e-8
    // outside the box and, clipped back, be 1e-8 off the face's minimiser. Keep them exact.
    opts->SetNumericValue("bound_relax_factor", 0.0);
  };
  setAll();
  // Initialise from an empty option stream: Initialize() would read ./ipopt.opt if present.
  std::istringstream none;
  const Ipopt::ApplicationReturnStatus st = impl_->app->Initialize(none);
  if (st != Ipopt::Solve_Succeeded)
    throw NumericalError(std::string("inverse QP: Ipopt initialisation failed: ") + statusName(st));
  setAll();
  impl_->tnlp = new BoxQpTnlp();
}

IpoptQpSolver::~IpoptQpSolver() = default;

QpResult IpoptQpSolver::solve(const BoxQp& qp, const Eigen::VectorXd& a0) {
  validateBoxQp(qp, a0);
  const Eigen::Index n = qp.c.size();
  QpResult r;
  if ((qp.lower.array() == qp.upper.array()).all()) {  // nothing to optimise
    r.a = qp.lower;
    r.objective = qpObjective(qp, r.a);
    r.converged = true;
    r.status = "Solve_Succeeded";
    r.kktResidual = qpKktResidual(qp, r.a);
    return r;
  }
  BoxQpTnlp& t = *impl_->tnlp;
  t.qp = &qp;
  t.a0 = a0.size() == n ? &a0 : nullptr;
  t.haveSolution = false;
  const Ipopt::ApplicationReturnStatus st =
      impl_->app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(impl_->tnlp)));
  t.qp = nullptr;
  t.a0 = nullptr;
  r.status = statusName(st);
  if ((st != Ipopt::Solve_Succeeded && st != Ipopt::Solved_To_Acceptable_Level) || !t.haveSolution)
    throw NumericalError("inverse QP: Ipopt failed with status " + r.status + " (n = " +
                         std::to_string(n) + ")");
  r.converged = st == Ipopt::Solve_Succeeded;
  // Ipopt honours the original bounds on return; clip the last rounding anyway.
  r.a = t.x.cwiseMax(qp.lower).cwiseMin(qp.upper);
  r.objective = qpObjective(qp, r.a);
  r.kktResidual = qpKktResidual(qp, r.a);
  Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = impl_->app->Statistics();
  r.iterations = IsValid(stats) ? stats->IterationCount() : 0;
  return r;
}

}  // namespace orosim::inverse
