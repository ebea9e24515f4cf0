// Shared fixtures of the ICP + ASAP, volume-transfer and mesh-repair tests: the template
// tongue (generated once) and a smooth random warp as the known truth.
#pragma once
#include <cmath>
#include <random>
#include <vector>

#include "src/core/mesh.h"
#include "src/template/generator.h"

namespace orosim::registration::testing {

inline const tmpl::Template& generatedTemplate() {
  static const tmpl::Template t = tmpl::generateTemplate(tmpl::TemplateParams{});
  return t;
}

// The template tongue's FE mesh in mm.
inline core::VolumeMesh tongueMm() {
  core::VolumeMesh m = generatedTemplate().tongue;
  m.scale(1000);
  return m;
}

// x -> x + sum_k a_k exp(-|x - c_k|^2 / (2 sigma^2)): `k` centres drawn among the points,
// random directions, amplitudes scaled so the mean displacement of the points is `mean`.
// Smooth (C-infinity) and, for sigma well above the displacement, one-to-one.
class GaussianWarp {
 public:
  GaussianWarp(const std::vector<core::Vec3>& pts, int k, double sigma, double mean, unsigned seed) : sigma_(sigma) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<std::size_t> pick(0, pts.size() - 1);
    std::normal_distribution<double> nd;
    for (int i = 0; i < k; ++i) {
      c_.push_back(pts[pick(rng)]);
      a_.push_back(core::Vec3(nd(rng), nd(rng), nd(rng)));
    }
    double m = 0;
    for (const core::Vec3& p : pts) m += displacement(p).norm();
    m /= static_cast<double>(pts.size());
    for (core::Vec3& a : a_) a *= mean / m;
  }
  core::Vec3 displacement(const core::Vec3& x) const {
    core::Vec3 u = core::Vec3::Zero();
    for (std::size_t i = 0; i < c_.size(); ++i) u += a_[i] * std::exp(-(x - c_[i]).squaredNorm() / (2 * sigma_ * sigma_));
    return u;
  }
  core::Vec3 operator()(const core::Vec3& x) const { return x + displacement(x); }
  core::TriMesh operator()(const core::TriMesh& m) const {
    core::TriMesh out = m;
    for (core::Vec3& v : out.vertices) v = (*this)(v);
    return out;
  }

 private:
  double sigma_;
  std::vector<core::Vec3> c_, a_;
};

}  // namespace orosim::registration::testing
