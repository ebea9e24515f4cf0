#include "src/airway/fe_attachment.h"

#include <Eigen/LU>
#include <algorithm>
#include <functional>
#include <limits>
#include <queue>

#include "src/core/element_shape.h"
#include "src/core/error.h"

namespace orosim::airway {

namespace {

// Euclidean projection of x (n <= 3 entries) onto {x >= 0, sum x <= 1}.
void projectCornerSimplex(double* x, int n) {
  double sum = 0;
  for (int i = 0; i < n; ++i) sum += std::max(x[i], 0.0);
  if (sum <= 1) {
    for (int i = 0; i < n; ++i) x[i] = std::max(x[i], 0.0);
    return;
  }
  // The sum constraint is active: projection onto the standard simplex (sort and threshold).
  double u[3];
  std::copy(x, x + n, u);
  std::sort(u, u + n, std::greater<double>());
  double acc = 0, theta = 0;
  for (int j = 0; j < n; ++j) {
    acc += u[j];
    const double t = (acc - 1) / (j + 1);
    if (u[j] - t > 0) theta = t;
  }
  for (int i = 0; i < n; ++i) x[i] = std::max(x[i] - theta, 0.0);
}

}  // namespace

Vec3 clampToReference(core::CellType t, const Vec3& xi) {
  Vec3 p = xi;
  switch (t) {
    case core::CellType::Hex8: return p.cwiseMax(-1.0).cwiseMin(1.0);
    case core::CellType::Pyramid5: return p.cwiseMax(0.0).cwiseMin(1.0);
    case core::CellType::Tet4:
    case core::CellType::Tet10: projectCornerSimplex(p.data(), 3); return p;
    case core::CellType::Wedge6:
      projectCornerSimplex(p.data(), 2);
      p[2] = std::clamp(p[2], 0.0, 1.0);
      return p;
  }
  return p;
}

FeEmbedding::FeEmbedding(core::VolumeMesh rest, FeRotation rotation) : rest_(std::move(rest)), rotation_(rotation) {
  boxes_.resize(rest_.cells.size());
  for (std::size_t e = 0; e < rest_.cells.size(); ++e) {
    const core::Cell& c = rest_.cells[e];
    for (int a = 0; a < c.size(); ++a) boxes_[e].extend(rest_.nodes[c.v[a]]);
  }
  if (!rest_.cells.empty()) boundary_ = core::TriangleTree(rest_.boundarySurface());
}

Vec3 FeEmbedding::closestNatural(int e, const Vec3& X) const {
  // Projected Gauss-Newton with backtracking, then projected steepest descent when Newton
  // stalls on the boundary: approximately the element point nearest to X (the attachment's
  // exactness at rest does not depend on it; the offset absorbs the rest).
  const core::CellType t = rest_.cells[e].type;
  Vec3 xi = core::cellCentreXi(t);
  auto objective = [&](const Vec3& z) { return (core::mapToPhysical(rest_, e, z) - X).squaredNorm(); };
  double f = objective(xi);
  for (int it = 0; it < 40 && f > 0; ++it) {
    const Vec3 r = core::mapToPhysical(rest_, e, xi) - X;
    const Mat3 J = core::jacobian(rest_, e, xi);
    const Vec3 g = J.transpose() * r;
    bool improved = false;
    const Eigen::FullPivLU<Mat3> lu(J);
    for (int pass = 0; pass < 2 && !improved; ++pass) {
      // pass 0: Newton direction; pass 1: steepest descent scaled to a Newton-size step.
      Vec3 step = (pass == 0 && lu.isInvertible()) ? Vec3(-lu.solve(r)) : Vec3(-g * (f / std::max(g.squaredNorm(), 1e-300)));
      for (int ls = 0; ls < 30; ++ls, step *= 0.5) {
        const Vec3 cand = clampToReference(t, xi + step);
        const double fc = objective(cand);
        if (fc < f * (1 - 1e-12)) {
          improved = (xi - cand).norm() > 1e-14;
          xi = cand;
          f = fc;
          break;
        }
      }
    }
    if (!improved) break;
  }
  return xi;
}

FeAttachment FeEmbedding::attach(const Vec3& X) const {
  if (rest_.cells.empty()) throw InputError("skinning: the FE master mesh has no elements");
  FeAttachment a;
  const int ne = static_cast<int>(rest_.cells.size());
  // 1. An element containing X.
  for (int e = 0; e < ne && a.element < 0; ++e) {
    if (boxes_[e].exteriorDistance(X) > 1e-9 * (1 + boxes_[e].diagonal().norm())) continue;
    Vec3 xi;
    if (!core::mapToNatural(rest_, e, X, xi)) continue;
    if (core::insideReference(rest_.cells[e].type, xi, 1e-9)) {
      a.element = e;
      a.xi = clampToReference(rest_.cells[e].type, xi);
      a.inside = true;
    }
  }
  // 2. Otherwise the nearest element (boxes in increasing distance, pruned by the best).
  if (a.element < 0) {
    using Entry = std::pair<double, int>;
    std::vector<Entry> heap;
    heap.reserve(ne);
    for (int e = 0; e < ne; ++e) heap.emplace_back(boxes_[e].squaredExteriorDistance(X), e);
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> q(std::greater<Entry>(), std::move(heap));
    double best = std::numeric_limits<double>::infinity();
    while (!q.empty() && q.top().first < best) {
      const int e = q.top().second;
      q.pop();
      const Vec3 xi = closestNatural(e, X);
      const double d2 = (core::mapToPhysical(rest_, e, xi) - X).squaredNorm();
      if (d2 < best) {
        best = d2;
        a.element = e;
        a.xi = xi;
      }
    }
  }
  const core::Cell& c = rest_.cells[a.element];
  a.offset = X - core::mapToPhysical(rest_, a.element, a.xi);
  Eigen::MatrixXd dN;
  core::shapeFunctions(c.type, a.xi, a.N, dN);
  const Vec3 xr = rotation_ == FeRotation::AtPoint ? a.xi : core::cellCentreXi(c.type);
  Eigen::VectorXd Nr;
  core::shapeFunctions(c.type, xr, Nr, dN);
  const Mat3 J = core::jacobian(rest_, a.element, xr);
  a.G = dN * J.inverse();
  return a;
}

double FeEmbedding::restDistance(const Vec3& X, bool checkInside, Vec3* nearest) const {
  if (checkInside && attach(X).inside) {
    if (nearest) *nearest = X;
    return 0.0;
  }
  return boundary_.distance(X, nearest);
}

Mat3 FeEmbedding::deformationGradient(const FeAttachment& a, const std::vector<Vec3>& x) const {
  const core::Cell& c = rest_.cells[a.element];
  Mat3 F = Mat3::Zero();
  for (int k = 0; k < c.size(); ++k) F += x[c.v[k]] * a.G.row(k);
  return F;
}

Vec3 FeEmbedding::position(const FeAttachment& a, const std::vector<Vec3>& x) const {
  const core::Cell& c = rest_.cells[a.element];
  Vec3 p = Vec3::Zero();
  for (int k = 0; k < c.size(); ++k) p += a.N[k] * x[c.v[k]];
  if (a.offset.squaredNorm() > 0) p += polarDecomposition(deformationGradient(a, x)).R * a.offset;
  return p;
}

void FeEmbedding::addNodeForces(const FeAttachment& a, const std::vector<Vec3>& x, const Vec3& f, double weight,
                                bool rotationTerm, std::vector<Vec3>& nodeForces) const {
  const core::Cell& c = rest_.cells[a.element];
  for (int k = 0; k < c.size(); ++k) nodeForces[c.v[k]] += weight * a.N[k] * f;
  if (!rotationTerm || a.offset.squaredNorm() == 0) return;
  // delta(R d0) = R [w]x d0 with (tr U - U) w = axial(R^T dF - dF^T R), dF = sum_a dx_a g_a^T:
  // the force on node a is the transpose, -R (g_a x H^-1 (d0 x R^T f)).
  const PolarDecomposition p = polarDecomposition(deformationGradient(a, x));
  const Mat3 H = p.U.trace() * Mat3::Identity() - p.U;
  const Eigen::FullPivLU<Mat3> lu(H);
  if (!lu.isInvertible()) return;
  const Vec3 y = lu.solve(Vec3(a.offset.cross(p.R.transpose() * f)));
  for (int k = 0; k < c.size(); ++k) {
    const Vec3 g = a.G.row(k).transpose();
    nodeForces[c.v[k]] -= weight * (p.R * g.cross(y));
  }
}

}  // namespace orosim::airway
