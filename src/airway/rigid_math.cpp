#include "src/airway/rigid_math.h"

#include <Eigen/LU>
#include <Eigen/SVD>

namespace orosim::airway {

Mat3 skew(const Vec3& a) {
  Mat3 m;
  m << 0, -a[2], a[1], a[2], 0, -a[0], -a[1], a[0], 0;
  return m;
}

PolarDecomposition polarDecomposition(const Mat3& F) {
  const Eigen::JacobiSVD<Mat3> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 W = svd.matrixU();
  const Mat3 V = svd.matrixV();
  Vec3 s = svd.singularValues();
  if ((W * V.transpose()).determinant() < 0) {
    // Inverted (or reflected) F: the nearest proper rotation flips the smallest stretch.
    W.col(2) = -W.col(2);
    s[2] = -s[2];
  }
  PolarDecomposition p;
  p.R = W * V.transpose();
  p.U = V * s.asDiagonal() * V.transpose();
  return p;
}

Vec3 polarRotationVariation(const PolarDecomposition& p, const Mat3& dF) {
  const Mat3 A = p.R.transpose() * dF;
  const Mat3 S = A - A.transpose();
  const Vec3 c(S(2, 1), S(0, 2), S(1, 0));
  const Mat3 H = p.U.trace() * Mat3::Identity() - p.U;
  const Eigen::FullPivLU<Mat3> lu(H);
  if (!lu.isInvertible()) return Vec3::Zero();  // degenerate stretch: rotation undefined to first order
  return lu.solve(c);
}

Quat Quat::fromRotation(const Mat3& R) {
  const Eigen::Quaterniond q(R);
  return {q.w(), Vec3(q.x(), q.y(), q.z())};
}

DualQuat DualQuat::fromIsometry(const Eigen::Isometry3d& T) {
  DualQuat d;
  d.real = Quat::fromRotation(T.linear());
  d.dual = Quat::pure(T.translation()) * d.real * 0.5;
  return d;
}

Vec3 dualQuatTransform(const DualQuat& b, const Vec3& p) {
  const Quat& r = b.real;
  const Quat P = Quat::pure(p);
  const Quat q = r * P * r.conj() + b.dual * r.conj() * 2.0;
  return q.v / r.dot(r);
}

Vec3 dualQuatTransformVariation(const DualQuat& b, const DualQuat& db, const Vec3& p) {
  const Quat &r = b.real, &d = b.dual, &dr = db.real, &dd = db.dual;
  const Quat P = Quat::pure(p);
  const double n = r.dot(r);
  const Quat dq = dr * P * r.conj() + r * P * dr.conj() + dd * r.conj() * 2.0 + d * dr.conj() * 2.0;
  const Vec3 x = dualQuatTransform(b, p);
  return (dq.v - 2.0 * r.dot(dr) * x) / n;
}

}  // namespace orosim::airway
