// ASAP deformation against closed forms: Umeyama recovers a known similarity; a similarity
// image of the rest surface costs zero ASAP energy (and (s - 1)^2 sum w |e|^2 as ARAP); a
// solve constrained to that image reproduces it.
#include <gtest/gtest.h>

#include <cstdio>

#include "icp_test_util.h"
#include "registration/asap_deformation.h"
#include "src/core/error.h"

namespace orosim::registration {
namespace {

using core::Vec3;

Similarity knownSimilarity() {
  Similarity T;
  T.R = Eigen::AngleAxisd(1.1, Vec3(1, 2, -0.5).normalized()).toRotationMatrix();
  T.s = 0.8;
  T.t = Vec3(-3, 4, 9);
  return T;
}

core::TriMesh surfaceMm() { return testing::tongueMm().boundarySurface(); }

TEST(AsapDeformation, FitSimilarityRecoversKnownTransform) {
  const core::TriMesh m = surfaceMm();
  const Similarity T = knownSimilarity();
  std::vector<Vec3> q;
  for (const Vec3& p : m.vertices) q.push_back(T(p));
  const Similarity F = fitSimilarity(m.vertices, q);
  std::printf("Umeyama: |R - R0| %.2e, s - s0 %.2e, |t - t0| %.2e mm\n", (F.R - T.R).norm(), F.s - T.s, (F.t - T.t).norm());
  EXPECT_LT((F.R - T.R).norm(), 1e-12);
  EXPECT_NEAR(F.s, T.s, 1e-12);
  EXPECT_LT((F.t - T.t).norm(), 1e-10);
  EXPECT_THROW(fitSimilarity({Vec3::Zero()}, {Vec3::Zero()}), InputError);
}

TEST(AsapDeformation, SimilarityCostsNothingAndArapPaysForScale) {
  const core::TriMesh m = surfaceMm();
  const Similarity T = knownSimilarity();
  std::vector<Vec3> x;
  for (const Vec3& p : m.vertices) x.push_back(T(p));
  for (EdgeWeights w : {EdgeWeights::Uniform, EdgeWeights::Cotangent}) {
    const AsapDeformation asap(m, w);
    std::vector<double> s;
    const double E = asap.energy(x, true, &s);
    // ARAP of x = s R p: every edge residual is (s - 1) R e, so E = (s - 1)^2 sum w |e|^2; the
    // weighted sum of squared edges is the ARAP energy of the rest surface scaled by 2.
    std::vector<Vec3> doubled;
    for (const Vec3& p : m.vertices) doubled.push_back(2 * p);
    const double sumWe2 = asap.energy(doubled, false);
    const double arap = asap.energy(x, false);
    std::printf("%s weights: ASAP energy %.2e, scales in [%.12f, %.12f]; ARAP %.6f vs (s-1)^2 sum w|e|^2 = %.6f mm^2\n",
                w == EdgeWeights::Uniform ? "uniform" : "cotangent", E, *std::min_element(s.begin(), s.end()),
                *std::max_element(s.begin(), s.end()), arap, (T.s - 1) * (T.s - 1) * sumWe2);
    EXPECT_LT(E, 1e-18 * sumWe2);
    EXPECT_NEAR(*std::min_element(s.begin(), s.end()), T.s, 1e-12);
    EXPECT_NEAR(*std::max_element(s.begin(), s.end()), T.s, 1e-12);
    EXPECT_NEAR(arap, (T.s - 1) * (T.s - 1) * sumWe2, 1e-9 * sumWe2);
  }
}

TEST(AsapDeformation, ConstrainedSolveReproducesSimilarityImage) {
  const core::TriMesh m = surfaceMm();
  const Similarity T = knownSimilarity();
  const AsapDeformation asap(m);
  std::vector<SurfaceConstraint> c;
  for (std::size_t i = 0; i < m.vertices.size(); i += 7) {
    SurfaceConstraint k;
    k.v = {static_cast<int>(i), static_cast<int>(i), static_cast<int>(i)};
    k.target = T(m.vertices[i]);
    c.push_back(k);
  }
  AsapSolveOptions o;
  o.pointToPoint = 1;
  o.localGlobalIterations = 60;
  const std::vector<Vec3> x = asap.solve(m.vertices, c, o);
  double err = 0;
  for (std::size_t i = 0; i < x.size(); ++i) err = std::max(err, (x[i] - T(m.vertices[i])).norm());
  std::printf("1/7 of the vertices pinned to a similarity image (0.8x, 63 deg): max vertex error after 60 local/global rounds %.2e mm\n", err);
  EXPECT_LT(err, 1e-3);
  EXPECT_THROW(asap.solve(m.vertices, {}, o), NumericalError);
}

}  // namespace
}  // namespace orosim::registration
