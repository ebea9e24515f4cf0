// DisplacementField: trilinear interpolation (exact for affine fields on a rotated,
// anisotropic grid), its gradient against finite differences, the outside-grid policies,
// the per-voxel Jacobian determinant against the analytic one and the NIfTI round trip.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <filesystem>
#include <cstdio>
#include <random>

#include "src/core/error.h"
#include "tests/motion/motion_test_fields.h"

namespace orosim::motion {
namespace {

using testing::cubeAffine;

Mat3 someRotation() { return Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix(); }

TEST(DisplacementField, TrilinearReproducesAnAffineFieldOnARotatedAnisotropicGrid) {
  Mat3 B;
  B << 0.1, -0.2, 0.05, 0.3, 0.0, -0.1, 0.02, 0.15, -0.25;
  const Vec3 c(1.5, -2, 0.5);
  auto u = [&](const Vec3& x) { return Vec3(B * x + c); };
  const DisplacementField f = DisplacementField::fromFunction(
      {12, 9, 10}, cubeAffine(10, 1.5, Vec3(3, -1, 2), someRotation(), Vec3(1.0, 1.3, 0.8)), "affine", u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> q(0.0, 1.0);
  double worst = 0, worstG = 0;
  for (int s = 0; s < 200; ++s) {
    const Vec3 idx(q(rng) * 11, q(rng) * 8, q(rng) * 9);
    const Vec3 x = f.worldOf(0, 0, 0) + f.indexToWorld() * idx;
    EXPECT_LT((f.indexOf(x) - idx).norm(), 1e-12);
    Mat3 G;
    const Vec3 v = f.sample(x, &G);
    worst = std::max(worst, (v - u(x)).norm());
    worstG = std::max(worstG, (G - B).norm());
  }
  // Values are stored as float32: about 1e-7 relative.
  EXPECT_LT(worst, 5e-6);
  EXPECT_LT(worstG, 5e-6);
  // Central differences are exact for an affine field too, so is det(I + B).
  EXPECT_NEAR(f.jacobianDeterminant(0, 4, 9), (Mat3::Identity() + B).determinant(), 1e-5);
  EXPECT_NEAR(f.jacobianDeterminant(5, 4, 3), (Mat3::Identity() + B).determinant(), 1e-5);
}

TEST(DisplacementField, GradientMatchesFiniteDifferencesOfTheInterpolant) {
  testing::SmoothField a;
  const DisplacementField f = testing::sampleField(16, 1.25, a, someRotation());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> q(-7.0, 7.0);
  double worst = 0;
  for (int s = 0; s < 100; ++s) {
    const Vec3 x(q(rng), q(rng), q(rng));
    Mat3 G;
    f.sample(x, &G);
    Mat3 Gfd;
    const double e = 1e-6;
    for (int d = 0; d < 3; ++d) {
      const Vec3 dx = Vec3::Unit(d) * e;
      Gfd.col(d) = (f(x + dx) - f(x - dx)) / (2 * e);
    }
    worst = std::max(worst, (G - Gfd).norm() / G.norm());
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(DisplacementField, EdgePolicyClampsAndThrowPolicyNamesTheField) {
  auto u = [](const Vec3& x) { return Vec3(x.x(), 2 * x.y(), -x.z()); };
  DisplacementField f = DisplacementField::fromFunction({5, 5, 5}, cubeAffine(5, 1.0), "edge test", u);
  // Grid spans [-2, 2]^3; (5, 0.5, -9) clamps to (2, 0.5, -2) with zero x and z derivatives.
  Mat3 G;
  const Vec3 v = f.sample(Vec3(5, 0.5, -9), &G);
  EXPECT_NEAR((v - Vec3(2, 1, 2)).norm(), 0, 1e-6);
  EXPECT_NEAR(G.col(0).norm() + G.col(2).norm(), 0, 1e-12);
  EXPECT_NEAR(G(1, 1), 2, 1e-6);
  EXPECT_FALSE(f.contains(Vec3(5, 0.5, -9)));
  EXPECT_TRUE(f.contains(Vec3(2, -2, 0)));
  f.setOutsidePolicy(OutsidePolicy::Throw);
  EXPECT_NO_THROW(f(Vec3(2, -2, 0)));
  try {
    f(Vec3(2.5, 0, 0));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("edge test: point (2.5 0 0) mm is outside the grid"), std::string::npos)
        << e.what();
  }
}

TEST(DisplacementField, VoxelJacobianDeterminantConvergesToTheAnalyticOne) {
  testing::SmoothField a;
  a.scale = 2.0;
  double err[2];
  for (int r = 0; r < 2; ++r) {
    const double h = r == 0 ? 2.0 : 1.0;
    const int n = int(std::lround(24 / h)) + 1;
    const DisplacementField f = testing::sampleField(n, h, a);
    const core::Image J = f.jacobianDeterminantImage();
    err[r] = 0;
    forEachVoxel(f.dims(), [&](int i, int j, int k) {
      if (std::min({i, j, k}) == 0 || std::max({i, j, k}) == n - 1) return;  // one-sided there
      const double exact = (Mat3::Identity() + a.gradient(f.worldOf(i, j, k))).determinant();
      err[r] = std::max(err[r], std::abs(J.at(i, j, k) - exact));
    });
  }
  // Central differences: O(h^2), so 4x smaller at half the spacing.
  std::printf("[ det(I + grad u) ] max error %.4f at h = 2 mm, %.4f at h = 1 mm (ratio %.2f)\n", err[0], err[1],
              err[0] / err[1]);
  EXPECT_LT(err[1], 0.05);
  EXPECT_NEAR(err[0] / err[1], 4.0, 0.6);
}

TEST(DisplacementField, RefusesBadImagesAndRoundTripsThroughNifti) {
  core::Image img;
  img.dims = {4, 4, 4};
  img.ncomp = 1;
  img.data.assign(64, 0.f);
  EXPECT_THROW(DisplacementField(img, "scalar"), InputError);
  img.ncomp = 3;
  img.data.assign(192, 0.f);
  img.affine(1, 1) = 0;
  EXPECT_THROW(DisplacementField(img, "singular"), InputError);

  testing::SmoothField a;
  const DisplacementField f = testing::sampleField(6, 1.5, a, someRotation());
  const std::string path = (std::filesystem::temp_directory_path() / "orosim_motion_field.nii.gz").string();
  f.write(path);
  const DisplacementField g = DisplacementField::read(path);
  std::filesystem::remove(path);
  EXPECT_LT((g.image().affine - f.image().affine).norm(), 1e-5);
  double worst = 0;
  forEachVoxel(f.dims(), [&](int i, int j, int k) { worst = std::max(worst, (g.voxel(i, j, k) - f.voxel(i, j, k)).norm()); });
  EXPECT_EQ(worst, 0.0);
}

}  // namespace
}  // namespace orosim::motion
