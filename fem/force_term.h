// An extra force inside the FE Newton solve, with its stiffness: contact penalties, springs
// to fixed points, loads that depend on the configuration. add() contributes to the internal
// force vector f (the convention of FeModel::assemble: the residual is M a + f - f_ext, so a
// force g pushing on the body enters as f -= g) and its derivative df/dx to K, which has
// the model's pattern (nodal 3x3 diagonal blocks always exist in it).
#pragma once
#include "fem/fe_model.h"

namespace orosim::fem {

class ForceTerm {
 public:
  virtual ~ForceTerm() = default;
  // Returns the term's stored energy (for energy bookkeeping; 0 when not conservative).
  virtual double add(const Vector& x, Vector& f, SparseMatrix* K) = 0;
};

}  // namespace orosim::fem
