// E-IDEA-style 3D displacement from 2D tagged-slice motion (Liu et al. 2012, IDEA; Xing et
// al. 2013, E-IDEA with cine surface motion).
//
// Each measurement is one component of the 3D displacement at a point: HARP on a slice
// with tags along e gives e . u(x) at the pixel's position x (two in-plane components per
// pixel from the two tag directions); a surface displacement sample (e.g. from demons on
// cine MRI) gives all three. The field is the smoothing vector spline
//   u(x) = sum_n Phi(x - x_n) e_n c_n,   (A + lambda W^-1) c = d,   A_mn = e_m^T Phi(x_m - x_n) e_n
// (Hermite-Birkhoff interpolation of the functionals e_n . u(x_n); W the sample weights).
// With the divergence-free matrix kernel Phi = (grad grad^T - Laplacian I) psi of the
// Gaussian psi = exp(-r^2 / 2 sigma^2) (Narcowich & Ward 1994; Lowitzsch 2005), normalised
// to Phi(0) = I,
//   Phi(x) = [x x^T / sigma^2 + (2 - r^2 / sigma^2) I] psi(r) / 2,
// every column is divergence-free, so the fitted field is exactly (to round-off) divergence-
// free everywhere: the incompressibility of tongue tissue, linearised (div u = 0 instead of
// det(I - grad u) = 1; the error is second order in the displacement gradient). The
// Separable kernel psi(r) I is the plain component-wise fit, kept for comparison.
//
// The displacement is Eulerian: u(x) = x - X(x) at current positions x (mm) of one time
// frame, as the HARP dense reference gives it. For large deformation, where div u = 0 no
// longer keeps volume, see eidea_flow.h.
#pragma once
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "src/core/nifti.h"
#include "src/motion/harp.h"

namespace orosim::motion {

// One measured component: value = direction . u(position).
struct ProjectedSample {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();   // mm
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // unit
  double value = 0.0;                                    // mm
  double weight = 1.0;                                   // relative confidence (> 0)
};

// The in-plane displacement `displacement` (mm) measured at `position` on a slice whose
// in-plane axes are u and v: two samples.
void addInPlaneSamples(std::vector<ProjectedSample>& samples, const Eigen::Vector3d& position,
                       const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& displacement,
                       double weight = 1.0);
// A full 3D displacement (a surface sample): three samples along x, y, z.
void addVectorSamples(std::vector<ProjectedSample>& samples, const Eigen::Vector3d& position,
                      const Eigen::Vector3d& displacement, double weight = 1.0);
// Every `stride`-th tracked pixel (in both directions) of a HARP dense reference.
void addDenseReferenceSamples(std::vector<ProjectedSample>& samples, const DenseReference& dense, int stride = 1,
                              double weight = 1.0);

enum class SplineKernel { DivergenceFree, Separable };

struct VectorSplineOptions {
  SplineKernel kernel = SplineKernel::DivergenceFree;
  double width = 16.0;      // mm, sigma of the Gaussian psi (the divergence-free kernel peaks at |k| = sqrt2 / sigma)
  double smoothing = 1e-2;  // lambda, relative to Phi(0) = I: 0 interpolates
};

class VectorSpline {
 public:
  // Throws InputError for no samples, non-finite values, non-positive weights or width,
  // negative smoothing; NumericalError when the system is not positive definite (coincident
  // samples with smoothing 0: raise the smoothing).
  VectorSpline(std::vector<ProjectedSample> samples, const VectorSplineOptions& options = {});

  Eigen::Vector3d displacement(const Eigen::Vector3d& x) const;  // mm
  Eigen::Matrix3d gradient(const Eigen::Vector3d& x) const;      // du_i / dx_j
  double divergence(const Eigen::Vector3d& x) const { return gradient(x).trace(); }
  // Residual direction . u(position) - value of each sample (mm).
  std::vector<double> residuals() const;
  const std::vector<ProjectedSample>& samples() const { return samples_; }
  // New values for the same positions, directions and weights (the factorisation is kept).
  void refit(const Eigen::VectorXd& values);

  // The field on a voxel grid (3 components, mm), `grid` giving dims and affine.
  core::Image sample(const core::Image& grid) const;

 private:
  Eigen::Matrix3d kernel(const Eigen::Vector3d& r) const;
  std::vector<ProjectedSample> samples_;
  VectorSplineOptions options_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd coefficients_;
};

}  // namespace orosim::motion
