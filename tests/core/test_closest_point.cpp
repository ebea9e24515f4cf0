// The bounding-volume tree against a brute-force scan of every triangle.
#include <gtest/gtest.h>

#include <random>

#include "src/core/closest_point.h"

namespace orosim::core {
namespace {

TEST(TriangleTree, NearestPointAndFaceMatchBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  TriMesh soup;  // 500 random triangles in [-1, 1]^3, sides up to 0.2
  for (int f = 0; f < 500; ++f) {
    const Vec3 c(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k) soup.vertices.push_back(c + 0.1 * Vec3(u(rng), u(rng), u(rng)));
    soup.faces.push_back({3 * f, 3 * f + 1, 3 * f + 2});
  }
  const TriangleTree tree(soup);
  double worst = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec3 p(1.5 * u(rng), 1.5 * u(rng), 1.5 * u(rng));
    double best = 1e300;
    for (const auto& f : soup.faces)
      best = std::min(best, (closestPointOnTriangle(p, soup.vertices[f[0]], soup.vertices[f[1]], soup.vertices[f[2]]) - p).norm());
    const TriangleTree::Hit h = tree.nearest(p);
    ASSERT_GE(h.face, 0);
    const auto& f = soup.faces[h.face];
    // The reported face holds the reported point, which is at the brute-force distance.
    worst = std::max({worst, std::abs(h.distance - best),
                      (closestPointOnTriangle(p, soup.vertices[f[0]], soup.vertices[f[1]], soup.vertices[f[2]]) - h.point).norm()});
    EXPECT_NEAR(tree.distance(p), best, 1e-15);
  }
  std::printf("TriangleTree vs brute force: worst difference %.2e\n", worst);
  EXPECT_LT(worst, 1e-15);
  EXPECT_EQ(TriangleTree(TriMesh{}).nearest(Vec3::Zero()).face, -1);
}

}  // namespace
}  // namespace orosim::core
