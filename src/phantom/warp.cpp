#include "src/phantom/warp.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <set>
#include <string>

#include "src/core/error.h"
#include "src/core/surface_ops.h"

namespace orosim::phantom {

using core::Vec3;

namespace {
constexpr double kMm = 1e-3;  // m per mm
}

SmoothWarp::SmoothWarp(const Eigen::AlignedBox3d& box, const WarpOptions& o, unsigned seed) : width_(o.width) {
  if (!(o.amplitude >= 0) || !(o.width > 0) || o.bumps < 1 || !(o.maxGradient > 0 && o.maxGradient <= 0.5))
    throw InputError("phantom warp: amplitude must be >= 0 mm, width > 0 mm, bumps >= 1 and the gradient bound in (0, 0.5]");
  if (o.amplitude == 0 || box.isEmpty()) return;
  std::mt19937 rng(seed * 2654435761u + 17u);
  std::normal_distribution<double> gauss(0, 1);
  for (int m = 0; m < o.bumps; ++m) {
    Vec3 c;
    for (int a = 0; a < 3; ++a) c[a] = std::uniform_real_distribution<double>(box.min()[a], box.max()[a])(rng);
    centres_.push_back(c);
    amplitudes_.push_back(Vec3(gauss(rng), gauss(rng), gauss(rng)));
  }
  // Scale to the requested largest displacement, then down to the gradient bound, both
  // measured on a 2 mm lattice of the box.
  auto measure = [&](double& umax, double& gmax) {
    umax = gmax = 0;
    const Eigen::Vector3i n = (box.sizes() / 2.0).array().ceil().cast<int>().max(1);
    for (int k = 0; k <= n[2]; ++k)
      for (int j = 0; j <= n[1]; ++j)
        for (int i = 0; i <= n[0]; ++i) {
          const Vec3 x = box.min() + box.sizes().cwiseProduct(Vec3(double(i) / n[0], double(j) / n[1], double(k) / n[2]));
          umax = std::max(umax, displacement(x).norm());
          gmax = std::max(gmax, gradient(x).operatorNorm());
        }
  };
  double umax, gmax;
  measure(umax, gmax);
  double s = o.amplitude / umax;
  if (s * gmax > o.maxGradient) s = o.maxGradient / gmax;
  for (Vec3& a : amplitudes_) a *= s;
  measure(maxDisplacement_, maxGradient_);
}

Vec3 SmoothWarp::displacement(const Vec3& x) const {
  Vec3 w = Vec3::Zero();
  for (std::size_t m = 0; m < centres_.size(); ++m)
    w += amplitudes_[m] * std::exp(-(x - centres_[m]).squaredNorm() / (2 * width_ * width_));
  return w;
}

Eigen::Matrix3d SmoothWarp::gradient(const Vec3& x) const {
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  for (std::size_t m = 0; m < centres_.size(); ++m) {
    const Vec3 d = x - centres_[m];
    const double g = std::exp(-d.squaredNorm() / (2 * width_ * width_));
    G -= amplitudes_[m] * (d.transpose() * (g / (width_ * width_)));
  }
  return G;
}

Eigen::AlignedBox3d templateBoxMm(const tmpl::Template& t) {
  Eigen::AlignedBox3d box = core::boundingBox(t.tongue.nodes);
  for (const auto& [name, s] : t.surfaces) box.extend(core::boundingBox(s.vertices));
  for (const Vec3& c : t.centreline) box.extend(c);
  return Eigen::AlignedBox3d(box.min() / kMm, box.max() / kMm);
}

void warpTemplate(tmpl::Template& t, const SmoothWarp& w) {
  if (w.identity()) return;
  auto move = [&](Vec3& xSi) { xSi = w.apply(xSi / kMm) * kMm; };
  auto moveNormal = [&](Vec3& n, const Vec3& atSi) {
    const Eigen::Matrix3d F = Eigen::Matrix3d::Identity() + w.gradient(atSi / kMm);
    n = (F.inverse().transpose() * n).normalized();
  };
  // Fibre directions first (they need the element centres before the move), each field once.
  core::VolumeMesh& tongue = t.tongue;
  std::set<std::string> fibres;
  for (const core::FeComponentSpec& c : t.model.components)
    for (const core::BundleSpec& b : c.bundles) fibres.insert(b.fibreField);
  for (const std::string& name : fibres) {
    auto it = tongue.cellData.find(name);
    if (it == tongue.cellData.end() || it->second.ncomp != 3) continue;
    core::Field& f = it->second;
    for (std::size_t e = 0; e < tongue.cells.size() && 3 * e + 2 < f.values.size(); ++e) {
      const Vec3 d = f.vec(e);
      if (d.norm() == 0) continue;
      Vec3 centre = Vec3::Zero();
      const core::Cell& cell = tongue.cells[e];
      for (int a = 0; a < cell.size(); ++a) centre += tongue.nodes[cell.v[a]];
      centre /= cell.size();
      const Vec3 m = ((Eigen::Matrix3d::Identity() + w.gradient(centre / kMm)) * d).normalized();
      for (int a = 0; a < 3; ++a) f.values[3 * e + a] = m[a];
    }
  }
  for (Vec3& x : tongue.nodes) move(x);
  for (auto& [name, s] : t.surfaces)
    for (Vec3& x : s.vertices) move(x);
  for (Vec3& x : t.centreline) move(x);
  core::ModelSpec& M = t.model;
  for (core::BodySpec& b : M.bodies) {
    move(b.com);
    for (core::MarkerSpec& m : b.markers) move(m.position);
    for (auto& [name, p] : b.landmarks) move(p);
  }
  for (core::JointSpec& j : M.joints) {
    moveNormal(j.eminenceNormal, j.condyle);
    if (!j.points.empty()) moveNormal(j.normal, j.points.front());
    move(j.condyle);
    for (Vec3& p : j.points) move(p);
  }
  // Point muscles: their optimal and maximal lengths scale with the path length (the
  // template sets the optimal length to the rest length), so the warp adds no pre-tension.
  auto pathLength = [](const core::PointMuscleSpec& m) {
    double l = 0;
    Vec3 prev = m.origin.point;
    for (const core::MuscleEndpoint& v : m.via) l += (v.point - prev).norm(), prev = v.point;
    return l + (m.insertion.point - prev).norm();
  };
  for (core::PointMuscleSpec& m : M.muscles) {
    const double before = pathLength(m);
    move(m.origin.point);
    move(m.insertion.point);
    for (core::MuscleEndpoint& v : m.via) move(v.point);
    const double ratio = before > 0 ? pathLength(m) / before : 1.0;
    m.optLength *= ratio;
    m.maxLength *= ratio;
  }
  for (auto& [name, pts] : M.pointSets)
    for (Vec3& p : pts) move(p);
}

}  // namespace orosim::phantom
