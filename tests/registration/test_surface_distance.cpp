// Point-to-surface distances: the tree search (near and 150 mm away) against a brute-force
// scan of every triangle, the point-triangle primitive against dense sampling of the
// triangle, and a sphere against its analytic distance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "registration/surface_distance.h"
#include "src/core/implicit_surface.h"

using namespace orosim;
using namespace orosim::registration;
using core::Vec3;

TEST(SurfaceDistance, ClosestPointOnTriangleAgainstDenseSampling) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng)), p(u(rng), u(rng), u(rng));
    const double d = (closestPointOnTriangle(p, a, b, c) - p).norm();
    double dmin = 1e300;
    const int n = 300;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) dmin = std::min(dmin, (a + (b - a) * i / n + (c - a) * j / n - p).norm());
    EXPECT_LE(d, dmin + 1e-12);  // never farther than any sample
    worst = std::max(worst, dmin - d);
  }
  std::printf("200 random triangles: sampled minimum exceeds the closest point by at most %.2e\n", worst);
  EXPECT_LT(worst, 0.05);  // sample spacing about 4/300
}

TEST(SurfaceDistance, TreeSearchEqualsBruteForceNearAndFarAndSphereIsAnalytic) {
  const double R = 10;
  const core::TriMesh sphere = core::meshImplicit([&](const Vec3& p) { return p.norm() - R; }, Vec3::Constant(-R),
                                                  Vec3::Constant(R), 0.8);
  const SurfaceDistance sd(sphere);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-25, 25);
  double worstTree = 0, worstSphere = 0;
  for (int k = 0; k < 400; ++k) {
    Vec3 p(u(rng), u(rng), u(rng));
    if (k >= 300) p = 150 * p.normalized();  // far: a surface in other axes
    double brute = 1e300;
    for (const auto& f : sphere.faces)
      brute = std::min(brute, (closestPointOnTriangle(p, sphere.vertices[f[0]], sphere.vertices[f[1]], sphere.vertices[f[2]]) - p).norm());
    worstTree = std::max(worstTree, std::abs(sd.distance(p) - brute));
    worstSphere = std::max(worstSphere, std::abs(sd.distance(p) - std::abs(p.norm() - R)));
  }
  std::printf("sphere R = 10 (%zu faces, h = 0.8): |tree - brute force| <= %.1e, |distance - ||p| - R|| <= %.3f\n",
              sphere.faces.size(), worstTree, worstSphere);
  EXPECT_LT(worstTree, 1e-12);
  EXPECT_LT(worstSphere, 0.05);  // chord error of the tessellation, about h^2 / (8 R)
  // Two concentric spheres 1 apart: the symmetric mean distance is 1.
  core::TriMesh bigger = sphere;
  bigger.scale(1.1);
  const SurfaceDistanceStats s = surfaceDistance(sphere, bigger);
  std::printf("spheres R = 10 and 11: symmetric mean %.4f, max %.4f\n", s.symmetricMean, s.max);
  EXPECT_NEAR(s.symmetricMean, 1.0, 0.05);
}
