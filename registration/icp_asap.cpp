#include "registration/icp_asap.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "registration/surface_distance.h"
#include "src/core/error.h"
#include "src/core/surface_ops.h"

namespace orosim::registration {

using core::Vec3;

core::TriMesh transformed(const core::TriMesh& m, const Similarity& T) {
  core::TriMesh out = m;
  for (Vec3& v : out.vertices) v = T(v);
  return out;
}

IcpAsapResult registerIcpAsap(const core::TriMesh& templ, const core::TriMesh& target, const IcpAsapOptions& o) {
  if (o.asapSchedule.empty()) throw InputError("ICP+ASAP options: asapSchedule is empty, expected at least one weight > 0");
  for (double w : o.asapSchedule)
    if (!(w > 0)) throw InputError("ICP+ASAP options: asapSchedule has " + std::to_string(w) + ", expected weights > 0");
  if (!(o.wCorr > 0)) throw InputError("ICP+ASAP options: wCorr = " + std::to_string(o.wCorr) + ", expected > 0");
  requireOutward(templ, "ICP+ASAP template surface");
  const AsapDeformation asap(templ, o.edgeWeights);
  const TargetSurface tgt(target);
  const double moveTol = o.tolerance * core::boundingBox(target.vertices).diagonal().norm();

  IcpAsapResult r;
  r.surface = templ;
  for (std::size_t level = 0; level < o.asapSchedule.size(); ++level) {
    AsapSolveOptions so;
    so.wCorr = o.wCorr;
    so.wAsap = o.asapSchedule[level];
    so.pointToPoint = o.pointToPoint;
    so.localGlobalIterations = o.localGlobalIterations;
    so.allowScale = o.allowScale;
    for (int it = 0; it < o.iterationsPerLevel; ++it) {
      IcpIteration rec;
      rec.level = static_cast<int>(level);
      rec.wAsap = so.wAsap;
      const std::vector<SurfaceConstraint> pairs = findCorrespondences(r.surface, tgt, o.correspondence, &rec.pairs);
      if (pairs.empty())
        throw NumericalError("ICP+ASAP: every correspondence was rejected at level " + std::to_string(level) +
                             " (expected the template near the target and both oriented outward)");
      std::vector<Vec3> x = asap.solve(r.surface.vertices, pairs, so);
      for (std::size_t i = 0; i < x.size(); ++i) rec.maxMove = std::max(rec.maxMove, (x[i] - r.surface.vertices[i]).norm());
      r.surface.vertices = std::move(x);
      r.history.push_back(rec);
      if (rec.maxMove <= moveTol) break;
    }
    r.levelVertices.push_back(r.surface.vertices);
  }
  asap.energy(r.surface.vertices, o.allowScale, &r.scales);
  return r;
}

namespace {

// Symmetric point-to-point similarity ICP from T0; the pairs' template points are mapped back
// to the moving surface's own coordinates so each fit is moving -> target.
SimilarityIcpResult similarityIcp(const core::TriMesh& moving, const TargetSurface& target, Similarity T,
                                  const SimilarityIcpOptions& o) {
  SimilarityIcpResult r;
  double last = std::numeric_limits<double>::infinity();
  const double exact = 1e-12 * core::boundingBox(target.mesh().vertices).diagonal().norm();
  for (int it = 0; it < o.maxIterations; ++it) {
    const core::TriMesh cur = transformed(moving, T);
    CorrespondenceStats st;
    const std::vector<SurfaceConstraint> pairs = findCorrespondences(cur, target, o.correspondence, &st);
    if (pairs.size() < 3) throw NumericalError("similarity ICP: fewer than 3 correspondences survived rejection");
    std::vector<Vec3> p, q;
    p.reserve(pairs.size());
    q.reserve(pairs.size());
    for (const SurfaceConstraint& c : pairs) {
      p.push_back(c.b[0] * moving.vertices[c.v[0]] + c.b[1] * moving.vertices[c.v[1]] + c.b[2] * moving.vertices[c.v[2]]);
      q.push_back(c.target);
    }
    T = fitSimilarity(p, q, {}, o.allowScale);
    r.iterations = it + 1;
    const double mean = 0.5 * (st.meanForward + st.meanBackward);
    if (std::abs(last - mean) <= o.tolerance * mean || mean <= exact) break;
    last = mean;
  }
  r.transform = T;
  r.meanDistance = surfaceDistance(transformed(moving, T), target.mesh()).symmetricMean;
  return r;
}

// Centroid and principal axes (columns, by decreasing variance) of a surface's vertices.
void principalFrame(const core::TriMesh& m, Vec3& c, Eigen::Matrix3d& axes, double& rms) {
  c = Vec3::Zero();
  for (const Vec3& v : m.vertices) c += v;
  c /= static_cast<double>(m.vertices.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const Vec3& v : m.vertices) C += (v - c) * (v - c).transpose();
  C /= static_cast<double>(m.vertices.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  axes = es.eigenvectors().rowwise().reverse();
  if (axes.determinant() < 0) axes.col(2) *= -1;
  rms = std::sqrt(C.trace());
}

}  // namespace

SimilarityIcpResult alignSimilarity(const core::TriMesh& moving, const core::TriMesh& target, const SimilarityIcpOptions& o) {
  requireOutward(moving, "similarity ICP moving surface");
  const TargetSurface tgt(target);
  if (!o.principalAxes) return similarityIcp(moving, tgt, Similarity{}, o);
  Vec3 cm, ct;
  Eigen::Matrix3d Am, At;
  double rm, rt;
  principalFrame(moving, cm, Am, rm);
  principalFrame(target, ct, At, rt);
  SimilarityIcpResult best;
  best.meanDistance = std::numeric_limits<double>::infinity();
  // The proper flips of the principal axes: diag(1,1,1), (1,-1,-1), (-1,1,-1), (-1,-1,1).
  const double flips[4][3] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  for (const auto& f : flips) {
    Similarity T0;
    T0.R = At * Eigen::Vector3d(f[0], f[1], f[2]).asDiagonal() * Am.transpose();
    T0.s = o.allowScale ? rt / rm : 1.0;
    T0.t = ct - T0.s * (T0.R * cm);
    const SimilarityIcpResult r = similarityIcp(moving, tgt, T0, o);
    if (r.meanDistance < best.meanDistance) best = r;
  }
  return best;
}

}  // namespace orosim::registration
