#include "registration/icp_asap.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "registration/point_set.h"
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

// The screening of one start T (updated in place): symmetric similarity ICP of point samples,
// pm (moving) to the target surface and pt (target) to the moving surface, mapped back through
// T^-1 so both trees are built once; a pair farther than 3 x its direction's median is left out
// of the fit. Returns the mean distance of all pairs at the returned T.
double screenStart(const std::vector<Vec3>& pm, const core::TriangleTree& movingTree, const std::vector<Vec3>& pt,
                   const core::TriangleTree& targetTree, Similarity& T, const SimilarityIcpOptions& o) {
  double mean = 0, last = std::numeric_limits<double>::infinity();
  const std::size_t nf = pm.size();
  for (int it = 0;; ++it) {
    std::vector<Vec3> p, q;
    std::vector<double> d;
    for (const Vec3& x : pm) {
      Vec3 y;
      d.push_back(targetTree.distance(T(x), &y));
      p.push_back(x), q.push_back(y);
    }
    const Eigen::Matrix3d Rt = T.R.transpose();
    for (const Vec3& y : pt) {
      Vec3 x;
      movingTree.distance(Rt * (y - T.t) / T.s, &x);
      d.push_back((T(x) - y).norm());
      p.push_back(x), q.push_back(y);
    }
    mean = std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
    if (it >= o.searchIterations || std::abs(last - mean) <= 1e-4 * mean) break;
    last = mean;
    const auto median = [&](std::size_t b, std::size_t e) {
      std::vector<double> x(d.begin() + b, d.begin() + e);
      std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
      return x[x.size() / 2];
    };
    const double mf = median(0, nf), mb = median(nf, d.size());
    std::vector<Vec3> ps, qs;
    for (std::size_t k = 0; k < d.size(); ++k)
      if (d[k] <= 3 * (k < nf ? mf : mb) + 1e-12) ps.push_back(p[k]), qs.push_back(q[k]);
    T = fitSimilarity(ps, qs, {}, o.allowScale);
  }
  return mean;
}

std::vector<Vec3> farthestSamples(const core::TriMesh& m, int count) {
  std::vector<Vec3> out;
  for (int i : farthestPointSample(toPointSet(m.vertices), count)) out.push_back(m.vertices[i]);
  return out;
}

}  // namespace

std::vector<Eigen::Matrix3d> axisRotations() {
  std::vector<Eigen::Matrix3d> out;
  const int perms[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
  for (const auto& pm : perms)
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
      for (int c = 0; c < 3; ++c) R(pm[c], c) = (signs >> c) & 1 ? -1.0 : 1.0;
      if (R.determinant() > 0) out.push_back(R);
    }
  return out;
}

Eigen::Matrix3d nearestAxisRotation(const Eigen::Matrix3d& R) {
  Eigen::Matrix3d best = Eigen::Matrix3d::Identity();
  double bestTrace = -std::numeric_limits<double>::infinity();
  for (const Eigen::Matrix3d& Q : axisRotations())
    if ((Q.transpose() * R).trace() > bestTrace) bestTrace = (Q.transpose() * R).trace(), best = Q;
  return best;
}

SimilarityIcpResult alignSimilarity(const core::TriMesh& moving, const core::TriMesh& target, const SimilarityIcpOptions& o) {
  requireOutward(moving, "similarity ICP moving surface");
  const TargetSurface tgt(target);
  if (!o.principalAxes && !o.axisRotations) return similarityIcp(moving, tgt, Similarity{}, o);
  if (o.axisRotations && (o.searchPoints < 3 || o.searchIterations < 0))
    throw InputError("similarity ICP options: the orientation search needs searchPoints >= 3 and searchIterations >= 0 (got " +
                     std::to_string(o.searchPoints) + ", " + std::to_string(o.searchIterations) + ")");
  Vec3 cm, ct;
  Eigen::Matrix3d Am, At;
  double rm, rt;
  principalFrame(moving, cm, Am, rm);
  principalFrame(target, ct, At, rt);
  const double s0 = o.allowScale ? rt / rm : 1.0;
  const auto about = [&](const Eigen::Matrix3d& R) {  // R about the centroids, the RMS radii's scale
    Similarity T0;
    T0.R = R;
    T0.s = s0;
    T0.t = ct - T0.s * (T0.R * cm);
    return T0;
  };
  std::vector<Similarity> starts;
  if (o.principalAxes) {
    // The proper flips of the principal axes: diag(1,1,1), (1,-1,-1), (-1,1,-1), (-1,-1,1).
    const double flips[4][3] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
    for (const auto& f : flips) starts.push_back(about(At * Eigen::Vector3d(f[0], f[1], f[2]).asDiagonal() * Am.transpose()));
  } else {
    starts.push_back(Similarity{});
  }
  SimilarityIcpResult best;
  best.meanDistance = std::numeric_limits<double>::infinity();
  if (!o.axisRotations) {  // every start refined
    for (const Similarity& T0 : starts) {
      SimilarityIcpResult r = similarityIcp(moving, tgt, T0, o);
      r.start = T0;
      if (r.meanDistance < best.meanDistance) best = r;
    }
    best.candidates = static_cast<int>(starts.size());
    return best;
  }
  for (const Eigen::Matrix3d& R : axisRotations()) starts.push_back(about(R));
  const std::vector<Vec3> pm = farthestSamples(moving, o.searchPoints), pt = farthestSamples(target, o.searchPoints);
  const core::TriangleTree movingTree(moving);
  double bestScore = std::numeric_limits<double>::infinity();
  Similarity chosen, screened;
  for (const Similarity& T0 : starts) {
    Similarity T = T0;
    const double score = screenStart(pm, movingTree, pt, tgt.tree(), T, o);
    if (score < bestScore) bestScore = score, chosen = T0, screened = T;
  }
  if (!o.principalAxes && nearestAxisRotation(screened.R).isIdentity()) {
    // The winner keeps the moving surface's axes: refined from the identity itself, so a
    // surface already in the target's axes is aligned exactly as without the search.
    chosen = screened = Similarity{};
  }
  best = similarityIcp(moving, tgt, screened, o);  // refined from where the screening left it
  best.start = chosen;
  best.candidates = static_cast<int>(starts.size());
  best.searchScore = bestScore;
  return best;
}

}  // namespace orosim::registration
