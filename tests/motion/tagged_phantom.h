// Shared by the SPAMM, HARP and E-IDEA tests: an analytic smooth in-plane motion (a rotation
// about the slice normal plus a Gaussian bump, scaled by s in [0, 1]) of an ellipsoidal
// tissue, the tagged slice series it produces, and a divergence-free 3D field.
#pragma once
#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "src/motion/spamm.h"

namespace orosim::motion::phantom {

struct InPlaneMotion {
  Eigen::Vector3d centre{2.0, 0.0, -1.0};
  Eigen::Vector3d normal{0.0, 1.0, 0.0};        // sagittal slices: motion in x-z
  double angle = 6.0 * M_PI / 180.0;            // rad at s = 1
  Eigen::Vector3d bumpCentre{10.0, 0.0, 8.0};   // mm
  Eigen::Vector3d bumpAmplitude{2.5, 0.0, -1.8};  // mm at s = 1
  double bumpWidth = 11.0;                      // mm (Gaussian sigma)

  Eigen::Vector3d bump(const Eigen::Vector3d& X) const {
    return bumpAmplitude * std::exp(-(X - bumpCentre).squaredNorm() / (2 * bumpWidth * bumpWidth));
  }
  // Material point X (TF1) -> current position at s.
  Eigen::Vector3d forward(const Eigen::Vector3d& X, double s) const {
    return centre + Eigen::AngleAxisd(s * angle, normal) * (X - centre) + s * bump(X);
  }
  // Current position x -> X, by the fixed point X = c + R^-1 (x - c - s b(X)) (a contraction:
  // s |grad b| <= 0.14 here), iterated to round-off.
  Eigen::Vector3d reference(const Eigen::Vector3d& x, double s) const {
    const Eigen::AngleAxisd inverse(-s * angle, normal);
    Eigen::Vector3d X = x;
    for (int it = 0; it < 60; ++it) {
      const Eigen::Vector3d next = centre + inverse * (x - centre - s * bump(X));
      const bool done = (next - X).squaredNorm() < 1e-26;
      X = next;
      if (done) break;
    }
    return X;
  }
};

// A divergence-free 3D displacement (mm): w x (x - c) + sum grad(g_m) x b_m with Gaussian
// potentials g_m (amplitude 55 and 45 mm^2, sigma 11 mm); about 4 mm in the ellipsoid.
inline Eigen::Vector3d solenoidal(const Eigen::Vector3d& x,
                                  const Eigen::Vector3d& w = Eigen::Vector3d(0.02, -0.05, 0.03)) {
  const Eigen::Vector3d c(3, -2, 1);
  Eigen::Vector3d u = w.cross(x - c);
  const Eigen::Vector3d p[2] = {{10, 4, 6}, {-12, -5, -4}}, b[2] = {{0.3, 1.0, -0.4}, {-0.8, 0.2, 0.6}};
  const double amplitude[2] = {55.0, 45.0}, s = 11.0;
  for (int m = 0; m < 2; ++m) {
    const Eigen::Vector3d d = x - p[m];
    u += (-d / (s * s) * amplitude[m] * std::exp(-d.squaredNorm() / (2 * s * s))).cross(b[m]);
  }
  return u;
}

// Ellipsoidal tissue with a 1 mm smooth edge, density 1 inside.
inline double ellipsoidTissue(const Eigen::Vector3d& X) {
  const double r = std::sqrt(std::pow(X.x() / 32.0, 2) + std::pow(X.y() / 22.0, 2) + std::pow(X.z() / 26.0, 2));
  return 0.5 * (1.0 - std::tanh((r - 1.0) * 26.0 / 1.0));
}
// Inside the ellipsoid shrunk by `factor` (points away from the edge).
inline bool insideEllipsoid(const Eigen::Vector3d& X, double factor) {
  return std::pow(X.x() / 32.0, 2) + std::pow(X.y() / 22.0, 2) + std::pow(X.z() / 26.0, 2) < factor * factor;
}

// Grid points from -half to +half by `step` on each axis whose ellipsoid radius is in
// [inner, outer) (the evaluation points of the 3D fits).
inline std::vector<Eigen::Vector3d> ellipsoidGrid(const Eigen::Vector3d& half, const Eigen::Vector3d& step,
                                                  double inner, double outer) {
  std::vector<Eigen::Vector3d> points;
  for (double x = -half.x(); x <= half.x(); x += step.x())
    for (double y = -half.y(); y <= half.y(); y += step.y())
      for (double z = -half.z(); z <= half.z(); z += step.z()) {
        const Eigen::Vector3d p(x, y, z);
        if (insideEllipsoid(p, outer) && !insideEllipsoid(p, inner)) points.push_back(p);
      }
  return points;
}

inline SliceGeometry centredSlice(SliceOrientation orientation, int n = 48) {
  SliceGeometry g;
  g.orientation = orientation;
  g.width = g.height = n;
  g.origin = Eigen::Vector2d::Constant(-0.5 * (n - 1) * g.pixelSpacing);
  return g;
}

// Frames t = 0..frames-1 at 0.1 s each, motion s = t / (frames - 1); one series per tag
// direction (along the slice's u and v axes), each image with its own noise seed.
struct TaggedSeries {
  std::vector<core::Image> first, second;
  TagSpec firstTags, secondTags;
};

inline TaggedSeries taggedSeries(const SliceGeometry& slice, const InPlaneMotion& motion, int frames,
                                 SpammOptions options) {
  TaggedSeries out;
  const Eigen::Matrix3d axes = sliceAxes(slice.orientation);
  out.firstTags.direction = axes.col(0);
  out.secondTags.direction = axes.col(1);
  if (!options.tissue) options.tissue = ellipsoidTissue;
  for (int t = 0; t < frames; ++t) {
    const double s = double(t) / (frames - 1);
    const ReferenceMap map = [&motion, s](const Eigen::Vector3d& x) { return motion.reference(x, s); };
    options.time = 0.1 * t;
    for (int d = 0; d < 2; ++d) {
      options.tags = {d == 0 ? out.firstTags : out.secondTags};
      options.seed = 1000 + 2 * std::uint64_t(t) + std::uint64_t(d);
      (d == 0 ? out.first : out.second).push_back(spammSlice(slice, map, options));
    }
  }
  return out;
}

}  // namespace orosim::motion::phantom
