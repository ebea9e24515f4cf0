#include "src/motion/eidea_flow.h"

#include <Eigen/QR>
#include <sstream>

#include "src/core/error.h"

namespace orosim::motion {

namespace {

const std::vector<ProjectedSample>& checked(const std::vector<ProjectedSample>& samples, const FlowFitOptions& o) {
  if (o.steps < 1 || o.maxIterations < 1 || !(o.tolerance > 0)) {
    std::ostringstream s;
    s << "E-IDEA flow fit: steps and iterations must be >= 1 and the tolerance > 0 mm (got " << o.steps << ", "
      << o.maxIterations << ", " << o.tolerance << ")";
    throw InputError(s.str());
  }
  return samples;
}

}  // namespace

IncompressibleFlowFit::IncompressibleFlowFit(std::vector<ProjectedSample> samples, const FlowFitOptions& options)
    : options_(options), velocity_(checked(samples, options), options.spline) {
  const std::vector<ProjectedSample>& s = velocity_.samples();  // normalised directions
  const long n = long(s.size());
  Eigen::VectorXd data(n), rhs(n);
  for (long m = 0; m < n; ++m) data[m] = rhs[m] = s[std::size_t(m)].value;
  // G(rhs): the corrected right-hand side for the velocity fitted to rhs.
  auto corrected = [&]() {
    Eigen::VectorXd g(n);
    for (long m = 0; m < n; ++m) {
      const ProjectedSample& p = s[std::size_t(m)];
      Eigen::Vector3d X;
      flow(p.position, X, nullptr);
      g[m] = data[m] - p.direction.dot((p.position - X) - velocity_.displacement(p.position));
    }
    return g;
  };
  // Anderson acceleration (depth kDepth) of the fixed point rhs = G(rhs).
  constexpr int kDepth = 4;
  std::vector<Eigen::VectorXd> dR, dF;
  Eigen::VectorXd previousRhs, previousF;
  for (iterations_ = 1; iterations_ <= options_.maxIterations; ++iterations_) {
    const Eigen::VectorXd f = corrected() - rhs;
    lastChange_ = f.cwiseAbs().maxCoeff();
    if (lastChange_ < options_.tolerance) {
      velocity_.refit(rhs + f);
      return;
    }
    if (iterations_ > 1) {
      dR.push_back(rhs - previousRhs);
      dF.push_back(f - previousF);
      if (int(dR.size()) > kDepth) dR.erase(dR.begin()), dF.erase(dF.begin());
    }
    previousRhs = rhs;
    previousF = f;
    Eigen::VectorXd next = rhs + f;
    if (!dF.empty()) {
      Eigen::MatrixXd mf(n, long(dF.size())), mr(n, long(dR.size()));
      for (std::size_t k = 0; k < dF.size(); ++k) mf.col(long(k)) = dF[k], mr.col(long(k)) = dR[k];
      const Eigen::VectorXd gamma = mf.colPivHouseholderQr().solve(f);
      next -= (mr + mf) * gamma;
    }
    rhs = next;
    velocity_.refit(rhs);
  }
  std::ostringstream msg;
  msg << "E-IDEA flow fit: the defect correction did not converge in " << options_.maxIterations
      << " iterations (last change " << lastChange_ << " mm; the deformation is too large for one velocity field"
      << " or the spline too rough: raise width or smoothing)";
  throw NumericalError(msg.str());
}

void IncompressibleFlowFit::flow(const Eigen::Vector3d& x, Eigen::Vector3d& X, Eigen::Matrix3d* F) const {
  const double h = 1.0 / options_.steps;
  Eigen::Vector3d y = x;
  Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
  for (int step = 0; step < options_.steps; ++step) {
    const Eigen::Vector3d k1 = -velocity_.displacement(y);
    const Eigen::Vector3d k2 = -velocity_.displacement(y + 0.5 * h * k1);
    const Eigen::Vector3d k3 = -velocity_.displacement(y + 0.5 * h * k2);
    const Eigen::Vector3d k4 = -velocity_.displacement(y + h * k3);
    if (F) {
      const Eigen::Matrix3d g1 = -velocity_.gradient(y) * f;
      const Eigen::Matrix3d g2 = -velocity_.gradient(y + 0.5 * h * k1) * (f + 0.5 * h * g1);
      const Eigen::Matrix3d g3 = -velocity_.gradient(y + 0.5 * h * k2) * (f + 0.5 * h * g2);
      const Eigen::Matrix3d g4 = -velocity_.gradient(y + h * k3) * (f + h * g3);
      f += h / 6 * (g1 + 2 * g2 + 2 * g3 + g4);
    }
    y += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  X = y;
  if (F) *F = f;
}

Eigen::Vector3d IncompressibleFlowFit::reference(const Eigen::Vector3d& x) const {
  Eigen::Vector3d X;
  flow(x, X, nullptr);
  return X;
}

Eigen::Matrix3d IncompressibleFlowFit::referenceGradient(const Eigen::Vector3d& x) const {
  Eigen::Vector3d X;
  Eigen::Matrix3d F;
  flow(x, X, &F);
  return F;
}

}  // namespace orosim::motion
