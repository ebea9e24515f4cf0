// Analytic displacement fields and grids shared by the motion tests.
#pragma once
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <functional>

#include "src/motion/displacement_field.h"

namespace orosim::motion::testing {

// A cube grid of n^3 voxels, spacing h (mm), centred on `centre`, optionally rotated.
inline Eigen::Matrix4d cubeAffine(int n, double h, const Vec3& centre = Vec3::Zero(),
                                  const Mat3& rotation = Mat3::Identity(), const Vec3& stretch = Vec3::Ones()) {
  Eigen::Matrix4d A = Eigen::Matrix4d::Identity();
  const Mat3 L = rotation * (h * stretch).asDiagonal();
  A.topLeftCorner<3, 3>() = L;
  A.topRightCorner<3, 1>() = centre - L * Vec3::Constant((n - 1) / 2.0);
  return A;
}

// A smooth field: translation + sinusoidal modes, amplitude scaled by `scale`, with its
// analytic gradient.
struct SmoothField {
  double scale = 1;
  Vec3 translation = Vec3(2.0, -1.5, 1.0);
  double k = 2 * M_PI / 24.0;  // wavelength 24 mm
  Vec3 operator()(const Vec3& x) const {
    return translation + scale * Vec3(std::sin(k * x.x() + 0.3) + 0.5 * std::sin(k * x.y() - 0.7),
                                      std::sin(k * x.y() + 1.1) + 0.4 * std::cos(k * x.z() + 0.2),
                                      std::sin(k * x.z() - 0.4) + 0.3 * std::sin(k * x.x() + 0.9));
  }
  Mat3 gradient(const Vec3& x) const {
    Mat3 G = Mat3::Zero();
    G(0, 0) = k * std::cos(k * x.x() + 0.3);
    G(0, 1) = 0.5 * k * std::cos(k * x.y() - 0.7);
    G(1, 1) = k * std::cos(k * x.y() + 1.1);
    G(1, 2) = -0.4 * k * std::sin(k * x.z() + 0.2);
    G(2, 2) = k * std::cos(k * x.z() - 0.4);
    G(2, 0) = 0.3 * k * std::cos(k * x.x() + 0.9);
    return scale * G;
  }
  // max over the box [-R, R]^3 of ||grad||_2 for scale = 1, by sampling at step 1 mm.
  double unitMaxGradientNorm(double R) const {
    SmoothField f = *this;
    f.scale = 1;
    double m = 0;
    for (double x = -R; x <= R; x += 1)
      for (double y = -R; y <= R; y += 1)
        for (double z = -R; z <= R; z += 1)
          m = std::max(m, Eigen::JacobiSVD<Mat3>(f.gradient({x, y, z})).singularValues()[0]);
    return m;
  }
};

// Exact inverse of an analytic field at x: Newton on v + u(x + v) = 0 in double precision.
template <class F>
Vec3 analyticInverse(const F& u, const Vec3& x) {
  Vec3 v = -u(x);
  for (int it = 0; it < 100; ++it) {
    const Vec3 r = v + u(x + v);
    if (r.norm() < 1e-13) break;
    v -= (Mat3::Identity() + u.gradient(x + v)).inverse() * r;
  }
  return v;
}

inline DisplacementField sampleField(int n, double h, const std::function<Vec3(const Vec3&)>& u,
                                     const Mat3& rotation = Mat3::Identity()) {
  return DisplacementField::fromFunction({n, n, n}, cubeAffine(n, h, Vec3::Zero(), rotation), "test field", u);
}

}  // namespace orosim::motion::testing
