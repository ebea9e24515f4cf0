#include "registration/anatomy_transfer.h"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <unordered_map>

#include "registration/surface_distance.h"
#include "src/core/error.h"
#include "src/core/surface_ops.h"

namespace orosim::registration {

using core::Vec3;
using Eigen::Matrix3d;

TransferPart TransferPart::fromSurface(const std::string& name, const core::TriMesh& m) {
  TransferPart p;
  p.name = name;
  p.rest = m.vertices;
  std::set<std::pair<int, int>> e;
  for (const auto& f : m.faces)
    for (int k = 0; k < 3; ++k) e.insert({std::min(f[k], f[(k + 1) % 3]), std::max(f[k], f[(k + 1) % 3])});
  for (const auto& [a, b] : e) p.edges.push_back({a, b});
  return p;
}

TransferPart TransferPart::fromVolume(const std::string& name, const core::VolumeMesh& m) {
  TransferPart p;
  p.name = name;
  p.rest = m.nodes;
  p.volumetric = true;
  std::set<std::pair<int, int>> e;
  for (const core::Cell& c : m.cells)
    for (int a = 0; a < c.size(); ++a)
      for (int b = a + 1; b < c.size(); ++b) e.insert({std::min(c[a], c[b]), std::max(c[a], c[b])});
  for (const auto& [a, b] : e) p.edges.push_back({a, b});
  return p;
}

namespace {

// Uniform grid over points for nearest-neighbour queries within a radius.
class PointGrid {
 public:
  PointGrid(const std::vector<Vec3>& pts, double cell) : pts_(pts), h_(cell) {
    for (std::size_t i = 0; i < pts.size(); ++i) cells_[key(pts[i])].push_back(static_cast<int>(i));
  }
  // Nearest point within r (-1 if none); r <= cell size.
  int nearest(const Vec3& q, double r) const {
    const std::array<long, 3> c = index(q);
    int best = -1;
    double bd = r * r;
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(hash({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == cells_.end()) continue;
          for (int i : it->second) {
            const double d = (pts_[i] - q).squaredNorm();
            if (d <= bd) bd = d, best = i;
          }
        }
    return best;
  }

 private:
  std::array<long, 3> index(const Vec3& p) const {
    return {static_cast<long>(std::floor(p[0] / h_)), static_cast<long>(std::floor(p[1] / h_)),
            static_cast<long>(std::floor(p[2] / h_))};
  }
  static long long hash(const std::array<long, 3>& c) {
    return (static_cast<long long>(c[0]) * 73856093LL) ^ (static_cast<long long>(c[1]) * 19349663LL) ^
           (static_cast<long long>(c[2]) * 83492791LL);
  }
  long long key(const Vec3& p) const { return hash(index(p)); }
  const std::vector<Vec3>& pts_;
  double h_;
  std::unordered_map<long long, std::vector<int>> cells_;
};

struct Edge {
  int i, j;
  double w;       // (h / |e0|)^2 or the link weight
  double shape;   // factor on wShape (elementWeight for FE edges, 1 otherwise)
};

bool finite(const Vec3& v) { return v.allFinite(); }

}  // namespace

AnatomyTransferResult transferAnatomy(const std::vector<TransferPart>& parts, const AnatomyTransferOptions& o) {
  if (!(o.wCorr > 0) || !(o.wSmooth >= 0) || !(o.wShape >= 0) || !(o.wPrior > 0) || !(o.elementWeight >= 0) ||
      !(o.linkRadius >= 0) || !(o.linkWeight >= 0) || o.maxIterations < 1 || !(o.wSmooth + o.wShape > 0))
    throw InputError("anatomy transfer: expected wCorr > 0, wPrior > 0, wSmooth, wShape, elementWeight, linkRadius, "
                     "linkWeight >= 0 with wSmooth + wShape > 0, and maxIterations >= 1");
  // Global numbering.
  std::vector<int> offset(parts.size() + 1, 0);
  for (std::size_t k = 0; k < parts.size(); ++k) offset[k + 1] = offset[k] + static_cast<int>(parts[k].rest.size());
  const int N = offset.back();
  std::vector<Vec3> p(N);
  std::vector<int> partOf(N);
  for (std::size_t k = 0; k < parts.size(); ++k)
    for (std::size_t i = 0; i < parts[k].rest.size(); ++i) {
      if (!finite(parts[k].rest[i]))
        throw InputError("anatomy transfer part '" + parts[k].name + "': vertex " + std::to_string(i) + " is not finite");
      p[offset[k] + i] = parts[k].rest[i];
      partOf[offset[k] + i] = static_cast<int>(k);
    }
  // Correspondences.
  std::vector<int> cv, cpart;
  std::vector<Vec3> cq;
  std::vector<double> cw;
  std::vector<std::unique_ptr<SurfaceDistance>> slide(parts.size());
  for (std::size_t k = 0; k < parts.size(); ++k)
    if (parts[k].slideOn) slide[k] = std::make_unique<SurfaceDistance>(*parts[k].slideOn);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const TransferPart& t = parts[k];
    if (t.corrTarget.size() != t.corrVertex.size() || (!t.corrWeight.empty() && t.corrWeight.size() != t.corrVertex.size()))
      throw InputError("anatomy transfer part '" + t.name + "': expected one target (and weight) per correspondence vertex");
    for (std::size_t c = 0; c < t.corrVertex.size(); ++c) {
      const int v = t.corrVertex[c];
      const double w = t.corrWeight.empty() ? 1.0 : t.corrWeight[c];
      if (v < 0 || v >= static_cast<int>(t.rest.size()) || !finite(t.corrTarget[c]) || !(w >= 0) || !std::isfinite(w))
        throw InputError("anatomy transfer part '" + t.name + "': correspondence " + std::to_string(c) +
                         " has a bad vertex id, target or weight");
      if (w == 0) continue;
      cv.push_back(offset[k] + v), cq.push_back(t.corrTarget[c]), cw.push_back(w), cpart.push_back(static_cast<int>(k));
    }
  }
  if (cv.size() < 3)
    throw InputError("anatomy transfer: expected at least 3 correspondences in the subgroup, got " + std::to_string(cv.size()));

  // Edges within parts, with relative-strain weights.
  std::vector<Edge> edges;
  double meanLen = 0;
  int nIntra = 0;
  for (std::size_t k = 0; k < parts.size(); ++k)
    for (const auto& e : parts[k].edges) {
      const int n = static_cast<int>(parts[k].rest.size());
      if (e[0] < 0 || e[0] >= n || e[1] < 0 || e[1] >= n || e[0] == e[1])
        throw InputError("anatomy transfer part '" + parts[k].name + "': edge (" + std::to_string(e[0]) + ", " +
                         std::to_string(e[1]) + ") is out of range");
      meanLen += (parts[k].rest[e[0]] - parts[k].rest[e[1]]).norm();
      ++nIntra;
    }
  meanLen = nIntra > 0 ? meanLen / nIntra : 1.0;
  for (std::size_t k = 0; k < parts.size(); ++k)
    for (const auto& e : parts[k].edges) {
      const double len = (parts[k].rest[e[0]] - parts[k].rest[e[1]]).norm();
      if (!(len > 0)) continue;  // coincident vertices: nothing to preserve
      edges.push_back({offset[k] + e[0], offset[k] + e[1], (meanLen / len) * (meanLen / len),
                       parts[k].volumetric ? o.elementWeight : 1.0});
    }
  // Links: every vertex to the nearest vertex of each other part within the radius.
  AnatomyTransferResult r;
  if (o.linkRadius > 0 && o.linkWeight > 0 && parts.size() > 1) {
    std::set<std::pair<int, int>> seen;
    for (std::size_t b = 0; b < parts.size(); ++b) {
      if (parts[b].rest.empty()) continue;
      const PointGrid grid(parts[b].rest, o.linkRadius);
      for (int i = 0; i < N; ++i) {
        if (partOf[i] == static_cast<int>(b)) continue;
        const int j = grid.nearest(p[i], o.linkRadius);
        if (j < 0) continue;
        const int gj = offset[b] + j;
        if (!seen.insert({std::min(i, gj), std::max(i, gj)}).second) continue;
        if ((p[i] - p[gj]).norm() == 0) continue;
        edges.push_back({i, gj, o.linkWeight, 1.0});
        ++r.links;
      }
    }
  }
  // The group's best similarity from the correspondences, and the start.
  {
    std::vector<Vec3> from, to;
    for (std::size_t c = 0; c < cv.size(); ++c) from.push_back(p[cv[c]]), to.push_back(cq[c]);
    r.prior = fitSimilarity(from, to, cw, true);
  }
  std::vector<Vec3> x(N), prior(N);
  for (int i = 0; i < N; ++i) prior[i] = x[i] = r.prior(p[i]);

  // The matrix: wCorr C + sum_e (wSmooth + wShape s_e) w_e L_e + wPrior I.
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(edges.size() * 4 + cv.size() + N);
  for (const Edge& e : edges) {
    const double a = (o.wSmooth + o.wShape * e.shape) * e.w;
    trip.emplace_back(e.i, e.i, a), trip.emplace_back(e.j, e.j, a);
    trip.emplace_back(e.i, e.j, -a), trip.emplace_back(e.j, e.i, -a);
  }
  for (std::size_t c = 0; c < cv.size(); ++c) trip.emplace_back(cv[c], cv[c], o.wCorr * cw[c]);
  for (int i = 0; i < N; ++i) trip.emplace_back(i, i, o.wPrior);
  Eigen::SparseMatrix<double> A(N, N);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  if (ldlt.info() != Eigen::Success) throw NumericalError("anatomy transfer: the E2 system could not be factored");

  std::vector<std::vector<int>> incident(N);
  for (std::size_t k = 0; k < edges.size(); ++k) incident[edges[k].i].push_back(static_cast<int>(k)), incident[edges[k].j].push_back(static_cast<int>(k));
  Eigen::AlignedBox3d box;
  for (const Vec3& v : cq) box.extend(v);
  const double diag = std::max(box.diagonal().norm(), 1e-12);

  const auto energy = [&](const std::vector<Vec3>& y, const std::vector<Matrix3d>& T) {
    double E = 0;
    for (std::size_t c = 0; c < cv.size(); ++c) E += o.wCorr * cw[c] * (y[cv[c]] - cq[c]).squaredNorm();
    for (const Edge& e : edges) {
      const Vec3 d = y[e.i] - y[e.j], d0 = p[e.i] - p[e.j];
      E += o.wSmooth * e.w * (d - d0).squaredNorm();
      E += 0.5 * o.wShape * e.shape * e.w * ((d - T[e.i] * d0).squaredNorm() + (d - T[e.j] * d0).squaredNorm());
    }
    for (int i = 0; i < N; ++i) E += o.wPrior * (y[i] - prior[i]).squaredNorm();
    return E;
  };

  std::vector<Matrix3d> T(N, r.prior.s * r.prior.R);
  for (int it = 0; it < o.maxIterations; ++it) {
    // Local step: each vertex's best similarity of its edges.
    for (int i = 0; i < N; ++i) {
      Matrix3d S = Matrix3d::Zero();
      double m = 0;
      for (int k : incident[i]) {
        const Edge& e = edges[k];
        const double w = e.w * e.shape;
        const Vec3 d = x[e.i] - x[e.j], d0 = p[e.i] - p[e.j];
        S += w * d * d0.transpose();
        m += w * d0.squaredNorm();
      }
      if (m > 0) {
        Matrix3d R;
        double s = 1;
        bestRotationScale(S, m, o.allowScale, R, s);
        T[i] = s * R;
      }
    }
    // Global step.
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(N, 3);
    for (const Edge& e : edges) {
      const Vec3 d0 = p[e.i] - p[e.j];
      const Vec3 b = e.w * (o.wSmooth * d0 + 0.5 * o.wShape * e.shape * (T[e.i] + T[e.j]) * d0);
      rhs.row(e.i) += b.transpose();
      rhs.row(e.j) -= b.transpose();
    }
    for (std::size_t c = 0; c < cv.size(); ++c) rhs.row(cv[c]) += o.wCorr * cw[c] * cq[c].transpose();
    for (int i = 0; i < N; ++i) rhs.row(i) += o.wPrior * prior[i].transpose();
    const Eigen::MatrixXd X = ldlt.solve(rhs);
    if (!X.allFinite()) throw NumericalError("anatomy transfer: the E2 solve returned non-finite positions");
    double move = 0;
    for (int i = 0; i < N; ++i) {
      const Vec3 xi = X.row(i).transpose();
      move = std::max(move, (xi - x[i]).norm());
      x[i] = xi;
    }
    r.iterations = it + 1;
    for (std::size_t c = 0; c < cv.size(); ++c)
      if (slide[cpart[c]]) cq[c] = slide[cpart[c]]->closestPoint(x[cv[c]]);
    r.energy.push_back(energy(x, T));
    if (move <= o.tolerance * diag) break;
  }
  double rms = 0;
  for (std::size_t c = 0; c < cv.size(); ++c) rms += (x[cv[c]] - cq[c]).squaredNorm();
  r.correspondenceRms = std::sqrt(rms / static_cast<double>(cv.size()));
  r.deformed.resize(parts.size());
  for (std::size_t k = 0; k < parts.size(); ++k) r.deformed[k].assign(x.begin() + offset[k], x.begin() + offset[k + 1]);
  return r;
}

// ---------------------------------------------------------------- point transfer

PointTransfer::PointTransfer(std::vector<Vec3> rest, std::vector<Vec3> deformed, double h)
    : rest_(std::move(rest)), deformed_(std::move(deformed)), h2_(h * h) {
  if (rest_.size() != deformed_.size() || rest_.size() < 4 || !(h > 0))
    throw InputError("point transfer: expected as many deformed as rest samples (at least 4) and h > 0, got " +
                     std::to_string(rest_.size()) + " and " + std::to_string(deformed_.size()));
}

void PointTransfer::fit(const Vec3& q, Matrix3d& A, Vec3& b) const {
  // Weighted affine least squares in coordinates centred at q: x_k ~ A (p_k - q) + b.
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  Eigen::Matrix<double, 4, 3> R = Eigen::Matrix<double, 4, 3>::Zero();
  for (std::size_t k = 0; k < rest_.size(); ++k) {
    const Vec3 d = rest_[k] - q;
    const double s = d.squaredNorm() + h2_;
    const double w = 1.0 / (s * s);
    Eigen::Vector4d a(d[0], d[1], d[2], 1.0);
    M.noalias() += w * a * a.transpose();
    R.noalias() += w * a * deformed_[k].transpose();
  }
  // A tiny ridge on the linear part keeps a flat sample set (one plane) solvable.
  const double tr = M.topLeftCorner<3, 3>().trace();
  M.topLeftCorner<3, 3>() += 1e-12 * tr * Matrix3d::Identity();
  const Eigen::Matrix<double, 4, 3> C = M.ldlt().solve(R);
  A = C.topRows<3>().transpose();
  b = C.row(3).transpose();
}

Vec3 PointTransfer::operator()(const Vec3& q) const {
  Matrix3d A;
  Vec3 b;
  fit(q, A, b);
  return b;
}

Matrix3d PointTransfer::jacobian(const Vec3& q) const {
  Matrix3d A;
  Vec3 b;
  fit(q, A, b);
  return A;
}

double PointTransfer::distance(const Vec3& q) const {
  double d = std::numeric_limits<double>::infinity();
  for (const Vec3& v : rest_) d = std::min(d, (v - q).squaredNorm());
  return std::sqrt(d);
}

std::vector<Matrix3d> elementDeformationGradients(const core::VolumeMesh& rest, const std::vector<Vec3>& x) {
  if (x.size() != rest.nodes.size())
    throw InputError("element deformation gradients: expected " + std::to_string(rest.nodes.size()) + " node positions, got " +
                     std::to_string(x.size()));
  std::vector<Matrix3d> F(rest.cells.size());
  for (std::size_t c = 0; c < rest.cells.size(); ++c) {
    const core::Cell& cell = rest.cells[c];
    const int n = cell.size();
    Vec3 pc = Vec3::Zero(), xc = Vec3::Zero();
    for (int k = 0; k < n; ++k) pc += rest.nodes[cell[k]], xc += x[cell[k]];
    pc /= n, xc /= n;
    Matrix3d PP = Matrix3d::Zero(), XP = Matrix3d::Zero();
    for (int k = 0; k < n; ++k) {
      const Vec3 dp = rest.nodes[cell[k]] - pc, dx = x[cell[k]] - xc;
      PP += dp * dp.transpose();
      XP += dx * dp.transpose();
    }
    F[c] = XP * PP.inverse();
  }
  return F;
}

}  // namespace orosim::registration
