// Small rigid-body algebra for skinning: the polar decomposition of a deformation gradient
// (with the derivative of its rotation), and unit dual quaternions for blending rigid frames.
// Local to src/airway (a polar decomposition would otherwise belong in fem/, which is owned
// elsewhere); plain Eigen, no Simbody.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace orosim::airway {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// [a]x, the matrix of the cross product a x (.).
Mat3 skew(const Vec3& a);

// F = R U with R a proper rotation and U symmetric (positive definite unless F is inverted,
// in which case the smallest principal stretch of U is negative). By SVD, accurate to
// rounding: a rotation F gives R = F to 1e-15.
struct PolarDecomposition {
  Mat3 R, U;
};
PolarDecomposition polarDecomposition(const Mat3& F);

// The first-order change of R for a change dF of F: dR = R [w]x with
// (tr(U) I - U) w = axial(R^T dF - dF^T R). Returns w (the rotation vector in R's body frame).
Vec3 polarRotationVariation(const PolarDecomposition& p, const Mat3& dF);

// Quaternions as (w, x, y, z) with the Hamilton product; not necessarily unit.
struct Quat {
  double w = 1;
  Vec3 v = Vec3::Zero();
  Quat() = default;
  Quat(double w_, const Vec3& v_) : w(w_), v(v_) {}
  static Quat pure(const Vec3& a) { return {0, a}; }
  static Quat fromRotation(const Mat3& R);
  Quat conj() const { return {w, -v}; }
  double dot(const Quat& o) const { return w * o.w + v.dot(o.v); }
  Quat operator*(const Quat& o) const { return {w * o.w - v.dot(o.v), w * o.v + o.w * v + v.cross(o.v)}; }
  Quat operator+(const Quat& o) const { return {w + o.w, v + o.v}; }
  Quat operator*(double s) const { return {w * s, v * s}; }
};

// A dual quaternion real + eps dual. A rigid transform x -> R x + t is (r, 1/2 t r), r the
// unit quaternion of R.
struct DualQuat {
  Quat real{0, Vec3::Zero()}, dual{0, Vec3::Zero()};
  static DualQuat fromIsometry(const Eigen::Isometry3d& T);
  DualQuat operator+(const DualQuat& o) const { return {real + o.real, dual + o.dual}; }
  DualQuat operator*(double s) const { return {real * s, dual * s}; }
};

// The image of p under the (normalised) blended dual quaternion b: for b = s (r, d),
// vec(r p r* + 2 d r*) (Kavan's dual-quaternion skinning). Scale-invariant in b.
Vec3 dualQuatTransform(const DualQuat& b, const Vec3& p);
// Its derivative along a change db of b (first order).
Vec3 dualQuatTransformVariation(const DualQuat& b, const DualQuat& db, const Vec3& p);

}  // namespace orosim::airway
