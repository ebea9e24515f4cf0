#include "registration/asap_deformation.h"

#include <Eigen/SVD>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "src/core/error.h"

namespace orosim::registration {

using core::Vec3;
using Eigen::Matrix3d;

void bestRotationScale(const Matrix3d& S, double m, bool allowScale, Matrix3d& R, double& s) {
  const Eigen::JacobiSVD<Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d d(1, 1, 1);
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d[2] = -1;
  R = svd.matrixU() * d.asDiagonal() * svd.matrixV().transpose();
  s = 1;
  if (allowScale && m > 0) s = std::max(0.0, svd.singularValues().dot(d)) / m;
}

Similarity fitSimilarity(const std::vector<Vec3>& p, const std::vector<Vec3>& q, const std::vector<double>& weights,
                         bool allowScale) {
  if (p.size() != q.size() || p.size() < 3 || (!weights.empty() && weights.size() != p.size()))
    throw InputError("fitSimilarity: expected two lists of at least 3 points of the same size (and as many weights), got " +
                     std::to_string(p.size()) + ", " + std::to_string(q.size()) + " points and " +
                     std::to_string(weights.size()) + " weights");
  const auto w = [&](std::size_t k) { return weights.empty() ? 1.0 : weights[k]; };
  double W = 0;
  Vec3 pc = Vec3::Zero(), qc = Vec3::Zero();
  for (std::size_t k = 0; k < p.size(); ++k) W += w(k), pc += w(k) * p[k], qc += w(k) * q[k];
  if (!(W > 0)) throw InputError("fitSimilarity: the weights sum to " + std::to_string(W) + ", expected > 0");
  pc /= W, qc /= W;
  Matrix3d S = Matrix3d::Zero();
  double m = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    S += w(k) * (q[k] - qc) * (p[k] - pc).transpose();
    m += w(k) * (p[k] - pc).squaredNorm();
  }
  Similarity T;
  bestRotationScale(S, m, allowScale, T.R, T.s);
  T.t = qc - T.s * (T.R * pc);
  return T;
}

AsapDeformation::AsapDeformation(const core::TriMesh& rest, EdgeWeights weights) : rest_(rest.vertices) {
  rest.validate("ASAP rest surface");
  if (rest.faces.empty()) throw InputError("ASAP rest surface: expected a triangle surface, got no faces");
  std::map<std::pair<int, int>, double> w;  // undirected edge (i < j) -> weight
  for (const auto& f : rest.faces)
    for (int k = 0; k < 3; ++k) {
      const int a = f[k], b = f[(k + 1) % 3], c = f[(k + 2) % 3];
      double add = 1;
      if (weights == EdgeWeights::Cotangent) {
        const Vec3 u = rest_[a] - rest_[c], v = rest_[b] - rest_[c];
        const double cr = u.cross(v).norm();
        add = cr > 0 ? 0.5 * u.dot(v) / cr : 0.0;
      }
      auto& e = w[{std::min(a, b), std::max(a, b)}];
      e = weights == EdgeWeights::Uniform ? 1.0 : e + add;
    }
  double mean = 0;
  for (const auto& [e, x] : w) mean += std::abs(x);
  mean /= static_cast<double>(w.size());
  ring_.assign(rest_.size(), {});
  for (const auto& [e, x] : w) {
    const double v = std::max(x / mean, 1e-3);
    ring_[e.first].push_back({e.second, v});
    ring_[e.second].push_back({e.first, v});
  }
}

std::vector<Matrix3d> AsapDeformation::localStep(const std::vector<Vec3>& x, bool allowScale, std::vector<double>* scales) const {
  std::vector<Matrix3d> T(rest_.size());
  if (scales) scales->assign(rest_.size(), 1.0);
  for (std::size_t i = 0; i < rest_.size(); ++i) {
    Matrix3d S = Matrix3d::Zero();
    double m = 0;
    for (const Edge& e : ring_[i]) {
      const Vec3 d0 = rest_[i] - rest_[e.j];
      S += e.w * (x[i] - x[e.j]) * d0.transpose();
      m += e.w * d0.squaredNorm();
    }
    Matrix3d R;
    double s;
    bestRotationScale(S, m, allowScale, R, s);
    T[i] = s * R;
    if (scales) (*scales)[i] = s;
  }
  return T;
}

double AsapDeformation::energy(const std::vector<Vec3>& x, bool allowScale, std::vector<double>* scales) const {
  if (x.size() != rest_.size())
    throw InputError("ASAP energy: expected " + std::to_string(rest_.size()) + " positions, got " + std::to_string(x.size()));
  const std::vector<Matrix3d> T = localStep(x, allowScale, scales);
  double E = 0;
  for (std::size_t i = 0; i < rest_.size(); ++i)
    for (const Edge& e : ring_[i]) E += e.w * ((x[i] - x[e.j]) - T[i] * (rest_[i] - rest_[e.j])).squaredNorm();
  return E;
}

std::vector<Vec3> AsapDeformation::solve(const std::vector<Vec3>& x0, const std::vector<SurfaceConstraint>& constraints,
                                         const AsapSolveOptions& o) const {
  const int N = static_cast<int>(rest_.size());
  if (static_cast<int>(x0.size()) != N)
    throw InputError("ASAP solve: expected " + std::to_string(N) + " positions, got " + std::to_string(x0.size()));
  for (std::size_t c = 0; c < constraints.size(); ++c)
    for (int v : constraints[c].v)
      if (v < 0 || v >= N)
        throw InputError("ASAP solve: constraint " + std::to_string(c) + " uses vertex " + std::to_string(v) +
                         ", expected 0.." + std::to_string(N - 1));
  // The matrix does not depend on the local step: assemble and factor it once.
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd rhsCorr = Eigen::VectorXd::Zero(3 * N);
  for (int i = 0; i < N; ++i)
    for (const Edge& e : ring_[i])
      for (int d = 0; d < 3; ++d) {
        const double w = o.wAsap * e.w;
        trip.emplace_back(3 * i + d, 3 * i + d, w);
        trip.emplace_back(3 * e.j + d, 3 * e.j + d, w);
        trip.emplace_back(3 * i + d, 3 * e.j + d, -w);
        trip.emplace_back(3 * e.j + d, 3 * i + d, -w);
      }
  const double perPair = constraints.empty() ? 0.0 : o.wCorr * N / static_cast<double>(constraints.size());
  for (const SurfaceConstraint& c : constraints) {
    const Matrix3d M = perPair * c.weight * (c.normal * c.normal.transpose() + o.pointToPoint * Matrix3d::Identity());
    const Vec3 Mq = M * c.target;
    for (int k = 0; k < 3; ++k) {
      if (c.b[k] == 0) continue;
      rhsCorr.segment<3>(3 * c.v[k]) += c.b[k] * Mq;
      for (int l = 0; l < 3; ++l) {
        if (c.b[l] == 0) continue;
        for (int r = 0; r < 3; ++r)
          for (int s = 0; s < 3; ++s) trip.emplace_back(3 * c.v[k] + r, 3 * c.v[l] + s, c.b[k] * c.b[l] * M(r, s));
      }
    }
  }
  Eigen::SparseMatrix<double> A(3 * N, 3 * N);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0))
    throw NumericalError("ASAP solve: the " + std::to_string(3 * N) + " x " + std::to_string(3 * N) +
                         " system is singular (expected constraints with wCorr > 0 and point-to-point mu > 0 or "
                         "normals spanning 3D)");
  std::vector<Vec3> x = x0;
  for (int it = 0; it < std::max(1, o.localGlobalIterations); ++it) {
    const std::vector<Matrix3d> T = localStep(x, o.allowScale, nullptr);
    Eigen::VectorXd rhs = rhsCorr;
    for (int i = 0; i < N; ++i)
      for (const Edge& e : ring_[i]) {
        const Vec3 d = o.wAsap * e.w * (T[i] * (rest_[i] - rest_[e.j]));
        rhs.segment<3>(3 * i) += d;
        rhs.segment<3>(3 * e.j) -= d;
      }
    const Eigen::VectorXd X = ldlt.solve(rhs);
    for (int i = 0; i < N; ++i) x[i] = X.segment<3>(3 * i);
  }
  return x;
}

}  // namespace orosim::registration
