#include "fem/fe_solver.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "src/core/error.h"
#include "src/core/log.h"
#include "src/core/surface_ops.h"

namespace orosim::fem {

namespace {
struct Diverged {
  int iterations;
  double residual;
};
}  // namespace

FeSolver::FeSolver(FeModel& model, SolverSettings s) : model_(model), settings_(s) {
  x_ = model_.restPositions();
  v_ = Vector::Zero(model_.numDofs());
  xPrescribed_ = x_;
  fext_ = Vector::Zero(model_.numDofs());
  constrained_.assign(model_.numDofs(), false);
  length_ = core::boundingBox(model_.mesh().nodes).diagonal().norm();
  rebuildReduced();
}

void FeSolver::fixNodes(const std::vector<int>& nodes) {
  for (int n : nodes) {
    if (n < 0 || n >= model_.numNodes()) throw InputError("FE solver: node " + std::to_string(n) + " is not in the mesh");
    for (int i = 0; i < 3; ++i) constrained_[3 * n + i] = true;
    xPrescribed_.segment<3>(3 * n) = x_.segment<3>(3 * n);
  }
  rebuildReduced();
}

void FeSolver::fixDofs(const std::vector<int>& dofs) {
  for (int d : dofs) {
    if (d < 0 || d >= model_.numDofs()) throw InputError("FE solver: DOF " + std::to_string(d) + " is not in the model");
    constrained_[d] = true;
    xPrescribed_[d] = x_[d];
  }
  rebuildReduced();
}

void FeSolver::setPrescribedDofs(const std::vector<int>& dofs, const std::vector<double>& values) {
  if (dofs.size() != values.size()) throw InputError("FE solver: prescribed values and DOFs differ in number");
  for (std::size_t k = 0; k < dofs.size(); ++k) {
    if (!constrained_.at(dofs[k])) throw InputError("FE solver: DOF " + std::to_string(dofs[k]) + " is not prescribed");
    xPrescribed_[dofs[k]] = values[k];
  }
}

void FeSolver::setExternalForces(const Vector& f) {
  if (f.size() != model_.numDofs() || !f.allFinite()) throw InputError("FE solver: external forces of the wrong size or not finite");
  fext_ = f;
}

void FeSolver::prescribeNodes(const std::vector<int>& nodes) { fixNodes(nodes); }

void FeSolver::setPrescribedPositions(const std::vector<int>& nodes, const std::vector<Vec3>& p) {
  if (nodes.size() != p.size()) throw InputError("FE solver: prescribed positions and nodes differ in number");
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    if (!isConstrained(nodes.at(k))) throw InputError("FE solver: node " + std::to_string(nodes[k]) + " is not prescribed");
    xPrescribed_.segment<3>(3 * nodes[k]) = p[k];
  }
}

void FeSolver::setState(const Vector& x, const Vector& v) {
  if (x.size() != model_.numDofs() || v.size() != model_.numDofs()) throw InputError("FE solver: state of the wrong size");
  x_ = x;
  v_ = v;
  for (int d = 0; d < model_.numDofs(); ++d)
    if (constrained_[d]) xPrescribed_[d] = x_[d];
}

void FeSolver::rebuildReduced() {
  free_.clear();
  fixedDofs_.clear();
  freeIndex_.assign(model_.numDofs(), -1);
  for (int d = 0; d < model_.numDofs(); ++d) {
    if (constrained_[d]) {
      fixedDofs_.push_back(d);
    } else {
      freeIndex_[d] = static_cast<int>(free_.size());
      free_.push_back(d);
    }
  }
  const SparseMatrix& P = model_.pattern();
  std::vector<Eigen::Triplet<double>> trip;
  reducedMap_.clear();
  for (int c = 0; c < P.outerSize(); ++c)
    for (int k = P.outerIndexPtr()[c]; k < P.outerIndexPtr()[c + 1]; ++k) {
      const int r = P.innerIndexPtr()[k];
      if (freeIndex_[r] < 0 || freeIndex_[c] < 0) continue;
      trip.emplace_back(freeIndex_[r], freeIndex_[c], 0.0);
      reducedMap_.push_back(k);
    }
  Aff_.resize(static_cast<int>(free_.size()), static_cast<int>(free_.size()));
  Aff_.setFromTriplets(trip.begin(), trip.end());
  Aff_.makeCompressed();
  lin_.reset();
  factorValid_ = false;
}

void FeSolver::reduce(const SparseMatrix& A) {
  double* out = Aff_.valuePtr();
  const double* in = A.valuePtr();
  for (std::size_t k = 0; k < reducedMap_.size(); ++k) out[k] = in[reducedMap_[k]];
}

Vector FeSolver::residual(double h, Kind kind, const Vector& x, const Vector& xn, const Vector& vn, const Vector& Fn,
                          const Vector& f, const SparseMatrix& K) const {
  // K here is the damping matrix: C = alpha M + beta D(x_n), D the viscous matrix of
  // FeModel::assembleViscous, frozen at the start of the step so that the Newton Jacobian is
  // exact.
  const FeSettings& s = model_.settings();
  const SparseMatrix& M = model_.massMatrix();
  const Vector fg = model_.gravityForce() + fext_;
  if (kind == Kind::Static) return f - loadScale_ * fg;
  if (kind == Kind::BE) {
    const Vector v = (x - xn) / h;
    return M * ((v - vn) / h + s.massDamping * v) + s.stiffnessDamping * (K * v) + f - fg;
  }
  const Vector v = 2.0 * (x - xn) / h - vn;
  const Vector F = fg - f - s.massDamping * (M * v) - s.stiffnessDamping * (K * v);
  return M * ((v - vn) / h) - 0.5 * (Fn + F);
}

Vector FeSolver::drivenPart(const Vector& full) const {
  Vector out(drivenDofs_.size());
  for (std::size_t k = 0; k < drivenDofs_.size(); ++k) out[k] = full[drivenDofs_[k]];
  return out;
}

void FeSolver::formStepMatrix(const SparseMatrix& K, double cm, double ck, double cd, SparseMatrix& A) {
  // A = cm M + ck K + cd D(x_n) on the model's pattern (D(x_n) absent before a step).
  const double* kv = K.valuePtr();
  const double* mv = model_.massMatrix().valuePtr();
  const double* dv = Dn_.nonZeros() == A.nonZeros() ? Dn_.valuePtr() : nullptr;
  double* av = A.valuePtr();
  for (int k = 0; k < A.nonZeros(); ++k) av[k] = cm * mv[k] + ck * kv[k] + (dv ? cd * dv[k] : 0.0);
  lastCm_ = cm, lastCk_ = ck, lastCd_ = cd;
}

void FeSolver::setCoupling(BoundaryCoupling* c) {
  coupling_ = c;
  drivenDofs_.clear();
  fcEntries_.clear();
  ccEntries_.clear();
  if (!c) return;
  fixNodes(c->drivenNodes());
  std::vector<int> drivenIndex(model_.numDofs(), -1);
  for (int n : c->drivenNodes())
    for (int i = 0; i < 3; ++i) {
      drivenIndex[3 * n + i] = static_cast<int>(drivenDofs_.size());
      drivenDofs_.push_back(3 * n + i);
    }
  const SparseMatrix& P = model_.pattern();
  for (int col = 0; col < P.outerSize(); ++col) {
    const int dc = drivenIndex[col];
    if (dc < 0) continue;
    for (int k = P.outerIndexPtr()[col]; k < P.outerIndexPtr()[col + 1]; ++k) {
      const int r = P.innerIndexPtr()[k];
      if (freeIndex_[r] >= 0) fcEntries_.push_back({k, freeIndex_[r], dc});
      if (drivenIndex[r] >= 0) ccEntries_.push_back({k, drivenIndex[r], dc});
    }
  }
  const Vector xc = c->drivenPositions();
  for (std::size_t k = 0; k < drivenDofs_.size(); ++k) x_[drivenDofs_[k]] = xPrescribed_[drivenDofs_[k]] = xc[k];
}

void FeSolver::couplingSchur(const SparseMatrix& A, const Eigen::MatrixXd& J, const Eigen::MatrixXd& B, const Vector& x) {
  // W = A_fc J and J' A_cc J, accumulated on transposes (contiguous columns of nz values).
  const int nz = static_cast<int>(J.cols());
  const double* av = A.valuePtr();
  const Eigen::MatrixXd Jt = J.transpose();
  Eigen::MatrixXd Wt = Eigen::MatrixXd::Zero(nz, static_cast<Eigen::Index>(free_.size()));
  for (const Entry& e : fcEntries_) Wt.col(e.row) += av[e.k] * Jt.col(e.col);
  // Force terms that also depend on z (a muscle from a free node to a body): their part of
  // the free rows' derivative, scaled like K in the step matrix.
  std::vector<CouplingRow> rows;
  for (const ForceTerm* t : terms_) t->couplingDerivative(x, &rows);
  for (const CouplingRow& r : rows) {
    if (r.d.size() != nz) throw InputError("FE solver: a force term's coupling derivative has the wrong size");
    if (r.dof >= 0 && r.dof < static_cast<int>(freeIndex_.size()) && freeIndex_[r.dof] >= 0)
      Wt.col(freeIndex_[r.dof]) += lastCk_ * r.d.transpose();
  }
  W_ = Wt.transpose();
  Eigen::MatrixXd Tt = Eigen::MatrixXd::Zero(nz, J.rows());  // (A_cc J)'
  for (const Entry& e : ccEntries_) Tt.col(e.row) += av[e.k] * Jt.col(e.col);
  const Eigen::MatrixXd JAJ = Jt * Tt.transpose();
  Y_ = lin_.solve(W_);
  S_ = JAJ + B - W_.transpose() * Y_;
  Jlast_ = J;
}

void FeSolver::couplingDirection(const Vector& Rf, const Vector& rTot, const Vector& phi, const Eigen::MatrixXd& G,
                                 Vector& dx, Vector& dz, Vector& lambda) const {
  Eigen::MatrixXd X, Z, L;
  couplingSolve(Rf, rTot, phi, G, X, Z, L);
  dx = X.col(0);
  dz = Z.col(0);
  lambda += L.col(0);
}

void FeSolver::couplingSolve(const Eigen::MatrixXd& Rf, const Eigen::MatrixXd& rTot, const Eigen::MatrixXd& phi,
                             const Eigen::MatrixXd& G, Eigen::MatrixXd& dx, Eigen::MatrixXd& dz, Eigen::MatrixXd& dlambda) const {
  // Eliminate dx_f = -A_ff^-1 (R_f + W dz); then the dense bordered system on dz and the
  // multiplier increment. One column per right-hand side: one multi-column back-solve with
  // the factorised A_ff and one LU of the bordered matrix for all of them.
  const int nz = static_cast<int>(S_.rows()), m = static_cast<int>(G.rows());
  // Columns of Rf that are zero (an exciter of point muscles only) have y0 = 0: only the
  // others go through the back-solve.
  std::vector<Eigen::Index> cols;
  for (Eigen::Index c = 0; c < Rf.cols(); ++c)
    if (Rf.col(c).any()) cols.push_back(c);
  Eigen::MatrixXd y0;
  if (cols.size() == static_cast<std::size_t>(Rf.cols())) {
    y0 = lin_.solve(Rf);
  } else {
    y0.setZero(Rf.rows(), Rf.cols());
    if (!cols.empty()) {
      Eigen::MatrixXd sub(Rf.rows(), static_cast<Eigen::Index>(cols.size()));
      for (std::size_t j = 0; j < cols.size(); ++j) sub.col(j) = Rf.col(cols[j]);
      sub = lin_.solve(sub);
      for (std::size_t j = 0; j < cols.size(); ++j) y0.col(cols[j]) = sub.col(j);
    }
  }
  Eigen::MatrixXd K(nz + m, nz + m);
  K.setZero();
  K.topLeftCorner(nz, nz) = S_;
  K.block(0, nz, nz, m) = G.transpose();
  K.block(nz, 0, m, nz) = G;
  Eigen::MatrixXd rhs(nz + m, Rf.cols());
  rhs.topRows(nz) = -rTot + W_.transpose() * y0;
  rhs.bottomRows(m) = -phi;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  const Eigen::MatrixXd sol = lu.solve(rhs);
  // Backward-error check per right-hand side (FullPivLU is backward stable, so only a
  // singular system fails it).
  const double kn = K.norm();
  for (Eigen::Index c = 0; c < sol.cols(); ++c)
    if (!sol.col(c).allFinite() ||
        (K * sol.col(c) - rhs.col(c)).norm() > 1e-8 * (kn * sol.col(c).norm() + rhs.col(c).norm()) + 1e-300)
      throw NumericalError("coupled step: the bordered body/constraint system is singular (redundant or conflicting constraints?)");
  dz = sol.topRows(nz);
  dlambda = sol.bottomRows(m);
  dx = -y0 - Y_ * dz;
}

void FeSolver::relinearize(double penaltyScale) {
  const double extra = model_.penaltyBulkModulus() * (penaltyScale - 1);
  SparseMatrix K, A = model_.pattern();
  if (lastX_.size() == x_.size() && lastX_ == x_ && lastK_.nonZeros() == model_.pattern().nonZeros()) {
    // The step's converged tangent is at hand (this state, these multipliers and penalty):
    // only the extra volumetric stiffness is added to it.
    K = lastK_;
    model_.addExtraVolumetricTangent(x_, extra, &K);
  } else {
    struct Reset {
      FeModel& m;
      ~Reset() { m.setExtraVolumetricTangent(0); }
    } reset{model_};
    model_.setExtraVolumetricTangent(extra);
    Vector f;
    K = model_.pattern();
    model_.assemble(x_, &f, &K);
    addTerms(x_, f, &K);
  }
  formStepMatrix(K, lastCm_, lastCk_, lastCd_, A);
  reduce(A);
  factorValid_ = false;  // not the step matrix: never reused as one
  if (!lin_.factorize(Aff_)) throw NumericalError("FE solver: the relinearised step system could not be factorised");
  Afull_ = A;
  if (coupling_) {
    Vector r;
    Eigen::MatrixXd B;
    coupling_->residual(drivenPart(lastResidual_), lambdaC_, &r, &B);
    couplingSchur(A, coupling_->drivenJacobian(), B, x_);
  }
}

void FeSolver::solveLastSystem(const Vector& rf, const Vector& rz, Vector* dx, Vector* dz) const {
  Eigen::MatrixXd X, Z;
  solveLastSystem(Eigen::MatrixXd(rf), Eigen::MatrixXd(rz), &X, &Z);
  *dx = X.col(0);
  *dz = Z.cols() ? Vector(Z.col(0)) : Vector();
}

void FeSolver::solveLastSystem(const Eigen::MatrixXd& rf, const Eigen::MatrixXd& rz, Eigen::MatrixXd* dx,
                               Eigen::MatrixXd* dz) const {
  const int nf = static_cast<int>(free_.size());
  const Eigen::Index nr = rf.cols();
  Eigen::MatrixXd rff(nf, nr);
  for (int i = 0; i < nf; ++i) rff.row(i) = rf.row(free_[i]);
  Eigen::MatrixXd dxf;
  dx->setZero(model_.numDofs(), nr);
  if (coupling_) {
    Eigen::VectorXd phi0 = Eigen::VectorXd::Zero(lambdaC_.size());
    Eigen::MatrixXd G, lam;
    coupling_->constraints(&phi0, &G);
    // The driven rows of rf act on the coupling through J' (as the reactions do in its
    // residual). The bordered solve takes residuals: pass the negated right-hand sides.
    Eigen::MatrixXd rfc(drivenDofs_.size(), nr);
    for (std::size_t k = 0; k < drivenDofs_.size(); ++k) rfc.row(k) = rf.row(drivenDofs_[k]);
    const Eigen::MatrixXd rzAll = rz + Jlast_.transpose() * rfc;
    couplingSolve(-rff, -rzAll, Eigen::MatrixXd::Zero(G.rows(), nr), G, dxf, *dz, lam);
    const Eigen::MatrixXd dc = Jlast_ * *dz;
    for (std::size_t k = 0; k < drivenDofs_.size(); ++k) dx->row(drivenDofs_[k]) = dc.row(k);
  } else {
    dxf = lin_.solve(rff);
    dz->resize(0, nr);
  }
  for (int i = 0; i < nf; ++i) dx->row(free_[i]) = dxf.row(i);
}

SolveStats FeSolver::newton(double h, Kind kind, Vector& x, const Vector& xn, const Vector& vn, const Vector& Fn) {
  const FeSettings& s = model_.settings();
  SolveStats st;
  Vector f;
  // attempt() keeps the start-of-step force and energy only where the correction applies.
  const bool energyConsistent = kind == Kind::Trap && fnInternal_.size() == x.size();
  const bool nonConservative = energyConsistent && anyNonConservativeTerm();
  double storedX = 0;
  bool storedKnown = false;
  SparseMatrix K = model_.pattern(), A = model_.pattern();
  // System matrix A = cm M + ck K(x) + cd K(x_n).
  double cm = 0, ck = 1, cd = 0;
  if (kind == Kind::BE) {
    cm = 1 / (h * h) + s.massDamping / h;
    cd = s.stiffnessDamping / h;
  } else if (kind == Kind::Trap) {
    cm = 2 / (h * h) + s.massDamping / h;
    ck = 0.5;
    cd = s.stiffnessDamping / h;
  }
  const int nf = static_cast<int>(free_.size());
  const int nz = coupling_ ? coupling_->numUnknowns() : 0;
  Vector Rf(nf), dx(nf), xPrev, dz = Vector::Zero(nz), zPrev, lamPrev, lamNew;
  Vector rTot = Vector::Zero(nz), phi;
  Eigen::MatrixXd B, G;
  bool freshB = false;  // B is this iteration's
  double r0 = -1, rPrev = 1e300, lastStep = 1e300;
  bool laterSolve = false;  // not the step's first solve: its start may already be converged
  // Modified Newton (settings_.reuseFactorization): the factorisation of an earlier
  // iteration, solve or step is kept while each iteration still reduces the residual by
  // `contraction`; iterations that keep it assemble the force only (and, coupled, skip the
  // bodies' Jacobian). The convergence tests are the same, so the answer is that of full
  // Newton to the solver's tolerances. Coupled solves keep a factorisation (with its Schur
  // complement) within one step attempt only: a step never depends on an earlier step's
  // matrices, so a run restored from a snapshot continues with the same numbers.
  const bool reuse = settings_.reuseFactorization;
  constexpr double contraction = 0.25;
  const bool factorFits = reuse && factorValid_ && (!coupling_ || factorThisAttempt_) && lastCm_ == cm && lastCk_ == ck &&
                          lastCd_ == cd;
  bool haveFactor = factorFits;
  // The converged tangent is needed as the next step's damping / trapezoidal tangent.
  const bool needConvergedK = kind == Kind::Trap || (kind == Kind::BE && s.stiffnessDamping != 0) || !reuse;
  const bool startTangentValid = kind == Kind::Trap || (kind == Kind::BE && s.stiffnessDamping != 0);  // Kn_ = K(x_n)
  auto freePart = [&](const Vector& R) {
    Vector out(nf);
    for (int i = 0; i < nf; ++i) out[i] = R[free_[i]];
    return out;
  };
  // Trial point at step fraction alpha along the last direction (free DOFs, coupling
  // unknowns and multipliers), with the driven nodes placed where the coupling puts them.
  auto moveTo = [&](double a) {
    for (int i = 0; i < nf; ++i) x[free_[i]] = xPrev[free_[i]] + a * dx[i];
    if (!coupling_) return;
    z_ = zPrev + a * dz;
    lambdaC_ = lamPrev + a * (lamNew - lamPrev);
  };
  auto placeDriven = [&]() {
    if (!coupling_) return;
    coupling_->setIncrement(z_);
    const Vector xc = coupling_->drivenPositions();
    for (std::size_t k = 0; k < drivenDofs_.size(); ++k) x[drivenDofs_[k]] = xc[k];
  };
  // Line search along the last Newton direction, on g(alpha) = dx . R(x + alpha dx) (the
  // directional derivative of the incremental potential): the full step is checked on the
  // next iteration's own assembly, so an accepted full step costs nothing extra.
  bool pending = false;
  double alpha = 1, aPrev = 0, g0 = 0, gPrev = 0;
  int lsIter = 0, solves = 0;
  for (int evals = 0; evals < 4 * settings_.maxNewtonIterations + 40; ++evals) {
    placeDriven();
    // Force only while a kept factorisation is expected to serve the next direction, and at
    // the step's first iteration when the start-of-step tangent K(x_n) is at hand (it stands
    // in for K at the predictor, one step-length away, in that iteration's matrix).
    const bool chord = settings_.startTangentFirstIteration && startTangentValid && solves == 0 && stepR0_ < 0 &&
                       !reuseLastAssembly_ && Kn_.nonZeros() == K.nonZeros();
    bool withK = (!reuse || !haveFactor) && !chord;
    if (reuseLastAssembly_ && lastX_.size() == x.size() && x == lastX_ && lastK_.nonZeros() == K.nonZeros()) {
      f = lastF_;  // the previous solve ended here with the same multipliers (attempt())
      K = lastK_;
      withK = true;
      reuseLastAssembly_ = false;
      storedKnown = false;
    } else try {
      reuseLastAssembly_ = false;
      storedX = model_.assemble(x, &f, withK ? &K : nullptr);
      storedX += addTerms(x, f, withK ? &K : nullptr);
      storedKnown = true;
    } catch (const InvertedElement&) {
      if (!pending || lsIter > 30) throw;
      alpha *= 0.5;  // never step into an inverted configuration
      ++lsIter;
      moveTo(alpha);
      continue;
    }
    Vector R = residual(h, kind, x, xn, vn, Fn, f, Dn_);
    if (energyConsistent) {
      // Discrete gradient: (f_n + f)/2 + c dx with (f_n + f)/2 . dx + c dx.dx = W(x) - W(x_n).
      // Its own derivative (c I plus a dense rank-one part) is left out of the Newton matrix:
      // c is of the order of the rule's quadrature error (|dx|^2 times the third derivative of W).
      const Vector d = x - xn;
      const double d2 = d.squaredNorm();
      if (d2 > 1e-28 * length_ * length_) {
        if (!storedKnown) storedX = storedEnergy(x);
        // Only the conservative forces: the others (fnInternal_ holds none) enter as the plain average.
        const double fd = nonConservative ? (f - nonConservativeForce(x)).dot(d) : f.dot(d);
        const double c = (storedX - storedN_ - 0.5 * (fnInternal_.dot(d) + fd)) / d2;
        R += c * d;
      }
    }
    Rf = freePart(R);
    double rn2 = Rf.squaredNorm();
    double phiErr = 0;
    if (coupling_) {
      coupling_->constraints(&phi, &G);
      if (lambdaC_.size() != G.rows()) lambdaC_ = Vector::Zero(G.rows());
      // The bodies' Jacobian B only where a refactorisation may follow (else below, when one does).
      freshB = !(reuse && haveFactor);
      coupling_->residual(drivenPart(R), lambdaC_, &rTot, freshB ? &B : nullptr);
      rn2 += rTot.squaredNorm();
      phiErr = phi.size() ? phi.lpNorm<Eigen::Infinity>() : 0.0;
    }
    const double rn = std::sqrt(rn2);
    if (!std::isfinite(rn)) throw Diverged{solves, rn};
    if (pending && settings_.lineSearch && coupling_ && lsIter < 6 && rn > rPrev && alpha > 0.1) {
      // Coupled: the bordered system is not the Hessian of one potential, so backtrack on
      // the residual norm instead (a Newton direction decreases it for small enough alpha).
      alpha *= 0.5;
      ++lsIter;
      moveTo(alpha);
      continue;
    }
    if (pending && settings_.lineSearch && !coupling_ && g0 < 0 && lsIter < 6) {
      const double g = dx.dot(Rf) + dz.dot(rTot);
      if (std::abs(g) > 0.9 * std::abs(g0)) {
        double next = alpha - g * (alpha - aPrev) / (g - gPrev);
        if (!std::isfinite(next) || next <= 0.05 || next >= alpha + 1e-12) next = 0.5 * alpha;
        aPrev = alpha;
        gPrev = g;
        alpha = std::max(next, 0.05);
        ++lsIter;
        moveTo(alpha);
        continue;
      }
    }
    if (pending) lastStep = alpha * std::max(dx.lpNorm<Eigen::Infinity>(), nz ? dz.lpNorm<Eigen::Infinity>() : 0.0);
    pending = false;
    core::logDebug() << "newton " << solves << ": residual " << rn << " N (bodies " << (coupling_ ? rTot.norm() : 0.0)
                     << "), alpha " << alpha << ", last update " << lastStep << " m"
                     << (coupling_ ? ", constraint error " + std::to_string(phiErr) + " m" : std::string());
    // Tolerances. The tight one refers to the step: its first residual, or the internal
    // forces there when larger (a step that starts nearly at rest is not solved to
    // round-off), so the augmented-Lagrangian solves after the first, which start nearly
    // converged, are not held to more. The loose (inexact inner) one refers to this solve's
    // first residual, which shrinks with the multiplier updates.
    if (r0 < 0) {
      r0 = rn;
      if (stepR0_ < 0) {
        Vector ff(nf);
        for (int i = 0; i < nf; ++i) ff[i] = f[free_[i]];
        stepR0_ = std::max(rn, ff.norm());
      } else {
        laterSolve = true;
      }
    }
    const double ref = stepR0_;
    lastResidual_ = R;
    st.residual = rn;
    // Converged: (a) the residual is below the absolute floor; (b) it fell by rtol; or (c) the
    // last update is negligible against this solve's displacement (round-off level) and the
    // residual fell by sqrt(rtol). Coupled constraints must hold in every case.
    double disp = 0;
    for (int i = 0; i < nf; ++i) disp = std::max(disp, std::abs(x[free_[i]] - xn[free_[i]]));
    if (nz) disp = std::max(disp, z_.lpNorm<Eigen::Infinity>());
    disp = std::max(disp, 1e-12 * length_);
    const bool loose = rtolOverride_ > 0;
    const double rtol = settings_.residualTolerance;
    const bool small = solves > 0 && lastStep <= settings_.displacementTolerance * disp &&
                       rn <= std::sqrt(loose ? rtolOverride_ : rtol) * (loose ? r0 : ref);
    const bool held = phiErr <= settings_.constraintTolerance;
    const bool relative = solves > 0 || laterSolve || ref > rn;
    lastTight_ = held && (rn <= settings_.absoluteForceTolerance || (relative && rn <= rtol * ref));
    const bool looseMet = loose && solves > 0 && rn <= rtolOverride_ * r0;
    if (held && (lastTight_ || looseMet || small)) {
      st.newtonIterations = solves;
      // Force and tangent at the converged state: the next step starts here. A tangent
      // still to assemble is assembled when the step ends (attempt()): only the step's
      // last solve's is used, and an augmented-Lagrangian step has several.
      lastX_ = x;
      lastF_ = f;
      if (withK) {
        std::swap(lastK_, K);
      } else {
        lastK_.resize(0, 0);  // no tangent here (yet, or not needed by the next step)
        if (needConvergedK)
          convergedKPending_ = true;
        else
          lastX_.resize(0);
      }
      return st;
    }
    if (solves == settings_.maxNewtonIterations) break;
    const bool refactor = !reuse || !haveFactor || rn > contraction * rPrev;
    if (refactor) {
      if (!withK && !chord) {
        model_.assemble(x, &f, &K);
        addTerms(x, f, &K);
      }
      formStepMatrix(withK || !chord ? K : Kn_, cm, ck, cd, A);
      reduce(A);
      factorValid_ = false;
      if (!lin_.factorize(Aff_)) throw Diverged{solves, rn};
      if (coupling_) {
        if (!freshB) coupling_->residual(drivenPart(R), lambdaC_, &rTot, &B);
        couplingSchur(A, coupling_->drivenJacobian(), B, x);
        factorThisAttempt_ = true;
      }
      Afull_ = A;
      ++st.factorizations;
      haveFactor = true;
      factorValid_ = true;
    }
    xPrev = x;
    if (coupling_) {
      zPrev = z_;
      lamPrev = lambdaC_;
      lamNew = lambdaC_;
      couplingDirection(Rf, rTot, phi, G, dx, dz, lamNew);
    } else {
      dx = -lin_.solve(Rf);
    }
    ++solves;
    g0 = dx.dot(Rf) + dz.dot(rTot);
    gPrev = g0;
    aPrev = 0;
    alpha = 1;
    lsIter = 0;
    pending = true;
    moveTo(1.0);
    rPrev = rn;
  }
  throw Diverged{solves, st.residual};
}

SolveStats FeSolver::attempt(double h, Kind kind, const Vector& xTarget) {
  const Vector xn = x_, vn = v_;
  Vector x = x_;
  if (kind != Kind::Static) x += h * v_;
  for (int d : fixedDofs_) x[d] = xTarget[d];
  for (ForceTerm* t : terms_) t->beginStep(kind == Kind::Static ? 0.0 : h, kind == Kind::Trap, xn, vn);
  if (coupling_) {
    coupling_->beginStep(kind == Kind::Static ? 0.0 : h, kind == Kind::Trap);
    z_ = coupling_->predictor();  // the multipliers start from the last step's
  }
  Vector Fn;
  const FeSettings& fs = model_.settings();
  if (Kn_.nonZeros() != model_.pattern().nonZeros()) Kn_ = model_.pattern();
  const auto zeroDamping = [&] {  // no damping matrix in this step (static, or beta = 0)
    if (Dn_.nonZeros() != model_.pattern().nonZeros()) Dn_ = model_.pattern();
    std::fill(Dn_.valuePtr(), Dn_.valuePtr() + Dn_.nonZeros(), 0.0);
    DnX_.resize(0);
  };
  if (kind == Kind::Trap || (kind == Kind::BE && fs.stiffnessDamping != 0)) {
    // Force and tangent at the start of the step: those of the last converged solve when it
    // ended here (the activations of the previous step, i.e. the state at t_n), else
    // assembled now.
    Vector f;
    if (lastX_.size() == xn.size() && lastK_.nonZeros() == Kn_.nonZeros() && lastX_ == xn) {
      f = lastF_;
      Kn_ = lastK_;
    } else {
      model_.assemble(xn, &f, &Kn_);
      addTerms(xn, f, &Kn_);
    }
    if (fs.stiffnessDamping != 0) {
      // D(x_n) with the activations of the state at t_n (those of the step that ended there,
      // as K(x_n) above), so that the step's response to new activations is exactly what the
      // linearisation (one back-solve per exciter) gives. Kept while steps restart from x_n.
      const auto at = [&](const Vector& where, const SparseMatrix& D) {
        return where.size() == xn.size() && where == xn && D.nonZeros() == model_.pattern().nonZeros();
      };
      if (!at(DnX_, Dn_)) {
        if (at(lastDX_, lastD_))
          Dn_ = lastD_;
        else
          model_.assembleViscous(xn, &Dn_);
        DnX_ = xn;
      }
    } else {
      zeroDamping();
    }
    if (kind == Kind::Trap) {
      Fn = model_.gravityForce() + fext_ - f - fs.massDamping * (model_.massMatrix() * vn) - fs.stiffnessDamping * (Dn_ * vn);
      if (settings_.energyConsistentTrapezoid && fs.incompressibility != Incompressibility::Hard) {
        fnInternal_ = anyNonConservativeTerm() ? Vector(f - nonConservativeForce(xn)) : f;
        storedN_ = storedEnergy(xn);
      } else {
        fnInternal_.resize(0);
      }
    }
  } else {
    std::fill(Kn_.valuePtr(), Kn_.valuePtr() + Kn_.nonZeros(), 0.0);
    zeroDamping();
  }
  SolveStats total;
  const bool hard = model_.settings().incompressibility == Incompressibility::Hard;
  double prevErr = 1e300;
  const double kappa0 = model_.penaltyBulkModulus();
  struct RestorePenalty {  // the raised penalty lasts for this step only
    FeModel& m;
    double k;
    Vector& lastX;
    ~RestorePenalty() {
      if (m.penaltyBulkModulus() != k) lastX.resize(0);  // the stored tangent used another penalty
      m.setPenaltyBulkModulus(k);
    }
  } restore{model_, kappa0, lastX_};
  // Inexact augmented Lagrangian: while the multipliers are still being updated the inner
  // Newton solves stop at a loose tolerance (their solution is about to change anyway); once
  // the volume tolerance is met, one tight solve with the final multipliers ends the step.
  const double loose = std::max(settings_.residualTolerance, settings_.augmentedInnerTolerance);
  bool tight = !hard || loose <= settings_.residualTolerance;
  struct ResetTolerance {
    double& r;
    ~ResetTolerance() { r = 0; }
  } resetTol{rtolOverride_};
  stepR0_ = -1;
  factorThisAttempt_ = false;
  convergedKPending_ = false;
  for (int aug = 0;; ++aug) {
    rtolOverride_ = tight ? 0.0 : loose;
    const SolveStats s = newton(h, kind, x, xn, vn, Fn);
    total.newtonIterations += s.newtonIterations;
    total.factorizations += s.factorizations;
    total.residual = s.residual;
    if (!hard) break;
    const std::vector<double> jb = model_.volumeRatios(x);
    double err = 0;
    for (double j : jb) err = std::max(err, std::abs(j - 1));
    total.volumeError = err;
    core::logDebug() << "augmented " << aug << (tight ? " (tight)" : " (loose)") << ": max |Jbar - 1| " << err;
    if (tight && err <= model_.settings().volumeTolerance) break;
    if (err <= model_.settings().volumeTolerance) {
      if (lastTight_) break;  // the loose solve already met the tight tolerance
      tight = true;  // converge the inner solve with these multipliers, from where it ended
      reuseLastAssembly_ = true;
      continue;
    }
    if (aug >= settings_.maxAugmentedIterations)
      throw NumericalError("FE solver: hard incompressibility not reached after " + std::to_string(aug) +
                           " augmented-Lagrangian iterations (max |Jbar - 1| = " + std::to_string(err) + ")");
    model_.updatePressureMultipliers(jb);  // the ratios just measured
    // Slow progress (stiff active fibres against the penalty): raise the penalty, up to
    // 1e4 times the shear modulus; the multipliers carry what has been reached.
    if (aug > 0 && err > 0.3 * prevErr)
      model_.setPenaltyBulkModulus(std::min(4 * model_.penaltyBulkModulus(), 1e4 * model_.matrixMaterial().shearModulus()));
    prevErr = err;
    ++total.augmentedIterations;
  }
  if (convergedKPending_) {
    // The last solve's converged tangent, the next step's K(x_n) (dropped below when the
    // penalty was raised in this step).
    convergedKPending_ = false;
    if (model_.penaltyBulkModulus() == kappa0) {
      Vector f;
      model_.assemble(x, &f, &lastK_);
      addTerms(x, f, &lastK_);
    }
  }
  if (kind == Kind::BE) v_ = (x - xn) / h;
  if (kind == Kind::Trap) v_ = 2.0 * (x - xn) / h - vn;
  if (coupling_) {
    coupling_->endStep(z_, lambdaC_);
    const Vector vc = coupling_->drivenVelocities();
    for (std::size_t k = 0; k < drivenDofs_.size(); ++k) v_[drivenDofs_[k]] = vc[k];
  }
  x_ = x;
  t_ += h;
  if (kind != Kind::Static && fs.stiffnessDamping != 0) {
    model_.assembleViscous(x_, &lastD_);  // the next step's D(x_n), with this step's activations
    lastDX_ = x_;
  }
  return total;
}

SolveStats FeSolver::step(double h) {
  if (!(h > 0)) throw InputError("FE solver: time step must be positive");
  const Kind kind = settings_.integrator == Integrator::Trapezoidal ? Kind::Trap : Kind::BE;
  // Substepping stack: (step size, target of the prescribed DOFs at its end, depth).
  const Vector x0 = x_, target = xPrescribed_;
  struct Sub {
    double h;
    double frac;  // fraction of the prescribed motion reached at the end of this substep
    int depth;
  };
  std::vector<Sub> todo = {{h, 1.0, 0}};
  SolveStats total;
  double reached = 0;
  // A step that fails leaves the state as it was before the step (not at a substep).
  const Vector v0 = v_;
  const double t0 = t_;
  const std::vector<double> lambda0 = model_.pressureMultipliers();
  const std::vector<double> coupled0 = coupling_ ? coupling_->saveState() : std::vector<double>();
  struct Rollback {
    FeSolver& s;
    const Vector &x, &v;
    double t;
    const std::vector<double>& lam;
    const std::vector<double>& coupled;
    bool armed = true;
    ~Rollback() {
      if (!armed) return;
      s.x_ = x;
      s.v_ = v;
      s.t_ = t;
      s.model_.setPressureMultipliers(lam);
      if (s.coupling_) s.coupling_->restoreState(coupled);
    }
  } rollback{*this, x0, v0, t0, lambda0, coupled0};
  while (!todo.empty()) {
    const Sub sub = todo.back();
    todo.pop_back();
    Vector xt = target;
    for (int d : fixedDofs_) xt[d] = x0[d] + sub.frac * (target[d] - x0[d]);
    const Vector xs = x_, vs = v_;
    const double ts = t_;
    const std::vector<double> lam = model_.pressureMultipliers();
    const std::vector<double> cs = coupling_ ? coupling_->saveState() : std::vector<double>();
    auto restore = [&]() {
      x_ = xs, v_ = vs, t_ = ts;
      model_.setPressureMultipliers(lam);
      if (coupling_) coupling_->restoreState(cs);
    };
    try {
      const SolveStats s = attempt(sub.h, kind, xt);
      total.newtonIterations += s.newtonIterations;
      total.factorizations += s.factorizations;
      total.augmentedIterations += s.augmentedIterations;
      total.residual = s.residual;
      total.volumeError = s.volumeError;
      reached = sub.frac;
    } catch (const InvertedElement& e) {
      restore();
      if (sub.depth >= settings_.maxRetries)
        throw NumericalError("FE solver: element " + std::to_string(e.element) + " inverted (det F = " +
                             std::to_string(e.detF) + ") at t = " + std::to_string(t_) + " s even with the step reduced to " +
                             std::to_string(sub.h) + " s");
      ++total.retries;
      const double mid = reached + 0.5 * (sub.frac - reached);
      todo.push_back({sub.h / 2, sub.frac, sub.depth + 1});
      todo.push_back({sub.h / 2, mid, sub.depth + 1});
    } catch (const Diverged& d) {
      restore();
      if (sub.depth >= settings_.maxRetries)
        throw NumericalError("FE solver: Newton did not converge at t = " + std::to_string(t_) + " s (residual " +
                             std::to_string(d.residual) + " N after " + std::to_string(d.iterations) +
                             " iterations) even with the step reduced to " + std::to_string(sub.h) + " s");
      ++total.retries;
      const double mid = reached + 0.5 * (sub.frac - reached);
      todo.push_back({sub.h / 2, sub.frac, sub.depth + 1});
      todo.push_back({sub.h / 2, mid, sub.depth + 1});
    }
  }
  xPrescribed_ = target;
  rollback.armed = false;
  return total;
}

SolveStats FeSolver::solveStatic() {
  const Vector x0 = x_;
  const std::vector<double> lam = model_.pressureMultipliers();
  const std::vector<double> cs0 = coupling_ ? coupling_->saveState() : std::vector<double>();
  try {
    SolveStats s = attempt(0, Kind::Static, xPrescribed_);
    v_.setZero();
    return s;
  } catch (const Diverged&) {
  } catch (const InvertedElement&) {
  }
  // Load stepping: gravity, activations and prescribed motion ramped in increments.
  x_ = x0;
  model_.setPressureMultipliers(lam);
  if (coupling_) coupling_->restoreState(cs0);
  std::vector<double> act;
  for (const FeBundle& b : model_.bundles()) act.push_back(b.activation);
  const Vector target = xPrescribed_;
  SolveStats total;
  const int n = 8;
  for (int k = 1; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    std::vector<double> a = act;
    for (double& v : a) v *= s;
    model_.setActivations(a);
    Vector xt = target;
    for (int d : fixedDofs_) xt[d] = x0[d] + s * (target[d] - x0[d]);
    loadScale_ = s;
    try {
      const SolveStats st = attempt(0, Kind::Static, xt);
      total.newtonIterations += st.newtonIterations;
      total.factorizations += st.factorizations;
      total.augmentedIterations += st.augmentedIterations;
      total.residual = st.residual;
    } catch (const InvertedElement& e) {
      model_.setActivations(act);
      model_.setPressureMultipliers(lam);
      loadScale_ = 1;
      x_ = x0;  // a failed solve leaves the state as it was
      if (coupling_) coupling_->restoreState(cs0);
      throw NumericalError("FE solver: static solve inverted element " + std::to_string(e.element) + " at load fraction " +
                           std::to_string(s));
    } catch (const Diverged& d) {
      model_.setActivations(act);
      model_.setPressureMultipliers(lam);
      loadScale_ = 1;
      x_ = x0;  // a failed solve leaves the state as it was
      if (coupling_) coupling_->restoreState(cs0);
      throw NumericalError("FE solver: static solve did not converge at load fraction " + std::to_string(s) +
                           " (residual " + std::to_string(d.residual) + " N)");
    }
    ++total.retries;
  }
  loadScale_ = 1;
  v_.setZero();
  return total;
}

Vector FeSolver::reactionForces() const {
  Vector r(fixedDofs_.size());
  for (std::size_t k = 0; k < fixedDofs_.size(); ++k) r[k] = lastResidual_.size() ? lastResidual_[fixedDofs_[k]] : 0.0;
  return r;
}

double FeSolver::addTerms(const Vector& x, Vector& f, SparseMatrix* K) const {
  double e = 0;
  for (ForceTerm* t : terms_) e += t->add(x, f, K);
  return e;
}

Vector FeSolver::nonConservativeForce(const Vector& x) const {
  Vector g = Vector::Zero(x.size());
  for (ForceTerm* t : terms_)
    if (!t->conservative()) t->add(x, g, nullptr);
  return g;
}

bool FeSolver::anyNonConservativeTerm() const {
  for (const ForceTerm* t : terms_)
    if (!t->conservative()) return true;
  return false;
}

double FeSolver::storedEnergy(const Vector& x) const {
  double stored = model_.assemble(x, nullptr, nullptr);
  Vector f = Vector::Zero(model_.numDofs());
  return stored + addTerms(x, f, nullptr);
}

double FeSolver::totalEnergy() const {
  const double stored = storedEnergy(x_);
  const double kinetic = 0.5 * v_.dot(model_.massMatrix() * v_);
  return kinetic + stored - (model_.gravityForce() + fext_).dot(x_ - model_.restPositions());
}

}  // namespace orosim::fem
