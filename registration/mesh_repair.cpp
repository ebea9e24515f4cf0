#include "registration/mesh_repair.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <string>

#include "registration/volume_transfer.h"
#include "src/core/closest_point.h"
#include "src/core/error.h"

namespace orosim::registration {

using core::Vec3;

double elementScore(const core::ElementQuality& q, const MeshRepairOptions& o) {
  const core::QualityFloors& f = o.floors;
  double s = std::min(q.shape / f.shape, q.scaledJacobian / f.scaledJacobian);
  // Inverted somewhere (possibly only at a quadrature point): below 0.
  if (q.inverted()) s = std::min(s, std::isfinite(q.jacobianRatio) ? std::min(q.jacobianRatio, 0.0) : -1.0);
  if (o.checkJacobianRatio) s = std::min(s, q.jacobianRatio / f.jacobianRatio);
  if (o.checkAspectRatio) s = std::min(s, std::isfinite(q.aspectRatio) ? f.aspectRatio / q.aspectRatio : 0.0);
  return std::isfinite(s) ? s : -1e3;
}

namespace {

// The repair penalty of one element's score.
double penaltyOf(double score) { return score < 1.2 ? (1.2 - score) * (1.2 - score) : 0.0; }

// The search's cheap score: min(shape / floor, scaledJacobian / floor) from the corner
// matrices only (about 20 times cheaper than qualityOf); elementScore decides pass or fail.
double cornerScore(const core::VolumeMesh& m, int e, const core::QualityFloors& f) {
  const core::Cell& c = m.cells[e];
  double shape;
  if (c.type == core::CellType::Tet4 || c.type == core::CellType::Tet10) {
    shape = core::tetMeanRatio(m.nodes[c[0]], m.nodes[c[1]], m.nodes[c[2]], m.nodes[c[3]]);
  } else {
    const std::vector<Eigen::Matrix3d> A = core::cornerMatrices(m, e);
    shape = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < A.size(); ++k)
      shape = std::min(shape, core::knuppShape(c.type == core::CellType::Hex8
                                                   ? A[k]
                                                   : Eigen::Matrix3d(A[k] * core::idealCornerMatrix(c.type, static_cast<int>(k)).inverse())));
  }
  return std::min(shape / f.shape, core::scaledJacobian(m, e) / f.scaledJacobian);
}

class Repairer {
 public:
  Repairer(core::VolumeMesh& mesh, const core::TriMesh* target, const MeshRepairOptions& o) : m_(mesh), o_(o) {
    const int N = static_cast<int>(m_.nodes.size());
    incident_.assign(N, {});
    neighbours_.assign(N, {});
    for (std::size_t e = 0; e < m_.cells.size(); ++e) {
      const core::Cell& c = m_.cells[e];
      for (int a = 0; a < c.size(); ++a) {
        incident_[c[a]].push_back(static_cast<int>(e));
        for (int b = 0; b < c.size(); ++b)
          if (b != a) neighbours_[c[a]].push_back(c[b]);
      }
    }
    for (auto& n : neighbours_) {
      std::sort(n.begin(), n.end());
      n.erase(std::unique(n.begin(), n.end()), n.end());
    }
    free_.assign(N, 1);
    surface_.assign(N, 0);
    for (int n : boundaryNodeIds(m_, m_.boundarySurface())) {
      surface_[n] = 1;
      free_[n] = target != nullptr;
    }
    if (target) tree_ = std::make_unique<core::TriangleTree>(*target);
    score_.resize(m_.cells.size());
    for (std::size_t e = 0; e < m_.cells.size(); ++e) score_[e] = scoreOf(static_cast<int>(e));
  }

  double scoreOf(int e) const { return elementScore(core::qualityOf(m_, e), o_); }
  std::vector<int> failing() const {
    std::vector<int> f;
    for (std::size_t e = 0; e < score_.size(); ++e)
      if (score_[e] < 1) f.push_back(static_cast<int>(e));
    return f;
  }
  bool isFree(int n) const { return free_[n] != 0; }
  double maxSurfaceDistance() const { return maxSurfaceDistance_; }

  // Compass search on node n; true when it moved. Repair raises the worst incident score;
  // `polish` raises the mean one instead.
  bool relax(int n, bool polish) {
    const Vec3 start = m_.nodes[n];
    double worst, mean, pen;
    evaluate(n, worst, mean, pen);
    Vec3 centroid = Vec3::Zero();
    double h = 0;
    for (int j : neighbours_[n]) centroid += m_.nodes[j], h += (m_.nodes[j] - start).norm();
    centroid /= static_cast<double>(neighbours_[n].size());
    h *= 0.25 / static_cast<double>(neighbours_[n].size());
    const double hMin = h / 64;
    Vec3 x = start;
    bool moved = false;
    const auto better = [&](double w, double mu, double pe) {
      // Polishing keeps every element around n passing (with a 5 % margin) and raises the mean.
      return polish ? (w >= std::min(worst, 1.05) && mu > mean + 1e-12) : (pe < pen - 1e-12);
    };
    const auto attempt = [&](const Vec3& y) {
      const Vec3 p = constrain(n, y);
      m_.nodes[n] = p;
      double w, mu, pe;
      evaluate(n, w, mu, pe);
      if (better(w, mu, pe)) {
        worst = w, mean = mu, pen = pe, x = p, moved = true;
        return true;
      }
      m_.nodes[n] = x;
      return false;
    };
    // Towards the centroid, then the compass directions with a shrinking step.
    for (double t : {1.0, 0.5, 0.25})
      if (attempt(x + t * (centroid - x))) break;
    const Vec3 dirs[6] = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
    const long budget = evaluations_ + o_.maxEvaluationsPerNode;
    while (h >= hMin && evaluations_ < budget) {
      bool any = false;
      for (const Vec3& d : dirs) any = attempt(x + h * d) || any;
      if (!any) h *= 0.5;
    }
    m_.nodes[n] = x;
    for (int e : incident_[n]) score_[e] = scoreOf(e);
    if (moved && surface_[n] && tree_) maxSurfaceDistance_ = std::max(maxSurfaceDistance_, tree_->distance(x));
    return moved;
  }

  // Moves the interior nodes among `nodes` to the harmonic interpolation of their
  // neighbours outside the set (uniform graph Laplacian, as in volume transfer): a smoothing
  // of the whole patch at once, kept only when the penalty of the elements around it drops.
  bool harmonicPatch(const std::vector<int>& nodes) {
    std::vector<int> inner;
    for (int n : nodes)
      if (!surface_[n]) inner.push_back(n);
    if (inner.empty()) return false;
    std::vector<int> index(m_.nodes.size(), -1);
    for (std::size_t k = 0; k < inner.size(); ++k) index[inner[k]] = static_cast<int>(k);
    std::set<int> around;
    for (int n : inner) around.insert(incident_[n].begin(), incident_[n].end());
    const auto penalty = [&] {
      double p = 0;
      for (int e : around) p += penaltyOf(cornerScore(m_, e, o_.floors));
      return p;
    };
    const double before = penalty();
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(inner.size()), 3);
    for (std::size_t k = 0; k < inner.size(); ++k) {
      for (int j : neighbours_[inner[k]]) {
        trip.emplace_back(static_cast<int>(k), static_cast<int>(k), 1.0);
        if (index[j] >= 0)
          trip.emplace_back(static_cast<int>(k), index[j], -1.0);
        else
          rhs.row(static_cast<Eigen::Index>(k)) += m_.nodes[j].transpose();
      }
    }
    Eigen::SparseMatrix<double> L(static_cast<Eigen::Index>(inner.size()), static_cast<Eigen::Index>(inner.size()));
    L.setFromTriplets(trip.begin(), trip.end());
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(L);
    if (ldlt.info() != Eigen::Success) return false;
    const Eigen::MatrixXd X = ldlt.solve(rhs);
    std::vector<Vec3> old(inner.size());
    for (std::size_t k = 0; k < inner.size(); ++k) {
      old[k] = m_.nodes[inner[k]];
      m_.nodes[inner[k]] = X.row(static_cast<Eigen::Index>(k)).transpose();
    }
    if (penalty() < before - 1e-12) {
      for (int e : around) score_[e] = scoreOf(e);
      return true;
    }
    for (std::size_t k = 0; k < inner.size(); ++k) m_.nodes[inner[k]] = old[k];
    return false;
  }

  // The nodes of `elements` grown by `ring` rings of neighbours, free ones only, sorted.
  std::vector<int> patch(const std::vector<int>& elements, int ring) const {
    std::set<int> s;
    for (int e : elements)
      for (int a = 0; a < m_.cells[e].size(); ++a) s.insert(m_.cells[e][a]);
    for (int r = 0; r < ring; ++r) {
      const std::set<int> prev = s;
      for (int n : prev) s.insert(neighbours_[n].begin(), neighbours_[n].end());
    }
    std::vector<int> out;
    for (int n : s)
      if (free_[n]) out.push_back(n);
    return out;
  }

 private:
  // Worst and mean (capped at 5) cheap score of the elements around n, and the repair
  // penalty sum max(0, 1.2 - score)^2 (smoother than the worst score alone, so the search
  // does not stall where two elements tie).
  void evaluate(int n, double& worst, double& mean, double& penalty) const {
    worst = std::numeric_limits<double>::infinity();
    mean = penalty = 0;
    for (int e : incident_[n]) {
      const double s = cornerScore(m_, e, o_.floors);
      worst = std::min(worst, s);
      mean += std::min(s, 5.0);
      penalty += penaltyOf(s);
    }
    mean /= static_cast<double>(incident_[n].size());
    ++evaluations_;
  }
  Vec3 constrain(int n, const Vec3& y) const {
    if (!surface_[n] || !tree_) return y;
    const auto hit = tree_->nearest(y);
    if (hit.distance <= o_.surfaceTolerance) return y;
    return hit.point + (y - hit.point) * (o_.surfaceTolerance / hit.distance);
  }

  core::VolumeMesh& m_;
  const MeshRepairOptions& o_;
  std::vector<std::vector<int>> incident_, neighbours_;
  std::vector<char> free_, surface_;
  std::unique_ptr<core::TriangleTree> tree_;
  std::vector<double> score_;
  double maxSurfaceDistance_ = 0;
  mutable long evaluations_ = 0;
};

}  // namespace

MeshRepairReport repairMesh(core::VolumeMesh& mesh, const core::TriMesh* target, const MeshRepairOptions& o) {
  if (mesh.cells.empty()) throw InputError("mesh repair: the mesh has no elements");
  if (target) target->validate("mesh repair target surface");
  MeshRepairReport r;
  r.before = core::summarizeQuality(mesh, o.floors);
  Repairer rep(mesh, target, o);
  std::vector<int> bad = rep.failing();
  r.failingBefore = static_cast<int>(bad.size());
  int ring = 0, stalled = 0;
  while (!bad.empty() && r.sweeps < o.maxSweeps && stalled < o.maxStalledSweeps) {
    ++r.sweeps;
    const std::vector<int> nodes = rep.patch(bad, ring);
    for (int n : nodes) r.nodeMoves += rep.relax(n, false);
    std::vector<int> now = rep.failing();
    if (now.size() >= bad.size()) {
      // Stalled: smooth the patch as a whole, then widen it.
      if (rep.harmonicPatch(rep.patch(bad, ring + 1))) {
        ++r.patchSmoothings;
        now = rep.failing();
      }
      stalled += ring == o.maxRing;
      ring = std::min(ring + 1, o.maxRing);
    } else {
      ring = 0;
      stalled = 0;
    }
    bad = now;
  }
  if (bad.empty()) {
    std::vector<int> all(mesh.cells.size());
    for (std::size_t e = 0; e < all.size(); ++e) all[e] = static_cast<int>(e);
    const std::vector<int> nodes = rep.patch(all, 0);
    for (int s = 0; s < o.polishSweeps; ++s, ++r.sweeps)
      for (int n : nodes) r.nodeMoves += rep.relax(n, true);
  }
  r.failingAfter = static_cast<int>(rep.failing().size());
  r.maxSurfaceDistance = rep.maxSurfaceDistance();
  r.after = core::summarizeQuality(mesh, o.floors);
  return r;
}

void requireRepaired(const MeshRepairReport& r, const std::string& what) {
  if (r.passed()) return;
  std::string ids;
  for (int e : r.after.shape.worst) ids += (ids.empty() ? "" : ", ") + std::to_string(e);
  throw NumericalError(what + ": " + std::to_string(r.failingAfter) +
                       " elements remain below the quality floor after repair (worst by shape: " + ids + ")");
}

}  // namespace orosim::registration
