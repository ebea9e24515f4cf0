// Incompressible E-IDEA fit for large deformation. The linear fit of eidea.h makes the
// Eulerian displacement u = x - X(x) divergence-free, which keeps volume only to first
// order: det(dX/dx) = det(I - grad u) = 1 + O(|grad u|^2), a few per cent at tongue strains
// of 0.2-0.3. IDEA (Liu et al. 2012) reaches large incompressible deformation by composing
// small divergence-free steps; here the reference map is the unit-time flow of one
// divergence-free velocity spline v,
//   dy/dtau = -v(y), y(0) = x, X(x) = y(1),
// which preserves volume exactly (Liouville), up to the RK4 integration error. v is found by
// defect correction on the spline's right-hand side with the factorisation kept:
//   v_0 = fit(d),  v_{k+1} = fit(d - e . (w(v_k) - v_k)) at the samples,
// w(v) = x - X_v(x) the displacement the flow produces, Anderson-accelerated (depth 4),
// until the right-hand side changes by less than `tolerance`. It converges while the flow's
// nonlinear part is a contraction (|grad v| well below 1). Each iteration flows every sample
// (4 x steps spline evaluations of N terms): O(N^2 steps).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "src/motion/eidea.h"

namespace orosim::motion {

struct FlowFitOptions {
  VectorSplineOptions spline;  // the velocity's spline (divergence-free for incompressibility)
  int steps = 4;               // RK4 steps over the unit time
  int maxIterations = 30;
  double tolerance = 1e-4;     // mm, largest change of a sample's right-hand side
};

class IncompressibleFlowFit {
 public:
  // InputError for bad samples or options (as VectorSpline, steps and iterations >= 1,
  // tolerance > 0); NumericalError when the defect correction does not converge, naming the
  // iterations and the last change.
  IncompressibleFlowFit(std::vector<ProjectedSample> samples, const FlowFitOptions& options = {});

  Eigen::Vector3d reference(const Eigen::Vector3d& x) const;  // X(x), mm
  Eigen::Vector3d displacement(const Eigen::Vector3d& x) const { return x - reference(x); }
  // dX/dx by the variational equation dF/dtau = -grad v(y) F (det 1 up to the RK4 error).
  Eigen::Matrix3d referenceGradient(const Eigen::Vector3d& x) const;

  const VectorSpline& velocity() const { return velocity_; }
  int iterations() const { return iterations_; }
  double lastChange() const { return lastChange_; }  // mm

 private:
  void flow(const Eigen::Vector3d& x, Eigen::Vector3d& X, Eigen::Matrix3d* F) const;

  FlowFitOptions options_;
  VectorSpline velocity_;
  int iterations_ = 0;
  double lastChange_ = 0.0;
};

}  // namespace orosim::motion
