// The tagged-MRI chain end to end on a 3D motion: SPAMM slices (sagittal, coronal, axial,
// two each, two tag directions, 5 frames, default noise, the signal averaged over the 6 mm
// slice thickness at 5 depths) of an ellipsoidal tissue whose
// Eulerian displacement u(x) = x - X(x) is an analytic divergence-free field (a rotation
// plus the curls of two Gaussian potentials, ~4-5 mm); HARP's dense reference gives the
// in-plane projection of u on each slice (checked against the truth, through-plane motion
// included); the E-IDEA spline combines them into the 3D field, checked at interior points.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "src/motion/eidea.h"
#include "src/motion/harp.h"
#include "tests/motion/tagged_phantom.h"

using namespace orosim;
using namespace orosim::motion;

namespace {

constexpr int kFrames = 5;

// The field of the E-IDEA tests with a larger rotation.
Eigen::Vector3d solenoidal(const Eigen::Vector3d& x) {
  return phantom::solenoidal(x, Eigen::Vector3d(0.03, -0.06, 0.04));
}

DenseReference denseHarp(const SliceGeometry& g) {
  std::vector<core::Image> first, second;
  const Eigen::Matrix3d axes = sliceAxes(g.orientation);
  TagSpec a, b;
  a.direction = axes.col(0);
  b.direction = axes.col(1);
  SpammOptions o;  // default noise: tissue / sigma = 20
  o.throughPlaneSamples = 5;
  o.tissue = phantom::ellipsoidTissue;
  for (int t = 0; t < kFrames; ++t) {
    const double s = double(t) / (kFrames - 1);
    const ReferenceMap map = referenceMapFromDisplacement([s](const Eigen::Vector3d& x) -> Eigen::Vector3d {
      return s * solenoidal(x);
    });
    o.time = 0.1 * t;
    o.tags = {a};
    o.seed = 17 + 4 * std::uint64_t(t) + std::uint64_t(g.orientation) * 100 + std::uint64_t(g.position + 50) * 1000;
    first.push_back(spammSlice(g, map, o));
    o.tags = {b};
    ++o.seed;
    second.push_back(spammSlice(g, map, o));
  }
  return HarpSlice(first, second, a, b).denseReference(kFrames - 1);
}

}  // namespace

TEST(EideaFromHarp, ThreeOrientationsOfHarpGiveTheThreeDimensionalMotion) {
  std::vector<ProjectedSample> samples;
  double harpSum = 0;
  int harpCount = 0;
  const std::pair<SliceOrientation, std::vector<double>> stacks[3] = {
      {SliceOrientation::Sagittal, {-8, 8}}, {SliceOrientation::Coronal, {-10, 10}}, {SliceOrientation::Axial, {-8, 8}}};
  for (const auto& [orientation, positions] : stacks) {
    for (double position : positions) {
      SliceGeometry g = phantom::centredSlice(orientation, 40);
      g.position = position;
      const DenseReference dense = denseHarp(g);
      const Eigen::Matrix3d axes = sliceAxes(orientation);
      for (int j = 0; j < g.height; ++j)
        for (int i = 0; i < g.width; ++i) {
          const Eigen::Vector3d x = dense.displacement.worldOf(i, j, 0);
          if (!dense.tracked.at(i, j, 0) || !phantom::insideEllipsoid(x, 0.8)) continue;
          const Eigen::Vector3d got(dense.displacement.at(i, j, 0, 0), dense.displacement.at(i, j, 0, 1),
                                    dense.displacement.at(i, j, 0, 2));
          const Eigen::Vector3d u = solenoidal(x);
          const Eigen::Vector3d truth = axes.col(0) * axes.col(0).dot(u) + axes.col(1) * axes.col(1).dot(u);
          harpSum += (got - truth).squaredNorm();
          ++harpCount;
        }
      addDenseReferenceSamples(samples, dense, 3);
    }
  }
  const double harpRms = std::sqrt(harpSum / harpCount);

  const VectorSpline spline(samples);
  double sum = 0, maxDiv = 0, maxU = 0;
  const std::vector<Eigen::Vector3d> points =
      phantom::ellipsoidGrid(Eigen::Vector3d(30, 20, 24), Eigen::Vector3d::Constant(4), 0.0, 0.7);
  const int n = int(points.size());
  for (const Eigen::Vector3d& p : points) {
    sum += (spline.displacement(p) - solenoidal(p)).squaredNorm();
    maxDiv = std::max(maxDiv, std::abs(spline.divergence(p)));
    maxU = std::max(maxU, solenoidal(p).norm());
  }
  const double rms = std::sqrt(sum / n);
  std::printf("HARP in-plane (SNR 20, 3D motion, %d pixels): RMS %.3f mm; E-IDEA from %zu samples at %d interior "
              "points (max |u| %.2f mm): RMS %.3f mm, max |div| %.1e /mm\n",
              harpCount, harpRms, samples.size(), n, maxU, rms, maxDiv);
  EXPECT_GT(maxU, 4.0);
  EXPECT_LT(harpRms, 1.0);
  EXPECT_LT(rms, 1.0);
  EXPECT_LT(maxDiv, 1e-9);
}
