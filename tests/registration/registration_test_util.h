// Shared fixtures of the registration tests: the template bones, a thin-plate-spline warp
// as the known truth, and deterministic partial / outlier-contaminated data.
#pragma once
#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "registration/point_set.h"
#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/mesh.h"

namespace orosim::registration::testing {

inline core::TriMesh templateBone(const std::string& name) {
  return core::readSurface(std::string(OROSIM_SOURCE_DIR) + "/data/template/" + name + ".obj");  // mm
}

// Thin-plate spline interpolating displacements d_i at centres c_i (D = 2: U = r^2 log r,
// D = 3: U = r), with its affine part: x -> x + sum_i a_i U(|x - c_i|) + A [1 x].
class ThinPlateWarp {
 public:
  ThinPlateWarp(const PointSet& centres, const PointSet& displacements) : c_(centres) {
    const Eigen::Index K = c_.rows(), D = c_.cols();
    Eigen::MatrixXd L = Eigen::MatrixXd::Zero(K + D + 1, K + D + 1);
    for (Eigen::Index i = 0; i < K; ++i)
      for (Eigen::Index j = 0; j < K; ++j) L(i, j) = U((c_.row(i) - c_.row(j)).norm());
    for (Eigen::Index i = 0; i < K; ++i) {
      L(i, K) = L(K, i) = 1;
      for (Eigen::Index d = 0; d < D; ++d) L(i, K + 1 + d) = L(K + 1 + d, i) = c_(i, d);
    }
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(K + D + 1, D);
    rhs.topRows(K) = displacements;
    coef_ = L.fullPivLu().solve(rhs);
  }
  PointSet operator()(const PointSet& x) const {
    const Eigen::Index K = c_.rows(), D = c_.cols();
    PointSet y = x;
    for (Eigen::Index n = 0; n < x.rows(); ++n) {
      Eigen::RowVectorXd v = coef_.row(K);
      for (Eigen::Index d = 0; d < D; ++d) v += x(n, d) * coef_.row(K + 1 + d);
      for (Eigen::Index i = 0; i < K; ++i) v += U((x.row(n) - c_.row(i)).norm()) * coef_.row(i);
      y.row(n) += v;
    }
    return y;
  }

 private:
  double U(double r) const { return c_.cols() == 2 ? (r > 0 ? r * r * std::log(r) : 0.0) : r; }
  PointSet c_;
  Eigen::MatrixXd coef_;
};

// A random TPS warp: `k` centres uniform in the bounding box of p, random displacements scaled
// so that the mean displacement of p's points is `meanDisplacement`.
inline ThinPlateWarp randomWarp(const PointSet& p, int k, double meanDisplacement, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> nd;
  const Eigen::RowVectorXd lo = p.colwise().minCoeff(), hi = p.colwise().maxCoeff();
  PointSet c(k, p.cols()), d(k, p.cols());
  for (int i = 0; i < k; ++i)
    for (Eigen::Index j = 0; j < p.cols(); ++j) {
      c(i, j) = lo[j] + u(rng) * (hi[j] - lo[j]);
      d(i, j) = nd(rng);
    }
  const double unit = (ThinPlateWarp(c, d)(p) - p).rowwise().norm().mean();
  return ThinPlateWarp(c, d * (meanDisplacement / unit));
}

// Keeps each row with probability 1 - missing.
inline PointSet dropRandom(const PointSet& p, double missing, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<int> keep;
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    if (u(rng) >= missing) keep.push_back(static_cast<int>(i));
  return keep.empty() ? PointSet(0, p.cols()) : selectRows(p, keep);
}

// Appends outliers, uniform in the bounding box of `box` grown by 10 % on each side, so that
// they make up `fraction` of the returned set.
inline PointSet addOutliers(const PointSet& p, const PointSet& box, double fraction, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const Eigen::RowVectorXd lo = box.colwise().minCoeff(), hi = box.colwise().maxCoeff();
  const Eigen::RowVectorXd pad = 0.1 * (hi - lo);
  const auto n = static_cast<Eigen::Index>(std::lround(fraction / (1 - fraction) * static_cast<double>(p.rows())));
  PointSet out(p.rows() + n, p.cols());
  out.topRows(p.rows()) = p;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index d = 0; d < p.cols(); ++d) out(p.rows() + i, d) = lo[d] - pad[d] + u(rng) * (hi[d] - lo[d] + 2 * pad[d]);
  return out;
}

// The message of the InputError f throws ("" if it throws none).
template <class F>
std::string inputErrorMessage(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

inline double meanRowDistance(const PointSet& a, const PointSet& b) { return (a - b).rowwise().norm().mean(); }

}  // namespace orosim::registration::testing
