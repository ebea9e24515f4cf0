// Implicit time integration and static equilibrium of an FeModel: backward Euler or the
// trapezoidal rule with Newton iterations, line search, residual and displacement
// convergence criteria, Rayleigh damping, gravity, fixed and prescribed nodes, the
// augmented-Lagrangian loop of hard incompressibility, and step retries with a smaller time
// step when an element inverts or Newton diverges.
#pragma once
#include <vector>

#include "fem/boundary_coupling.h"
#include "fem/fe_model.h"
#include "fem/force_term.h"
#include "fem/linear_solver.h"

namespace orosim::fem {

enum class Integrator { BackwardEuler, Trapezoidal };

struct SolverSettings {
  Integrator integrator = Integrator::BackwardEuler;
  int maxNewtonIterations = 30;
  double residualTolerance = 1e-8;      // relative to max(first residual of the step, |internal force| there)
  double absoluteForceTolerance = 1e-10; // N: converged when the residual is below this
  double displacementTolerance = 1e-9;  // last update relative to the displacement in the solve
  bool lineSearch = true;
  int maxAugmentedIterations = 30;  // hard incompressibility
  double augmentedInnerTolerance = 1e-4;  // relative residual of the inner solves before the last (<= rtol: all tight)
  int maxRetries = 4;               // step halvings after an inversion or a diverging Newton
  // Modified Newton: keeps a factorisation while each iteration reduces the residual by 4x
  // or more, across iterations, augmented-Lagrangian solves and (uncoupled) steps; coupled
  // to bodies, within one step attempt (with its Schur complement).
  bool reuseFactorization = false;
  double constraintTolerance = 1e-10;  // m: coupling position constraints at convergence
  // The step's first Newton matrix uses the start-of-step tangent K(x_n) when the step has
  // it (damping or trapezoidal), so that iteration assembles the force only.
  bool startTangentFirstIteration = true;
  // Trapezoidal rule only: replace the average of the internal forces at the step's ends by
  // its discrete-gradient correction (Gonzalez 1996), f_avg + c dx with c chosen so that
  // f_avg . dx equals the change of the stored energy over the step. The trapezoidal rule's
  // kinematics are unchanged; without it the rule's quadrature error of the stored energy
  // accumulates (the template's exponential passive fibres gain energy step after step).
  // Not applied with hard incompressibility (its multipliers change within a step, so the
  // stored energy of the step's two ends is not one function).
  bool energyConsistentTrapezoid = true;
};

struct SolveStats {
  int newtonIterations = 0;
  int factorizations = 0;
  int augmentedIterations = 0;
  int retries = 0;
  double residual = 0;      // final residual norm, N
  double volumeError = 0;   // max |Jbar - 1| at the end (hard incompressibility)
};

class FeSolver {
 public:
  explicit FeSolver(FeModel& model, SolverSettings s = {});

  FeModel& model() { return model_; }
  const SolverSettings& settings() const { return settings_; }
  void setSettings(const SolverSettings& s) { settings_ = s; }

  // Nodes held at their current positions (Dirichlet), or single DOFs (3 * node + axis).
  void fixNodes(const std::vector<int>& nodes);
  void fixDofs(const std::vector<int>& dofs);
  // Nodes whose motion is given from outside: setPrescribedPositions before each step.
  void prescribeNodes(const std::vector<int>& nodes);
  void setPrescribedPositions(const std::vector<int>& nodes, const std::vector<Vec3>& positions);
  void setPrescribedDofs(const std::vector<int>& dofs, const std::vector<double>& values);
  bool isConstrained(int node) const { return constrained_[3 * node] || constrained_[3 * node + 1] || constrained_[3 * node + 2]; }
  // Couples a subsystem (rigid bodies) into every step: its driven nodes become constrained
  // DOFs whose positions follow the coupling's unknowns, solved monolithically with the free
  // DOFs (see boundary_coupling.h). The coupling must outlive the solver; nullptr removes it.
  void setCoupling(BoundaryCoupling* c);
  BoundaryCoupling* coupling() const { return coupling_; }
  // Solves the last factorised coupled step system for a right-hand side (rf on all FE
  // DOFs: free rows directly, driven rows through J' onto the coupling's unknowns; rz on
  // the coupling's unknowns): returns dx on all FE DOFs
  // (driven rows from J dz, fixed rows 0) and dz. Constraints are held (G dz = 0). This is
  // the excitation response of the inverse controller.
  void solveLastSystem(const Vector& rf, const Vector& rz, Vector* dx, Vector* dz) const;
  // The same for several right-hand sides at once (one column each): one multi-column
  // back-solve with the factorisation and one LU of the bordered system for all columns.
  void solveLastSystem(const Eigen::MatrixXd& rf, const Eigen::MatrixXd& rz, Eigen::MatrixXd* dx, Eigen::MatrixXd* dz) const;
  // Refactorises the last step's system at the current (converged) state, with the
  // volumetric penalty scaled by `penaltyScale` (hard incompressibility: a stiff penalty
  // makes the linear response nearly isochoric, as the converged multipliers make the
  // step's). Later solveLastSystem calls use it; the next step refactorises as usual.
  void relinearize(double penaltyScale = 1.0);

  // Extra configuration-dependent forces with their tangent (contact), evaluated at every
  // Newton iteration; the term must outlive the solver.
  void addForceTerm(ForceTerm* t) { terms_.push_back(t); }

  // Applied nodal forces (N, 3 per node), constant over a step; zero by default.
  void setExternalForces(const Vector& f);
  const Vector& externalForces() const { return fext_; }

  const Vector& positions() const { return x_; }
  const Vector& velocities() const { return v_; }
  double time() const { return t_; }
  void setState(const Vector& x, const Vector& v);
  void setTime(double t) { t_ = t; }
  // The last converged force and tangent (the next step's start-of-step damping tangent and
  // trapezoidal force); saved with a state so a rerun of a step sees the same matrices.
  struct Cache {
    Vector x, f;
    SparseMatrix K;
  };
  Cache cache() const { return {lastX_, lastF_, lastK_}; }
  void setCache(const Cache& c) {
    lastX_ = c.x;
    lastF_ = c.f;
    lastK_ = c.K;
  }
  // The coupling's constraint multipliers of the last step: the next step's Newton starts
  // from them, so a saved state that must continue bit for bit (a checkpoint) keeps them.
  const Vector& couplingMultipliers() const { return lambdaC_; }
  void setCouplingMultipliers(const Vector& l) { lambdaC_ = l; }
  Vec3 position(int node) const { return x_.segment<3>(3 * node); }

  // One step of size h (substeps of h/2^k after inversions or divergence). Throws
  // NumericalError naming the element when even the smallest substep fails.
  SolveStats step(double h);
  // Static equilibrium under gravity and the current activations (load stepping when a full
  // step does not converge).
  SolveStats solveStatic();

  // Forces the constraints exert on the body at the constrained nodes after the last solve
  // (3 per constrained DOF, in the order of constrainedDofs()).
  Vector reactionForces() const;
  // The same at the coupling's driven DOFs, in drivenNodes() order (3 per node).
  Vector drivenReactions() const {
    return lastResidual_.size() ? drivenPart(lastResidual_) : Vector::Zero(drivenDofs_.size());
  }
  const std::vector<int>& freeDofs() const { return free_; }
  const std::vector<int>& constrainedDofs() const { return fixedDofs_; }
  // The last factorised system matrix on the free DOFs and a solve with it (for coupling and
  // for the inverse controller's excitation response).
  const SparseMatrix& systemMatrix() const { return Aff_; }
  // The last step matrix on all DOFs (same pattern as the model): its rows at the
  // constrained DOFs are the derivatives of the reaction forces with respect to every DOF.
  const SparseMatrix& fullSystemMatrix() const { return Afull_; }
  Vector solveWithSystem(const Vector& rhsFree) const { return lin_.solve(rhsFree); }
  double totalEnergy() const;
  const LinearSolver& linearSolver() const { return lin_; }  // kinetic + stored - gravity work, relative to the rest state

 private:
  enum class Kind { Static, BE, Trap };
  SolveStats attempt(double h, Kind kind, const Vector& xTarget);
  SolveStats newton(double h, Kind kind, Vector& x, const Vector& xn, const Vector& vn, const Vector& Fn);
  // Coupled Newton pieces: Schur complement on the coupling's unknowns (after a refactor) and
  // the bordered solve for one Newton direction.
  void couplingSchur(const SparseMatrix& A, const Eigen::MatrixXd& J, const Eigen::MatrixXd& B, const Vector& x);
  void couplingDirection(const Vector& Rf, const Vector& rTot, const Vector& phi, const Eigen::MatrixXd& G, Vector& dx,
                         Vector& dz, Vector& lambda) const;
  // The bordered solve for several right-hand sides (columns): dx_f, dz and the multiplier
  // increments.
  void couplingSolve(const Eigen::MatrixXd& Rf, const Eigen::MatrixXd& rTot, const Eigen::MatrixXd& phi,
                     const Eigen::MatrixXd& G, Eigen::MatrixXd& dx, Eigen::MatrixXd& dz, Eigen::MatrixXd& dlambda) const;
  void rebuildReduced();
  Vector drivenPart(const Vector& full) const;  // the coupling's driven DOFs of a full vector
  void formStepMatrix(const SparseMatrix& K, double cm, double ck, double cd, SparseMatrix& A);
  void reduce(const SparseMatrix& A);
  Vector residual(double h, Kind kind, const Vector& x, const Vector& xn, const Vector& vn, const Vector& Fn,
                  const Vector& f, const SparseMatrix& K) const;

  FeModel& model_;
  SolverSettings settings_;
  Vector x_, v_, xPrescribed_, fext_;
  // Trapezoidal steps: the internal force (with the force terms) and stored energy at x_n.
  Vector fnInternal_;
  double storedN_ = 0;
  // Stored energy of the FE model and the force terms at x (forces and tangents unchanged).
  double storedEnergy(const Vector& x) const;
  // The force terms at x added to f (and K); returns their stored energy.
  double addTerms(const Vector& x, Vector& f, SparseMatrix* K) const;
  // The non-conservative terms' part of f at x (ForceTerm::conservative).
  Vector nonConservativeForce(const Vector& x) const;
  bool anyNonConservativeTerm() const;
  double t_ = 0;
  std::vector<bool> constrained_;
  std::vector<int> free_, fixedDofs_, freeIndex_;
  SparseMatrix Aff_, Afull_;
  SparseMatrix Kn_;  // tangent at the start of the step (trapezoidal rule, first Newton matrix)
  SparseMatrix Dn_;  // viscous damping matrix at the start of the step (FeModel::assembleViscous)
  Vector DnX_;       // the positions Dn_ was assembled at
  SparseMatrix lastD_;  // D at the end of the last step attempt (lastDX_), with its activations
  Vector lastDX_;
  Vector lastX_, lastF_;  // last converged state, its internal force and tangent
  SparseMatrix lastK_;
  std::vector<int> reducedMap_;  // value index in the full matrix for each reduced value
  LinearSolver lin_;
  Vector lastResidual_;
  double length_ = 1;
  double loadScale_ = 1;  // static load stepping: fraction of gravity applied
  double rtolOverride_ = 0;
  bool factorValid_ = false;
  bool factorThisAttempt_ = false;  // coupled: lin_ and the Schur pieces are from this step attempt
  bool convergedKPending_ = false;  // lastX_, lastF_ are set, lastK_ is to be assembled there  // lin_ holds the step matrix with coefficients lastC*_ (relinearize clears it)
  double stepR0_ = -1;              // first residual of the current step (attempt)
  bool lastTight_ = false;          // the last Newton solve met the tight residual tolerance
  bool reuseLastAssembly_ = false;  // the next solve starts where the last ended, same forces
  double lastCm_ = 0, lastCk_ = 1, lastCd_ = 0;  // the last system's A = cm M + ck K + cd Kn
  // Coupling: driven DOFs (3 per driven node), the full-pattern entries coupling free rows
  // to driven columns (value index, free row, driven column) and driven to driven, the trial
  // unknowns and multipliers, and the last Schur pieces.
  std::vector<ForceTerm*> terms_;
  BoundaryCoupling* coupling_ = nullptr;
  std::vector<int> drivenDofs_;
  struct Entry {
    int k, row, col;
  };
  std::vector<Entry> fcEntries_, ccEntries_;
  Vector z_, lambdaC_;
  Eigen::MatrixXd W_, Y_, S_, Jlast_;
};

}  // namespace orosim::fem
