#include "src/motion/eidea.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <sstream>

#include "src/core/error.h"

namespace orosim::motion {

void addInPlaneSamples(std::vector<ProjectedSample>& samples, const Eigen::Vector3d& position,
                       const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& displacement,
                       double weight) {
  for (const Eigen::Vector3d& axis : {u, v}) {
    const Eigen::Vector3d e = axis.normalized();
    samples.push_back(ProjectedSample{position, e, e.dot(displacement), weight});
  }
}

void addVectorSamples(std::vector<ProjectedSample>& samples, const Eigen::Vector3d& position,
                      const Eigen::Vector3d& displacement, double weight) {
  for (int c = 0; c < 3; ++c)
    samples.push_back(ProjectedSample{position, Eigen::Vector3d::Unit(c), displacement[c], weight});
}

void addDenseReferenceSamples(std::vector<ProjectedSample>& samples, const DenseReference& dense, int stride,
                              double weight) {
  if (stride < 1) throw InputError("E-IDEA samples: stride must be >= 1 (got " + std::to_string(stride) + ")");
  const core::Image& d = dense.displacement;
  if (d.ncomp != 3 || dense.tracked.dims != d.dims)
    throw InputError("E-IDEA samples: a HARP dense reference needs a 3-component displacement and a tracked mask");
  const Eigen::Vector3d u = d.affine.block<3, 1>(0, 0), v = d.affine.block<3, 1>(0, 1);
  for (int j = 0; j < d.dims[1]; j += stride) {
    for (int i = 0; i < d.dims[0]; i += stride) {
      if (dense.tracked.at(i, j, 0) == 0) continue;
      const Eigen::Vector3d value(d.at(i, j, 0, 0), d.at(i, j, 0, 1), d.at(i, j, 0, 2));
      addInPlaneSamples(samples, d.worldOf(i, j, 0), u, v, value, weight);
    }
  }
}

VectorSpline::VectorSpline(std::vector<ProjectedSample> samples, const VectorSplineOptions& options)
    : samples_(std::move(samples)), options_(options) {
  if (samples_.empty()) throw InputError("E-IDEA vector spline: no samples (expected projected displacements)");
  if (!(options_.width > 0) || !(options_.smoothing >= 0)) {
    std::ostringstream s;
    s << "E-IDEA vector spline: width must be > 0 mm and smoothing >= 0 (got " << options_.width << ", "
      << options_.smoothing << ")";
    throw InputError(s.str());
  }
  const long n = long(samples_.size());
  for (long m = 0; m < n; ++m) {
    ProjectedSample& s = samples_[std::size_t(m)];
    if (!s.position.allFinite() || !s.direction.allFinite() || !std::isfinite(s.value) || !(s.direction.norm() > 0) ||
        !(s.weight > 0 && std::isfinite(s.weight)))
      throw InputError("E-IDEA vector spline: sample " + std::to_string(m) +
                       " needs a finite position, value, non-zero direction and weight > 0");
    s.direction.normalize();
  }
  Eigen::MatrixXd a(n, n);
  Eigen::VectorXd d(n);
  for (long m = 0; m < n; ++m) {
    const ProjectedSample& sm = samples_[std::size_t(m)];
    d[m] = sm.value;
    for (long k = 0; k <= m; ++k) {
      const ProjectedSample& sk = samples_[std::size_t(k)];
      a(m, k) = a(k, m) = sm.direction.dot(kernel(sm.position - sk.position) * sk.direction);
    }
    a(m, m) += options_.smoothing / sm.weight;
  }
  llt_.compute(a);
  if (llt_.info() != Eigen::Success)
    throw NumericalError("E-IDEA vector spline: the system of " + std::to_string(n) +
                         " samples is not positive definite (coincident samples? raise the smoothing)");
  coefficients_ = llt_.solve(d);
}

void VectorSpline::refit(const Eigen::VectorXd& values) {
  if (values.size() != long(samples_.size()) || !values.allFinite())
    throw InputError("E-IDEA vector spline: refit needs " + std::to_string(samples_.size()) +
                     " finite values (got " + std::to_string(values.size()) + ")");
  for (std::size_t n = 0; n < samples_.size(); ++n) samples_[n].value = values[long(n)];
  coefficients_ = llt_.solve(values);
}

Eigen::Matrix3d VectorSpline::kernel(const Eigen::Vector3d& x) const {
  const double a = 1.0 / (options_.width * options_.width);
  const double r2 = x.squaredNorm();
  const double g = std::exp(-0.5 * a * r2);
  if (options_.kernel == SplineKernel::Separable) return g * Eigen::Matrix3d::Identity();
  return (a * x * x.transpose() + (2.0 - a * r2) * Eigen::Matrix3d::Identity()) * (0.5 * g);
}

Eigen::Vector3d VectorSpline::displacement(const Eigen::Vector3d& x) const {
  // Phi(y) e without forming Phi: (a y (y.e) + (2 - a r^2) e) g / 2, or g e (separable).
  const double a = 1.0 / (options_.width * options_.width);
  const bool separable = options_.kernel == SplineKernel::Separable;
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  for (std::size_t n = 0; n < samples_.size(); ++n) {
    const Eigen::Vector3d y = x - samples_[n].position;
    const Eigen::Vector3d& e = samples_[n].direction;
    const double r2 = y.squaredNorm(), cg = coefficients_[long(n)] * std::exp(-0.5 * a * r2);
    if (separable)
      u += cg * e;
    else
      u += (0.5 * cg) * (a * y.dot(e) * y + (2.0 - a * r2) * e);
  }
  return u;
}

Eigen::Matrix3d VectorSpline::gradient(const Eigen::Vector3d& x) const {
  // d/dx_j of Phi_ik(y) e_k, y = x - x_n (see the header for Phi).
  const double a = 1.0 / (options_.width * options_.width);
  Eigen::Matrix3d grad = Eigen::Matrix3d::Zero();
  for (std::size_t n = 0; n < samples_.size(); ++n) {
    const Eigen::Vector3d y = x - samples_[n].position;
    const Eigen::Vector3d& e = samples_[n].direction;
    const double r2 = y.squaredNorm(), g = std::exp(-0.5 * a * r2), c = coefficients_[long(n)];
    if (options_.kernel == SplineKernel::Separable) {
      grad -= (c * a * g) * e * y.transpose();
      continue;
    }
    const double ye = y.dot(e);
    // Phi e = (a y (y.e) + (2 - a r^2) e) g / 2, differentiated term by term.
    const Eigen::Vector3d phiE = (a * ye * y + (2.0 - a * r2) * e) * (0.5 * g);
    const Eigen::Matrix3d dPhiE = (a * (ye * Eigen::Matrix3d::Identity() + y * e.transpose()) -
                                   2.0 * a * e * y.transpose()) * (0.5 * g) - a * phiE * y.transpose();
    grad += c * dPhiE;
  }
  return grad;
}

std::vector<double> VectorSpline::residuals() const {
  std::vector<double> r;
  r.reserve(samples_.size());
  for (const ProjectedSample& s : samples_) r.push_back(s.direction.dot(displacement(s.position)) - s.value);
  return r;
}

core::Image VectorSpline::sample(const core::Image& grid) const {
  core::Image out;
  out.dims = grid.dims;
  out.affine = grid.affine;
  out.spacing = grid.spacing;
  out.ncomp = 3;
  out.intentCode = 1007;  // NIfTI VECTOR
  out.description = "E-IDEA displacement (mm)";
  out.data.resize(out.numVoxels() * 3);
  for (int k = 0; k < out.dims[2]; ++k)
    for (int j = 0; j < out.dims[1]; ++j)
      for (int i = 0; i < out.dims[0]; ++i) {
        const Eigen::Vector3d u = displacement(out.worldOf(i, j, k));
        for (int c = 0; c < 3; ++c) out.at(i, j, k, c) = float(u[c]);
      }
  return out;
}

}  // namespace orosim::motion
