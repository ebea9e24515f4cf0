// ICP + ASAP surface registration: a smooth random warp of the template tongue surface is
// recovered (symmetric surface distance and the vertex-wise error against the known warp),
// also from a noisy target; the similarity pre-alignment undoes a known similarity.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "icp_test_util.h"
#include "registration/icp_asap.h"
#include "registration/surface_distance.h"
#include "src/core/error.h"

namespace orosim::registration {
namespace {

using core::Vec3;
using testing::GaussianWarp;

core::TriMesh tongueSurfaceMm() { return testing::tongueMm().boundarySurface(); }

void printHistory(const IcpAsapResult& r) {
  for (const IcpIteration& it : r.history)
    std::printf("  level %d wASAP %-5g pairs %d+%d rejected %d/%d mean fwd %.4f bwd %.4f max move %.4f\n", it.level, it.wAsap,
                it.pairs.forward, it.pairs.backward, it.pairs.rejectedDistance, it.pairs.rejectedNormal,
                it.pairs.meanForward, it.pairs.meanBackward, it.maxMove);
}

TEST(IcpAsap, RecoversSmoothWarpOfTemplateTongue) {
  const core::TriMesh tmpl = tongueSurfaceMm();
  const GaussianWarp warp(tmpl.vertices, 8, 20.0, 3.0, 11);
  const core::TriMesh target = warp(tmpl);
  const double before = surfaceDistance(tmpl, target).symmetricMean;
  const IcpAsapResult r = registerIcpAsap(tmpl, target);
  printHistory(r);
  const SurfaceDistanceStats after = surfaceDistance(r.surface, target);
  double vertexErr = 0, vertexMax = 0;
  for (std::size_t i = 0; i < tmpl.vertices.size(); ++i) {
    const double e = (r.surface.vertices[i] - warp(tmpl.vertices[i])).norm();
    vertexErr += e, vertexMax = std::max(vertexMax, e);
  }
  vertexErr /= static_cast<double>(tmpl.vertices.size());
  std::printf("warp 3.0 mm mean: %zu vertices, symmetric distance %.3f -> %.4f mm (max %.3f), vertex error vs warp %.3f mm (max %.3f)\n",
              tmpl.vertices.size(), before, after.symmetricMean, after.max, vertexErr, vertexMax);
  EXPECT_LT(after.symmetricMean, 0.3);
  EXPECT_LT(vertexErr, 1.0);
}

TEST(IcpAsap, NoisyTargetWithinOneMillimetre) {
  const core::TriMesh tmpl = tongueSurfaceMm();
  const GaussianWarp warp(tmpl.vertices, 8, 20.0, 3.0, 23);
  const core::TriMesh clean = warp(tmpl);
  core::TriMesh noisy = clean;
  std::mt19937 rng(5);
  std::normal_distribution<double> nd(0, 0.3);  // 0.3 mm per coordinate
  for (Vec3& v : noisy.vertices) v += Vec3(nd(rng), nd(rng), nd(rng));
  const IcpAsapResult r = registerIcpAsap(tmpl, noisy);
  const double toClean = surfaceDistance(r.surface, clean).symmetricMean;
  const double toNoisy = surfaceDistance(r.surface, noisy).symmetricMean;
  const double noiseLevel = surfaceDistance(noisy, clean).symmetricMean;
  std::printf("0.3 mm noise: noisy target %.3f mm from the clean one; registered surface %.3f mm from the clean target, %.3f mm from the noisy one\n",
              noiseLevel, toClean, toNoisy);
  EXPECT_LT(toClean, 1.0);
  EXPECT_LT(toClean, noiseLevel);  // the regulariser does not follow the noise
}

TEST(SimilarityIcp, UndoesKnownSimilarity) {
  const core::TriMesh tmpl = tongueSurfaceMm();
  Similarity T;
  T.R = Eigen::AngleAxisd(0.6, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  T.s = 1.15;
  T.t = Vec3(12, -7, 30);
  const core::TriMesh target = transformed(tmpl, T);
  const SimilarityIcpResult r = alignSimilarity(tmpl, target);
  const double angle = Eigen::AngleAxisd(r.transform.R * T.R.transpose()).angle() * 180 / M_PI;
  std::printf("similarity ICP (principal axes start): %d iterations, rotation error %.2e deg, scale %.8f (true 1.15), "
              "translation error %.2e mm, mean distance %.2e mm\n",
              r.iterations, angle, r.transform.s, (r.transform.t - T.t).norm(), r.meanDistance);
  EXPECT_LT(angle, 1e-3);
  EXPECT_NEAR(r.transform.s, 1.15, 1e-6);
  EXPECT_LT((r.transform.t - T.t).norm(), 1e-3);
}

TEST(IcpAsap, RejectsBadOptions) {
  const core::TriMesh tmpl = tongueSurfaceMm();
  IcpAsapOptions o;
  o.asapSchedule = {1, 0};
  EXPECT_THROW(registerIcpAsap(tmpl, tmpl, o), InputError);
  o.asapSchedule.clear();
  EXPECT_THROW(registerIcpAsap(tmpl, tmpl, o), InputError);
  EXPECT_THROW(registerIcpAsap(tmpl, core::TriMesh{}), InputError);
}

}  // namespace
}  // namespace orosim::registration
