// E-IDEA vector spline against an analytic divergence-free field (a rotation plus the curls
// of two Gaussian potentials, up to ~5 mm) seen only through its in-plane projections on
// sagittal, coronal and axial slices (3 or 2 each, 5 mm in-plane sample spacing), the way
// HARP sees it, with or without 0.3 mm Gaussian noise per component. Truth: the field itself at interior points; the divergence of the fit against 0
// (analytic gradient, checked by central differences); the plain component-wise spline
// (separable kernel) on the same samples as the comparison.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "src/core/error.h"
#include "src/motion/eidea.h"
#include "tests/motion/tagged_phantom.h"

using namespace orosim;
using namespace orosim::motion;

namespace {

using phantom::solenoidal;

using Stacks = std::vector<std::pair<SliceOrientation, std::vector<double>>>;
const Stacks kThreeStacks = {{SliceOrientation::Sagittal, {-10, 0, 10}}, {SliceOrientation::Coronal, {-12, 0, 12}},
                             {SliceOrientation::Axial, {-9, 0, 9}}};
std::vector<ProjectedSample> sliceSamples(double noise, std::uint64_t seed, const Stacks& stacks = kThreeStacks) {
  std::vector<ProjectedSample> samples;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, noise > 0 ? noise : 1.0);
  for (const auto& [orientation, positions] : stacks) {
    const Eigen::Matrix3d axes = sliceAxes(orientation);
    for (double position : positions) {
      for (double a = -35; a <= 35; a += 5) {
        for (double b = -35; b <= 35; b += 5) {
          const Eigen::Vector3d x = axes.col(0) * a + axes.col(1) * b + axes.col(2) * position;
          if (!phantom::insideEllipsoid(x, 1.0)) continue;
          Eigen::Vector3d u = solenoidal(x);
          if (noise > 0) u += Eigen::Vector3d(n(rng), n(rng), n(rng));
          addInPlaneSamples(samples, x, axes.col(0), axes.col(1), u);
        }
      }
    }
  }
  return samples;
}

struct FitErrors {
  double rms = 0, maxDivergence = 0, maxTruth = 0;
};

// Over a 4 mm grid of points with ellipsoid radius in [inner, outer).
FitErrors errorsOf(const VectorSpline& spline, double inner, double outer) {
  FitErrors e;
  const std::vector<Eigen::Vector3d> points =
      phantom::ellipsoidGrid(Eigen::Vector3d(32, 22, 26), Eigen::Vector3d::Constant(4), inner, outer);
  for (const Eigen::Vector3d& p : points) {
    e.rms += (spline.displacement(p) - solenoidal(p)).squaredNorm();
    e.maxDivergence = std::max(e.maxDivergence, std::abs(spline.divergence(p)));
    e.maxTruth = std::max(e.maxTruth, solenoidal(p).norm());
  }
  e.rms = std::sqrt(e.rms / double(points.size()));
  return e;
}

// The component-wise spline at its best width and smoothing on a grid (tuned against the
// truth, a generous comparison).
FitErrors bestSeparable(const std::vector<ProjectedSample>& samples, double& width, double& smoothing) {
  FitErrors best;
  best.rms = 1e9;
  for (double w : {8.0, 10.0, 13.0, 16.0, 20.0})
    for (double l : {1e-3, 1e-2, 1e-1}) {
      VectorSplineOptions o;
      o.kernel = SplineKernel::Separable;
      o.width = w;
      o.smoothing = l;
      const FitErrors e = errorsOf(VectorSpline(samples, o), 0.0, 0.7);
      if (e.rms < best.rms) best = e, width = w, smoothing = l;
    }
  return best;
}

// The divergence-free fit (defaults) against the component-wise one, either at the same
// width and smoothing or (search) at its best over a grid.
void compare(const char* name, const Stacks& stacks, double noise, double maxRms, bool search, double maxRatio) {
  const std::vector<ProjectedSample> samples = sliceSamples(noise, 7, stacks);
  const FitErrors df = errorsOf(VectorSpline(samples), 0.0, 0.7);
  double w = VectorSplineOptions{}.width, l = VectorSplineOptions{}.smoothing;
  VectorSplineOptions same;
  same.kernel = SplineKernel::Separable;
  const FitErrors plain = search ? bestSeparable(samples, w, l) : errorsOf(VectorSpline(samples, same), 0.0, 0.7);
  std::printf("E-IDEA %s, %zu samples, noise %.1f mm, interior max |u| %.2f mm: divergence-free (defaults) RMS "
              "%.3f mm, max |div| %.1e /mm; component-wise (%swidth %.0f, smoothing %.0e) RMS %.3f mm, max "
              "|div| %.3f /mm\n",
              name, samples.size(), noise, df.maxTruth, df.rms, df.maxDivergence, search ? "best, " : "", w, l,
              plain.rms, plain.maxDivergence);
  EXPECT_GT(df.maxTruth, 4.0);
  EXPECT_LT(df.rms, maxRms);
  EXPECT_LT(df.maxDivergence, 1e-9);  // divergence-free to round-off
  EXPECT_LT(df.rms, maxRatio * plain.rms);
}

}  // namespace

TEST(EideaSpline, GradientMatchesCentralDifferencesForBothKernels) {
  const std::vector<ProjectedSample> samples = sliceSamples(0.0, 1);
  for (SplineKernel k : {SplineKernel::DivergenceFree, SplineKernel::Separable}) {
    VectorSplineOptions o;
    o.kernel = k;
    const VectorSpline spline(samples, o);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-14, 6, -9)}) {
      Eigen::Matrix3d fd;
      const double h = 1e-4;
      for (int j = 0; j < 3; ++j)
        fd.col(j) = (spline.displacement(p + h * Eigen::Vector3d::Unit(j)) -
                     spline.displacement(p - h * Eigen::Vector3d::Unit(j))) / (2 * h);
      EXPECT_LT((spline.gradient(p) - fd).cwiseAbs().maxCoeff(), 1e-6);
      if (k == SplineKernel::DivergenceFree) {
        EXPECT_LT(std::abs(fd.trace()), 1e-6);
      }
    }
  }
}

// Three slices per orientation: every component is seen on six slices; both fits are close
// to the truth, the divergence-free one closer at the same width and smoothing.
TEST(EideaSpline, DenseStacksDivergenceFreeFitWithinHalfAMillimetre) {
  compare("3 x 3 slices", kThreeStacks, 0.0, 0.5, false, 0.8);
  compare("3 x 3 slices", kThreeStacks, 0.3, 1.0, false, 1.0);
}

// Two slices per orientation, 24-28 mm apart: between the slices the divergence-free prior
// carries the unmeasured structure, the component-wise fit cannot.
TEST(EideaSpline, SparseStacksDivergenceFreeFitBeatsComponentwiseFit) {
  const Stacks sparse = {{SliceOrientation::Sagittal, {-12, 12}}, {SliceOrientation::Coronal, {-14, 14}},
                         {SliceOrientation::Axial, {-12, 12}}};
  compare("3 x 2 slices", sparse, 0.0, 1.0, true, 0.8);
  compare("3 x 2 slices", sparse, 0.3, 1.0, true, 0.85);
}

TEST(EideaSpline, SurfaceSamplesImproveTheBoundaryLayer) {
  std::vector<ProjectedSample> samples = sliceSamples(0.0, 3);
  const FitErrors tagsOnly = errorsOf(VectorSpline(samples), 0.7, 1.0);
  // 3D samples on the ellipsoid surface (cine-MRI demons in E-IDEA), a 20 x 10 lattice.
  for (int i = 0; i < 20; ++i)
    for (int j = 1; j < 10; ++j) {
      const double phi = 2 * M_PI * i / 20, theta = M_PI * j / 10;
      const Eigen::Vector3d p(32 * std::sin(theta) * std::cos(phi), 22 * std::sin(theta) * std::sin(phi),
                              26 * std::cos(theta));
      addVectorSamples(samples, p, solenoidal(p));
    }
  const FitErrors withSurface = errorsOf(VectorSpline(samples), 0.7, 1.0);
  std::printf("E-IDEA boundary layer RMS: tags only %.3f mm, with surface samples %.3f mm\n", tagsOnly.rms,
              withSurface.rms);
  EXPECT_LT(withSurface.rms, 0.8 * tagsOnly.rms);
}

TEST(EideaSpline, BadSamplesAreInputErrors) {
  EXPECT_THROW(VectorSpline({}, VectorSplineOptions{}), InputError);
  std::vector<ProjectedSample> s(1);
  s[0].value = std::nan("");
  EXPECT_THROW(VectorSpline(s, VectorSplineOptions{}), InputError);
  s[0].value = 1;
  s[0].weight = 0;
  EXPECT_THROW(VectorSpline(s, VectorSplineOptions{}), InputError);
  s[0].weight = 1;
  VectorSplineOptions o;
  o.width = 0;
  EXPECT_THROW(VectorSpline(s, o), InputError);
  // The same functional twice without smoothing: singular.
  s.push_back(s[0]);
  o = VectorSplineOptions{};
  o.smoothing = 0;
  EXPECT_THROW(VectorSpline(s, o), NumericalError);
}

