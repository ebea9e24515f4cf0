// Inversion of displacement fields: the fixed point (Chen et al. 2008) on contractions, the
// Newton fallback on steep fields, refusal of folding fields; residuals against the
// interpolated field and errors against the analytic inverse of the sampled function.
#include <gtest/gtest.h>

#include <cstdio>

#include "src/core/error.h"
#include "src/motion/field_inversion.h"
#include "tests/motion/motion_test_fields.h"

namespace orosim::motion {
namespace {

using testing::SmoothField;

constexpr int kN = 33;       // 32 mm cube
constexpr double kH = 1.0;   // mm
constexpr double kInner = 8; // mm: points whose inverse stays well inside the grid

// max |v(x) - v_exact(x)| over the voxels within kInner of the centre.
template <class F>
double errorAgainstAnalytic(const DisplacementField& v, const F& u) {
  double worst = 0;
  forEachVoxel(v.dims(), [&](int i, int j, int k) {
    const Vec3 x = v.worldOf(i, j, k);
    if (x.cwiseAbs().maxCoeff() > kInner) return;
    worst = std::max(worst, (v.voxel(i, j, k) - testing::analyticInverse(u, x)).norm());
  });
  return worst;
}

SmoothField scaledTo(double gradientNorm) {
  SmoothField a;
  a.scale = gradientNorm / a.unitMaxGradientNorm(16);
  return a;
}

TEST(FieldInversion, FixedPointInvertsContractionsInUnder20Iterations) {
  const SmoothField a = scaledTo(0.5);
  const DisplacementField u = testing::sampleField(kN, kH, a);
  EXPECT_LE(u.maxGradientNorm(), 0.5 + 1e-3);
  InversionReport rep;
  const DisplacementField v = invertField(u, {}, &rep);
  std::printf("[ fixed point, |grad u| <= 0.5 ] max %d, mean %.2f iterations; Newton voxels %zu; "
              "max residual %.2e voxel; min det %.3f\n",
              rep.maxFixedPointIterations, rep.meanFixedPointIterations, rep.newtonVoxels, rep.maxResidualVoxels,
              rep.minJacobian);
  EXPECT_EQ(rep.newtonVoxels, 0u);
  EXPECT_EQ(rep.fixedPointVoxels, std::size_t(kN * kN * kN));
  EXPECT_LT(rep.maxFixedPointIterations, 20);
  // u o u^-1 = identity at the voxels: x + v + u(x + v) - x, u interpolated.
  double worst = 0;
  forEachVoxel(u.dims(), [&](int i, int j, int k) {
    const Vec3 x = u.worldOf(i, j, k);
    const Vec3 vx = v.voxel(i, j, k);
    worst = std::max(worst, (vx + u(x + vx)).norm());
  });
  EXPECT_LT(worst / kH, 1e-3);
  // Against the exact inverse of the sampled analytic function: trilinear interpolation
  // error of u, about h^2/8 |u''| (here |u''| <= 1.5 scale k^2 ~ 0.1 mm^-1).
  const double e = errorAgainstAnalytic(v, a);
  std::printf("[ fixed point ] |v - v_exact| max %.4f mm at h = %.1f mm\n", e, kH);
  EXPECT_LT(e, 0.03);
}

TEST(FieldInversion, NewtonTakesOverWhereTheFixedPointIsTooSlow) {
  const SmoothField a = scaledTo(0.9);
  const DisplacementField u = testing::sampleField(kN, kH, a);
  InversionReport rep;
  const DisplacementField v = invertField(u, {}, &rep);
  std::printf("[ |grad u| <= 0.9 ] fixed point %zu voxels (max %d it), Newton %zu voxels (max %d it); "
              "max residual %.2e voxel; min det %.3f\n",
              rep.fixedPointVoxels, rep.maxFixedPointIterations, rep.newtonVoxels, rep.maxNewtonIterations,
              rep.maxResidualVoxels, rep.minJacobian);
  EXPECT_GT(rep.newtonVoxels, 0u);
  EXPECT_LT(rep.maxResidualVoxels, 1e-3);
  EXPECT_LE(rep.maxNewtonIterations, 10);
  // The inverse is steeper where det(I + grad u) is small (0.02): its interpolation error
  // grows accordingly.
  EXPECT_LT(errorAgainstAnalytic(v, a), 0.1);
}

// u_x = A (sin kx + 0.3 sin 2kx): du_x/dx from -0.81 to +1.6 (A k = 1). The fixed point
// diverges where the slope exceeds 1, yet det = 1 + du_x/dx >= 0.19 and the map is invertible.
struct Stretch {
  double A = 1 / (2 * M_PI / 24.0), k = 2 * M_PI / 24.0;
  Vec3 operator()(const Vec3& x) const {
    return {A * (std::sin(k * x.x()) + 0.3 * std::sin(2 * k * x.x())), 0.5 * std::sin(k * x.z()), 0};
  }
  Mat3 gradient(const Vec3& x) const {
    Mat3 G = Mat3::Zero();
    G(0, 0) = A * k * (std::cos(k * x.x()) + 0.6 * std::cos(2 * k * x.x()));
    G(1, 2) = 0.5 * k * std::cos(k * x.z());
    return G;
  }
};

TEST(FieldInversion, NewtonInvertsWhereTheFixedPointDiverges) {
  const Stretch s;
  const DisplacementField u = testing::sampleField(kN, kH, s);
  InversionReport rep;
  const DisplacementField v = invertField(u, {}, &rep);
  std::printf("[ slope up to 1.6 ] Newton %zu of %zu voxels (max %d it); max residual %.2e voxel\n", rep.newtonVoxels,
              rep.voxels, rep.maxNewtonIterations, rep.maxResidualVoxels);
  EXPECT_GT(u.maxGradientNorm(), 1.5);
  EXPECT_GT(rep.newtonVoxels, 0u);
  EXPECT_LT(rep.maxResidualVoxels, 1e-3);
  EXPECT_LT(errorAgainstAnalytic(v, s), 0.1);
}

TEST(FieldInversion, AFoldingFieldIsRefusedNamingTheVoxel) {
  // u_x = A sin(kx) with A k = 1.5: det = 1 + 1.5 cos(kx) < 0 around kx = pi (x = +-12 mm).
  const double k = 2 * M_PI / 24.0;
  const DisplacementField u = DisplacementField::fromFunction(
      {kN, 5, 5}, testing::cubeAffine(kN, kH), "T(1->7)", [&](const Vec3& x) { return Vec3(1.5 / k * std::sin(k * x.x()), 0, 0); });
  try {
    invertField(u);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("T(1->7): the map x -> x + u(x) folds (Jacobian determinant -0.48"), std::string::npos) << m;
    // x = -12 or +12 mm: central differences give 1 - 1.5 cos(kx) sin(k h) / (k h) = -0.483.
    EXPECT_TRUE(m.find("at voxel (4 ") != std::string::npos || m.find("at voxel (28 ") != std::string::npos) << m;
  }
  // A region of interest away from the fold (|x| < 6 mm) is inverted.
  core::Image roi = u.jacobianDeterminantImage();
  forEachVoxel(u.dims(), [&](int i, int j, int k) { roi.at(i, j, k) = std::abs(u.worldOf(i, j, k).x()) < 6 ? 1.f : 0.f; });
  InversionOptions o;
  o.roi = &roi;
  InversionReport rep;
  EXPECT_NO_THROW(invertField(u, o, &rep));
  EXPECT_GT(rep.minJacobian, 0.0);
}

TEST(FieldInversion, InverseOfTheInverseIsTheField) {
  const SmoothField a = scaledTo(0.4);
  const DisplacementField u = testing::sampleField(kN, kH, a);
  const DisplacementField back = invertField(invertField(u));
  double worst = 0;
  forEachVoxel(u.dims(), [&](int i, int j, int k) {
    if (u.worldOf(i, j, k).cwiseAbs().maxCoeff() > kInner) return;
    worst = std::max(worst, (back.voxel(i, j, k) - u.voxel(i, j, k)).norm());
  });
  std::printf("[ (u^-1)^-1 ] max |(u^-1)^-1 - u| %.4f mm (two interpolations)\n", worst);
  EXPECT_LT(worst, 0.05);
}

}  // namespace
}  // namespace orosim::motion
