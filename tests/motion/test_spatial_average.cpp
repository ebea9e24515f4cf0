// Sphere averaging of displacements: exact for affine fields (symmetric lattice stencil),
// noise variance divided by the number of voxels in the sphere, stencil sizes by counting.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "src/core/error.h"
#include "src/motion/spatial_average.h"
#include "tests/motion/motion_test_fields.h"

namespace orosim::motion {
namespace {

TEST(SpatialAverage, StencilHoldsTheLatticePointsInTheSphere) {
  // Isotropic 1 mm, r = 2: |n|^2 <= 4 -> 1 + 6 + 12 + 8 + 6 = 33 points (n in {0, +-e, +-e+-e',
  // +-e+-e'+-e'', +-2e}). At the seeds' 1.875 mm and 2 mm: the centre and its 6 neighbours.
  const auto f1 = DisplacementField::zeros({5, 5, 5}, testing::cubeAffine(5, 1.0), "1 mm");
  EXPECT_EQ(sphereStencil(f1, 2.0).size(), 33u);
  const auto f2 = DisplacementField::zeros({5, 5, 5}, testing::cubeAffine(5, 1.875), "1.875 mm");
  EXPECT_EQ(sphereStencil(f2, 2.0).size(), 7u);
  EXPECT_EQ(sphereStencil(f2, 1.0).size(), 1u);
  EXPECT_THROW(sphereStencil(f2, -1.0), InputError);
}

TEST(SpatialAverage, AnAffineFieldIsReproducedExactlyInTheInterior) {
  Mat3 B;
  B << 0.2, -0.1, 0.05, 0.0, 0.3, -0.2, 0.1, 0.1, -0.15;
  const Vec3 c(3, -1, 2);
  const Mat3 R = Eigen::AngleAxisd(0.3, Vec3(0, 1, 1).normalized()).toRotationMatrix();
  const DisplacementField u = DisplacementField::fromFunction(
      {16, 16, 16}, testing::cubeAffine(16, 1.0, Vec3::Zero(), R, Vec3(0.9, 1.1, 1.3)), "affine",
      [&](const Vec3& x) { return Vec3(B * x + c); });
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> q(-4, 4);
  double worst = 0;
  for (int s = 0; s < 100; ++s) {
    const Vec3 x(q(rng), q(rng), q(rng));
    int n = 0;
    worst = std::max(worst, (sphereAverage(u, x, 2.0, &n) - (B * x + c)).norm());
    EXPECT_EQ(std::size_t(n), sphereStencil(u, 2.0).size());
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(SpatialAverage, NoiseVarianceDropsByTheNumberOfVoxelsInTheSphere) {
  const int n = 30;
  DisplacementField u = DisplacementField::zeros({n, n, n}, testing::cubeAffine(n, 1.0), "noise");
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 0.5);
  forEachVoxel(u.dims(), [&](int i, int j, int k) { u.setVoxel(i, j, k, Vec3(g(rng), g(rng), g(rng))); });
  const DisplacementField a = sphereAverageField(u, 2.0);
  double v0 = 0, v1 = 0;
  long m = 0;
  forEachVoxel(u.dims(), [&](int i, int j, int k) {
    if (std::min({i, j, k}) < 2 || std::max({i, j, k}) > n - 3) return;
    v0 += u.voxel(i, j, k).squaredNorm();
    v1 += a.voxel(i, j, k).squaredNorm();
    ++m;
  });
  const double ratio = v1 / v0, N = double(sphereStencil(u, 2.0).size());
  std::printf("[ 2 mm sphere, 1 mm voxels ] variance ratio %.4f, 1/N = %.4f (N = %.0f)\n", ratio, 1 / N, N);
  EXPECT_NEAR(ratio * N, 1.0, 0.1);
}

TEST(SpatialAverage, BiasOnASmoothFieldIsTheStencilsSecondMoment) {
  // Taylor: mean over the stencil - u(p) = 1/(2N) sum_o o^T H o + O(h^4); for the 7-point
  // stencil of 1.875 mm voxels and r = 2 mm that is h^2/7 times the Laplacian.
  const double h = 1.875, k = 2 * M_PI / 30.0;  // wavelength 30 mm, tongue-sized
  auto u = [&](const Vec3& x) { return Vec3(3 * std::sin(k * x.x() + 0.2) * std::cos(k * x.y()), 2 * std::sin(k * x.z()), 0); };
  auto laplacian = [&](const Vec3& x) { return Vec3(-2 * k * k * 3 * std::sin(k * x.x() + 0.2) * std::cos(k * x.y()), -k * k * 2 * std::sin(k * x.z()), 0); };
  const DisplacementField f = DisplacementField::fromFunction({17, 17, 17}, testing::cubeAffine(17, h), "smooth", u);
  double worstRel = 0, largest = 0;
  forEachVoxel(f.dims(), [&](int i, int j, int kk) {
    if (std::min({i, j, kk}) < 2 || std::max({i, j, kk}) > 14) return;
    const Vec3 x = f.worldOf(i, j, kk);
    const Vec3 bias = sphereAverage(f, x, 2.0) - f.voxel(i, j, kk), expected = h * h / 7 * laplacian(x);
    largest = std::max(largest, bias.norm());
    worstRel = std::max(worstRel, (bias - expected).norm() / (h * h / 7 * 3 * 2 * k * k));
  });
  std::printf("[ 2 mm sphere, 1.875 mm voxels ] bias up to %.3f mm on a 3 mm, 30 mm-wavelength field; "
              "h^2/7 Laplacian matches it within %.1f %% of its maximum\n", largest, 100 * worstRel);
  EXPECT_LT(worstRel, 0.03);
}

TEST(SpatialAverage, SamplesOutsideTheGridAreLeftOut) {
  const DisplacementField u = DisplacementField::fromFunction({9, 9, 9}, testing::cubeAffine(9, 1.0), "ramp",
                                                              [](const Vec3& x) { return Vec3(x.x(), 0, 0); });
  // At the corner voxel (-4, -4, -4) only the stencil points with every n_a >= 0 are in the
  // grid: (0 0 0), 3 x e, 3 x (e + e'), (1 1 1) and 3 x 2e = 11 points, whose n_x sum to
  // 1 + 2 + 1 + 2 = 6: the mean is x + 6/11.
  int samples = 0;
  const Vec3 a = sphereAverage(u, Vec3(-4, -4, -4), 2.0, &samples);
  EXPECT_EQ(samples, 11);
  EXPECT_NEAR(a.x(), -4 + 6.0 / 11.0, 1e-6);
}

TEST(SpatialAverage, ARegionOfInterestKeepsOutsideVoxelsOut) {
  // Tissue for x < 0.5 mm carries u = (x, 0, 0); "air" beyond carries 100 mm of noise-like junk.
  const int n = 11;
  DisplacementField u = DisplacementField::zeros({n, n, n}, testing::cubeAffine(n, 1.0), "masked");
  core::Image roi = u.jacobianDeterminantImage();
  forEachVoxel(u.dims(), [&](int i, int j, int k) {
    const Vec3 x = u.worldOf(i, j, k);
    const bool tissue = x.x() < 0.5;
    roi.at(i, j, k) = tissue ? 1.f : 0.f;
    u.setVoxel(i, j, k, tissue ? Vec3(x.x(), 0, 0) : Vec3(100, -100, 100));
  });
  // At the last tissue voxel, x = 0, the 33-point stencil keeps the points with n_x <= 0:
  // 13 with n_x = 0, 9 with n_x = -1, 1 with n_x = -2, so 23 samples of mean x -11/23 mm.
  int samples = 0;
  const Vec3 a = sphereAverage(u, Vec3(0, 0, 0), 2.0, &samples, &roi);
  EXPECT_EQ(samples, 23);
  EXPECT_NEAR((a - Vec3(-11.0 / 23.0, 0, 0)).norm(), 0, 1e-6);
  // Off the lattice (x = -0.3): cells straddling the mask use only their tissue corners.
  const Vec3 b = sphereAverage(u, Vec3(-0.3, 0.2, 0.1), 2.0, nullptr, &roi);
  EXPECT_LT(std::abs(b.y()) + std::abs(b.z()), 1e-9);  // none of the air's -100 / 100
  EXPECT_LT(std::abs(b.x()), 2.3);
  EXPECT_THROW(sphereAverage(u, Vec3(4, 0, 0), 2.0, nullptr, &roi), InputError);
  const DisplacementField f = sphereAverageField(u, 2.0, &roi);
  EXPECT_EQ(f.voxel(10, 0, 0), u.voxel(10, 0, 0));  // outside the mask: unchanged
  EXPECT_NEAR(f.voxel(5, 5, 5).x(), -11.0 / 23.0, 1e-6);
}

}  // namespace
}  // namespace orosim::motion
