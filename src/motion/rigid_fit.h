// Least-squares rigid fit (Kabsch / Umeyama without scale): the rotation R and translation t
// minimising sum_i w_i |R p_i + t - q_i|^2, by the SVD of the weighted cross-covariance with
// the reflection fixed (det R = +1). Used for the jaw's motion from lower-lip and chin
// points (first seed, Sec. 3: about 20 points).
#pragma once
#include <string>
#include <vector>

#include "src/motion/displacement_field.h"

namespace orosim::motion {

struct RigidTransform {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();
  Vec3 operator()(const Vec3& p) const { return R * p + t; }
  RigidTransform inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
};

struct RigidFit {
  RigidTransform transform;
  double rmsResidual = 0;  // sqrt(sum w |R p + t - q|^2 / sum w), units of the points
  double maxResidual = 0;
};

// InputError naming `what` for fewer than 3 pairs, mismatched sizes, non-finite
// coordinates, negative weights, or points (nearly) on one line (rotation not determined:
// second singular value of the centred points below 1e-9 of the first).
RigidFit fitRigid(const std::vector<Vec3>& from, const std::vector<Vec3>& to, const std::string& what,
                  const std::vector<double>& weights = {});

// Rotation angle (rad) of R.
double rotationAngle(const Mat3& R);

}  // namespace orosim::motion
