// Successive-frame displacements from the tagged-MRI fields T(1->n) (first seed, Sec. 2.3):
// T(n->n+1) = T(n->1) o T(1->n+1), i.e. for displacements
//   u_{n->n+1}(x) = u_{n->1}(x) + u_{1->n+1}(x + u_{n->1}(x)),
// with u_{n->1} the inverse of u_{1->n} (field_inversion.h), all on the grid of u_{1->n}.
#pragma once
#include <vector>

#include "src/motion/field_inversion.h"

namespace orosim::motion {

// The displacement of x -> (x + a(x)) + b(x + a(x)): c(x) = a(x) + b(x + a(x)), sampled at
// a's voxels (b interpolated, outside its grid by b's policy).
DisplacementField composeDisplacements(const DisplacementField& a, const DisplacementField& b, std::string name);

// fromTf1[i] = u_{1->i+2} (TF2, TF3, ...; TF1 is the identity and has no field). Returns
// steps[i] = u_{i+1->i+2}: steps[0] = u_{1->2} itself, then one inversion and one
// composition per frame. `reports` (if given) receives one InversionReport per inversion
// (fromTf1.size() - 1 of them).
std::vector<DisplacementField> successiveDisplacements(const std::vector<DisplacementField>& fromTf1,
                                                       const InversionOptions& options = {},
                                                       std::vector<InversionReport>* reports = nullptr);

}  // namespace orosim::motion
