// Inversion of a displacement field: given u (x -> x + u(x), e.g. T(1->n) from tagged MRI),
// the field v with x + v(x) + u(x + v(x)) = x, i.e. T(n->1).
//
// Per voxel x, the fixed point of Chen et al. 2008, v_0 = 0, v_k = -u(x + v_{k-1}), with u
// trilinearly interpolated. It converges when u is a contraction (||grad u||_2 < 1; about
// 17 iterations to 1e-4 voxel at ||grad u||_2 = 0.5, slowly beyond). Where it does not reach
// the tolerance within maxFixedPointIterations, or its residual grows, Newton's method on
// F(v) = v + u(x + v) = 0 with the interpolant's gradient (J = I + grad u, backtracking on
// |F|) takes over from the best fixed-point iterate. The field is checked first: a Jacobian
// determinant det(I + grad u) <= 0 at any voxel of the region of interest is an InputError
// naming the voxel (the map folds and has no inverse there). u is sampled by its own
// OutsidePolicy where x + v leaves the grid (Edge: the boundary values; Throw: InputError);
// the result has u's grid and policy.
#pragma once
#include <cstddef>

#include "src/motion/displacement_field.h"

namespace orosim::motion {

struct InversionOptions {
  int maxFixedPointIterations = 20;
  int maxNewtonIterations = 30;
  // Convergence: |v + u(x + v)| below this many of the field's smallest voxel spacing.
  double toleranceVoxels = 1e-4;
  // Optional scalar mask on the field's grid (nonzero = inside). The folding check and
  // the convergence requirement apply inside; outside, voxels are inverted as well as the
  // iterations manage and counted in InversionReport::unconvergedOutsideRoi.
  const core::Image* roi = nullptr;
};

struct InversionReport {
  std::size_t voxels = 0;
  std::size_t fixedPointVoxels = 0;  // converged by the fixed point alone
  std::size_t newtonVoxels = 0;      // needed the Newton fallback (and converged)
  std::size_t unconvergedOutsideRoi = 0;
  int maxFixedPointIterations = 0;  // over the voxels the fixed point converged
  double meanFixedPointIterations = 0;
  int maxNewtonIterations = 0;
  double maxResidualVoxels = 0;  // max |v + u(x + v)| / minSpacing over converged voxels
  double minJacobian = 0;        // smallest det(I + grad u) of the input in the roi
};

// Result of inverting at one world point x (mm).
struct PointInversion {
  Vec3 v = Vec3::Zero();
  bool converged = false;
  bool newton = false;
  int fixedPointIterations = 0;
  int newtonIterations = 0;
  double residual = 0;  // |v + u(x + v)|, mm
};

// The inverse displacement at a world point (no folding check; never throws for
// non-convergence: look at `converged`).
PointInversion invertAtPoint(const DisplacementField& u, const Vec3& x, const InversionOptions& options = {});

// The inverse on u's grid. Throws InputError for folding, NumericalError naming the voxel
// where neither method converges inside the roi.
DisplacementField invertField(const DisplacementField& u, const InversionOptions& options = {},
                              InversionReport* report = nullptr);

}  // namespace orosim::motion
