// Successive displacements u_{n->n+1} = u_{n->1} + u_{1->n+1}(x + u_{n->1}): chaining them
// from TF1 reproduces u_{1->n}, with an error that is trilinear interpolation's (O(h^2)).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "src/motion/successive_displacements.h"
#include "tests/motion/motion_test_fields.h"

namespace orosim::motion {
namespace {

// u_{1->n}(x) = s_n w(x) + t_n: the motion of TF n relative to TF1.
struct FrameField {
  double s;
  Vec3 t;
  testing::SmoothField w;
  Vec3 operator()(const Vec3& x) const { return s * w(x) + t; }
};

std::vector<FrameField> frames() {
  const double s[] = {0.3, 0.55, 0.8, 1.0};
  std::vector<FrameField> f;
  for (int n = 0; n < 4; ++n) {
    FrameField g{s[n], Vec3(0.5 * n, -0.3 * n, 0.2 * n), {}};
    g.w.translation.setZero();
    g.w.scale = 0.5 / g.w.unitMaxGradientNorm(16);  // ||grad u_{1->5}|| <= 0.5
    f.push_back(g);
  }
  return f;
}

struct ChainError {
  double vsInterpolated = 0, vsAnalytic = 0;
};

ChainError chainError(double h) {
  const int n = int(std::lround(32 / h)) + 1;
  const std::vector<FrameField> truth = frames();
  std::vector<DisplacementField> fromTf1;
  for (const FrameField& f : truth) fromTf1.push_back(testing::sampleField(n, h, f));
  std::vector<InversionReport> reps;
  const std::vector<DisplacementField> steps = successiveDisplacements(fromTf1, {}, &reps);
  EXPECT_EQ(steps.size(), fromTf1.size());
  EXPECT_EQ(reps.size(), fromTf1.size() - 1);
  for (const InversionReport& r : reps) EXPECT_EQ(r.newtonVoxels, 0u);
  ChainError e;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> q(-8, 8);
  for (int s = 0; s < 300; ++s) {
    const Vec3 x0(q(rng), q(rng), q(rng));
    Vec3 x = x0;
    for (std::size_t m = 0; m < steps.size(); ++m) {
      x += steps[m](x);  // TF m+1 -> TF m+2
      e.vsInterpolated = std::max(e.vsInterpolated, (x - (x0 + fromTf1[m](x0))).norm());
      e.vsAnalytic = std::max(e.vsAnalytic, (x - (x0 + truth[m](x0))).norm());
    }
  }
  return e;
}

TEST(SuccessiveDisplacements, ChainingThemReproducesTheFieldsFromTf1) {
  const ChainError coarse = chainError(2.0), fine = chainError(1.0);
  std::printf("[ chain of successive displacements, TF1 -> TF5 ] max error vs interpolated u(1->n): %.4f mm at "
              "h = 2, %.4f mm at h = 1 (ratio %.2f); vs analytic: %.4f, %.4f (ratio %.2f)\n",
              coarse.vsInterpolated, fine.vsInterpolated, coarse.vsInterpolated / fine.vsInterpolated,
              coarse.vsAnalytic, fine.vsAnalytic, coarse.vsAnalytic / fine.vsAnalytic);
  // Four chained steps (three inversions, four interpolations) on a 16 mm-amplitude-scale
  // field of wavelength 24 mm: a few hundredths of a mm at 1 mm spacing.
  EXPECT_LT(fine.vsInterpolated, 0.04);
  EXPECT_LT(fine.vsAnalytic, 0.05);
  // Second order: halving the spacing divides the error by about 4.
  EXPECT_GT(coarse.vsAnalytic / fine.vsAnalytic, 3.0);
  EXPECT_LT(coarse.vsAnalytic / fine.vsAnalytic, 5.0);
}

TEST(SuccessiveDisplacements, ComposeAddsTranslationsAndAffineMapsExactly) {
  // a(x) = A x + p, b(x) = B x + q: c(x) = a(x) + B (x + a(x)) + q, affine, so exact.
  Mat3 A, B;
  A << 0.1, 0.02, 0, -0.05, 0.2, 0.01, 0, 0.03, -0.1;
  B << -0.1, 0, 0.04, 0.02, 0.1, 0, 0.01, 0, 0.05;
  const Vec3 p(1, 2, -1), q(-0.5, 0.3, 0.7);
  const Eigen::Matrix4d aff = testing::cubeAffine(9, 1.0);
  const DisplacementField a =
      DisplacementField::fromFunction({9, 9, 9}, aff, "a", [&](const Vec3& x) { return Vec3(A * x + p); });
  const DisplacementField b =
      DisplacementField::fromFunction({9, 9, 9}, aff, "b", [&](const Vec3& x) { return Vec3(B * x + q); });
  const DisplacementField c = composeDisplacements(a, b, "c");
  double worst = 0;
  forEachVoxel(c.dims(), [&](int i, int j, int k) {
    const Vec3 x = c.worldOf(i, j, k), ax = A * x + p;
    if (!b.contains(x + ax)) return;  // outside, b is edge-clamped
    worst = std::max(worst, (c.voxel(i, j, k) - (ax + B * (x + ax) + q)).norm());
  });
  EXPECT_LT(worst, 1e-5);
}

}  // namespace
}  // namespace orosim::motion
