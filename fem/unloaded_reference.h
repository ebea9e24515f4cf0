// The unloaded reference configuration of an FE component: the rest shape X0 whose static
// equilibrium under a load (gravity) is a given shape, e.g. the TF1 tongue segmented from
// MRI, which is already sagged under gravity (supine). A model that adds gravity must start
// from X0, not from the measured shape, or it counts the sag twice (issue 11's "gravity
// missing" extension). Fixed-point iteration X0 <- X0 + (target - x(X0)) with one static
// solve per iteration (Sellier 2011; Bols et al. 2013), the fixed nodes held at the target.
#pragma once
#include <vector>

#include "fem/fe_model.h"
#include "src/core/mesh.h"
#include "src/core/model_file.h"

namespace orosim::fem {

struct UnloadedOptions {
  int maxIterations = 30;
  double tolerance = 1e-7;  // m: max |x(X0) - target| over the nodes at convergence
};

struct UnloadedResult {
  std::vector<Vec3> rest;    // X0, m
  int iterations = 0;        // static solves
  double residual = 0;       // max |x(X0) - target|, m
  std::vector<double> history;  // the residual after each solve
};

// `loaded`: the target shape (metres, the component's mesh with its sets and fields);
// `fixed`: nodes held (attachments), at their target positions. NumericalError when the
// iteration has not met the tolerance after maxIterations solves or a static solve fails.
UnloadedResult unloadedReference(const core::FeComponentSpec& spec, const core::VolumeMesh& loaded, const Vec3& gravity,
                                 const std::vector<int>& fixed, const UnloadedOptions& options = {});

}  // namespace orosim::fem
