// A subsystem whose unknowns join the FE Newton solve: rigid bodies (or anything else) that
// drive some FE nodes and feel the nodal reactions. FeSolver solves one monolithic implicit
// step over the free FE DOFs x_f, the coupling's unknowns z and its constraint multipliers
// lambda by eliminating x_f with the factorised FE matrix (a Schur complement on the few z):
//
//   [ A_ff       A_fc J             0  ] [dx_f ]     [ R_f               ]
//   [ J'A_cf     J'A_cc J + B       G' ] [dz   ] = - [ r(R_c, lam)       ]
//   [ 0          G                  0  ] [lam  ]     [ phi               ]
//
// A is the FE step matrix (force per length), R the FE residual (N) with R_c its rows at the
// driven DOFs (the force the coupling must exert on the driven nodes), J = dx_c/dz, r and B
// = dr/dz the coupling's residual (with J'R_c + G'lam in it) and its Jacobian, phi the position-level constraint
// errors and G = dphi/dz. z is a generalised displacement over the step (for rigid bodies
// h times the mobilities' mean velocity), so every block is in force per length units.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace orosim::fem {

class BoundaryCoupling {
 public:
  virtual ~BoundaryCoupling() = default;

  // The FE nodes this coupling drives (each with its 3 DOFs); fixed for the coupling's life.
  virtual const std::vector<int>& drivenNodes() const = 0;
  virtual int numUnknowns() const = 0;

  // A step (or substep) of size h starts from the coupling's current state; trapezoidal
  // when true, else backward Euler. The trial increment is z = 0.
  virtual void beginStep(double h, bool trapezoidal) = 0;
  // The first Newton guess of z for this step (constant velocity, like the FE's x_n + h v_n).
  virtual Eigen::VectorXd predictor() const = 0;
  // Moves the trial configuration to the increment z (numUnknowns()).
  virtual void setIncrement(const Eigen::VectorXd& z) = 0;
  // Positions of the driven nodes at the trial configuration, 3 per node in drivenNodes()
  // order, and their Jacobian dx_c/dz (3 n_driven x numUnknowns).
  virtual Eigen::VectorXd drivenPositions() const = 0;
  // Their velocities at the trial configuration (the FE takes them at the end of a step
  // instead of its own difference formula, which for the trapezoidal rule would oscillate).
  virtual Eigen::VectorXd drivenVelocities() const = 0;
  virtual Eigen::MatrixXd drivenJacobian() const = 0;
  // The coupling's residual r (numUnknowns, force units) at the trial configuration with the
  // FE's reactions Rc (3 per driven node, the force the coupling must exert on each node)
  // included as J' Rc and the constraint forces as G' lambda, and B = dr/dz with Rc and
  // lambda held fixed (the solver adds the FE part): B includes the geometric stiffness of
  // the reactions and of the constraint forces, which Newton needs to converge quadratically.
  virtual void residual(const Eigen::VectorXd& Rc, const Eigen::VectorXd& lambda, Eigen::VectorXd* r,
                        Eigen::MatrixXd* B) = 0;
  // Position constraint errors phi (m) and G = dphi/dz at the trial configuration.
  virtual void constraints(Eigen::VectorXd* phi, Eigen::MatrixXd* G) const = 0;
  // Accepts the trial configuration (with the converged multipliers) as the state at the
  // end of the step.
  virtual void endStep(const Eigen::VectorXd& z, const Eigen::VectorXd& lambda) = 0;

  // Snapshots for the solver's step rollback and substepping.
  virtual std::vector<double> saveState() const = 0;
  virtual void restoreState(const std::vector<double>& s) = 0;
};

}  // namespace orosim::fem
