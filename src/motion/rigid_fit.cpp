#include "src/motion/rigid_fit.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "src/core/error.h"

namespace orosim::motion {

RigidFit fitRigid(const std::vector<Vec3>& from, const std::vector<Vec3>& to, const std::string& what,
                  const std::vector<double>& weights) {
  const std::size_t n = from.size();
  if (to.size() != n || (!weights.empty() && weights.size() != n))
    throw InputError(what + ": rigid fit of " + std::to_string(n) + " points to " + std::to_string(to.size()) +
                     (weights.empty() ? "" : " with " + std::to_string(weights.size()) + " weights") +
                     "; expected one target (and weight) per point");
  if (n < 3) throw InputError(what + ": a rigid fit needs at least 3 points, got " + std::to_string(n));
  double W = 0;
  Vec3 pc = Vec3::Zero(), qc = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (!from[i].allFinite() || !to[i].allFinite() || !(w >= 0) || !std::isfinite(w))
      throw InputError(what + ": point " + std::to_string(i) + " has a non-finite coordinate or a negative weight");
    W += w;
    pc += w * from[i];
    qc += w * to[i];
  }
  if (!(W > 0)) throw InputError(what + ": the weights sum to zero");
  pc /= W;
  qc /= W;
  Mat3 H = Mat3::Zero(), S = Mat3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const Vec3 p = from[i] - pc;
    H += w * p * (to[i] - qc).transpose();
    S += w * p * p.transpose();
  }
  const Vec3 spread = Eigen::JacobiSVD<Mat3>(S).singularValues();
  if (!(spread[1] > 1e-9 * spread[0]))
    throw InputError(what + ": the " + std::to_string(n) +
                     " points lie on one line (or coincide); a rigid fit needs points spread in two directions");
  const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3 U = svd.matrixU(), V = svd.matrixV();
  Mat3 D = Mat3::Identity();
  D(2, 2) = (V * U.transpose()).determinant() < 0 ? -1 : 1;
  RigidFit fit;
  fit.transform.R = V * D * U.transpose();
  fit.transform.t = qc - fit.transform.R * pc;
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const double r = (fit.transform(from[i]) - to[i]).norm();
    ss += w * r * r;
    fit.maxResidual = std::max(fit.maxResidual, r);
  }
  fit.rmsResidual = std::sqrt(ss / W);
  return fit;
}

double rotationAngle(const Mat3& R) {
  return std::atan2(0.5 * Vec3(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1)).norm(),
                    0.5 * (R.trace() - 1));
}

}  // namespace orosim::motion
