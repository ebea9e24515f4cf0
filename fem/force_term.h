// An extra force inside the FE Newton solve, with its stiffness: contact penalties, springs
// to fixed points, loads that depend on the configuration, muscles from a node to a body.
// add() contributes to the internal force vector f (the convention of FeModel::assemble: the
// residual is M a + f - f_ext, so a force g pushing on the body enters as f -= g) and its
// derivative df/dx to K, which has the model's pattern (nodal 3x3 diagonal blocks always
// exist in it).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "fem/fe_model.h"

namespace orosim::fem {

// One FE DOF's derivative of a term's force with respect to the coupling's unknowns z
// (fem/boundary_coupling.h), in N per unit of z.
struct CouplingRow {
  int dof = -1;
  Eigen::RowVectorXd d;
};

class ForceTerm {
 public:
  virtual ~ForceTerm() = default;
  // Returns the term's stored energy (for energy bookkeeping; 0 when not conservative).
  virtual double add(const Vector& x, Vector& f, SparseMatrix* K) = 0;
  // Every step attempt starts with this: h = 0 for a static solve, else the step size and
  // the rule; xn, vn the start state (a term with velocity dependence takes the end-of-step
  // velocity of the rule from them: (x - xn)/h, or 2 (x - xn)/h - vn).
  virtual void beginStep(double /*h*/, bool /*trapezoidal*/, const Vector& /*xn*/, const Vector& /*vn*/) {}
  // True when the forces are the gradient of the energy add() returns. The trapezoidal
  // rule's discrete-gradient correction (SolverSettings::energyConsistentTrapezoid) applies
  // to those only; the others enter as the plain average of the step's end forces.
  virtual bool conservative() const { return true; }
  // Terms whose force also depends on the coupling's unknowns (a muscle from an FE node to a
  // body): the derivative of their contribution to f with respect to z at x (rows of free
  // DOFs only). The coupling's residual must hold the matching reaction on its side, so that
  // its derivative with respect to those DOFs is the transpose (an action-reaction pair of a
  // force with a potential in the pair's positions): the solver's bordered system assumes it.
  virtual void couplingDerivative(const Vector& /*x*/, std::vector<CouplingRow>* /*rows*/) const {}
};

}  // namespace orosim::fem
