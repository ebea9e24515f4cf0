// Anatomy transfer (E2) and the point transfer on their own, against exact answers: a
// translation of the targets moves every vertex of the subgroup (followers included) by that
// translation; with wSmooth = 0 a similarity is reproduced everywhere (EShape allows local
// similarities); followers move with their neighbours through the links; the moving-least-
// squares point transfer and the element deformation gradients are exact for affine maps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "icp_test_util.h"
#include "registration/anatomy_transfer.h"
#include "registration/functionality_transfer.h"
#include "speaker_test_util.h"
#include "src/core/error.h"

namespace orosim::registration {
namespace {

using core::Vec3;
using Eigen::Matrix3d;

// The template tongue (FE, mm) with its boundary as correspondences, the palate a follower.
std::vector<TransferPart> tongueAndPalate(const std::function<Vec3(const Vec3&)>& map) {
  core::VolumeMesh tongue = testing::tongueMm();
  const core::TriMesh palate = testing::entitySurface(testing::checkedInTemplate(), "palate");
  TransferPart t = TransferPart::fromVolume("tongue", tongue);
  const core::TriMesh b = tongue.boundarySurface();
  const std::vector<int> ids = boundaryNodeIds(tongue, b);
  for (int n : ids) t.corrVertex.push_back(n), t.corrTarget.push_back(map(tongue.nodes[n]));
  return {t, TransferPart::fromSurface("palate", palate)};
}

double maxError(const AnatomyTransferResult& r, const std::vector<TransferPart>& parts,
                const std::function<Vec3(const Vec3&)>& map, std::size_t part) {
  double e = 0;
  for (std::size_t i = 0; i < parts[part].rest.size(); ++i) e = std::max(e, (r.deformed[part][i] - map(parts[part].rest[i])).norm());
  return e;
}

TEST(AnatomyTransfer, TranslationMovesEveryVertexFollowersIncluded) {
  const auto map = [](const Vec3& p) { return Vec3(p + Vec3(3, -2, 5)); };
  const std::vector<TransferPart> parts = tongueAndPalate(map);
  const AnatomyTransferResult r = transferAnatomy(parts);
  std::printf("  translation: %d links, %d iterations; max error tongue %.2e mm, palate (follower) %.2e mm\n", r.links,
              r.iterations, maxError(r, parts, map, 0), maxError(r, parts, map, 1));
  EXPECT_GT(r.links, 0);
  EXPECT_LT(maxError(r, parts, map, 0), 1e-8);
  EXPECT_LT(maxError(r, parts, map, 1), 1e-8);
}

TEST(AnatomyTransfer, SimilarityIsReproducedWithoutTheSmoothTerm) {
  const Matrix3d R = Eigen::AngleAxisd(0.2, Vec3(0.3, 1, 0.2).normalized()).toRotationMatrix();
  const auto map = [&](const Vec3& p) { return Vec3(1.1 * (R * p) + Vec3(1, 2, 3)); };
  const std::vector<TransferPart> parts = tongueAndPalate(map);
  AnatomyTransferOptions o;
  o.wSmooth = 0;
  o.maxIterations = 60;
  o.tolerance = 1e-10;
  const AnatomyTransferResult r = transferAnatomy(parts, o);
  std::printf("  similarity (11.5 deg, x1.1), wSmooth 0: %d iterations, max error tongue %.2e mm, palate %.2e mm; prior scale %.6f\n",
              r.iterations, maxError(r, parts, map, 0), maxError(r, parts, map, 1), r.prior.s);
  EXPECT_NEAR(r.prior.s, 1.1, 1e-9);
  EXPECT_LT(maxError(r, parts, map, 0), 1e-6);
  EXPECT_LT(maxError(r, parts, map, 1), 1e-6);
  // The energy never rises over the local/global iterations.
  for (std::size_t k = 1; k < r.energy.size(); ++k) EXPECT_LE(r.energy[k], r.energy[k - 1] * (1 + 1e-9) + 1e-12);
}

TEST(AnatomyTransfer, AFollowerFollowsItsNeighbourThroughTheLinks) {
  // A smooth bump (sigma 20 mm, 4 mm) moves the tongue's front. The palate has no target:
  // without links it gets the subgroup's best similarity only; with links it follows the
  // tongue, and the bump itself (smooth, defined everywhere) is the reference.
  const auto map = [](const Vec3& p) { return Vec3(p + Vec3(0, 0, 4) * std::exp(-(p - Vec3(-30, 0, 0)).squaredNorm() / 800.0)); };
  const std::vector<TransferPart> parts = tongueAndPalate(map);
  const AnatomyTransferResult linked = transferAnatomy(parts);
  AnatomyTransferOptions o;
  o.linkRadius = 0;
  const AnatomyTransferResult alone = transferAnatomy(parts, o);
  double eLinked = 0, eAlone = 0, moved = 0;
  for (std::size_t i = 0; i < parts[1].rest.size(); ++i) {
    const Vec3 truth = map(parts[1].rest[i]);
    eLinked += (linked.deformed[1][i] - truth).norm();
    eAlone += (alone.deformed[1][i] - truth).norm();
    moved += (truth - parts[1].rest[i]).norm();
  }
  const double n = static_cast<double>(parts[1].rest.size());
  std::printf("  bump of the tongue's front: palate mean error against the bump %.3f mm with %d links, %.3f mm without "
              "(the bump moves it %.3f mm)\n", eLinked / n, linked.links, eAlone / n, moved / n);
  EXPECT_GT(linked.links, 0);
  EXPECT_LT(eLinked, 0.7 * eAlone);
}

TEST(AnatomyTransfer, InputErrors) {
  TransferPart p;
  p.name = "x";
  p.rest = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  p.edges = {{0, 3}};
  EXPECT_THROW(transferAnatomy({p}), InputError);
  p.edges = {{0, 1}};
  p.corrVertex = {0};
  p.corrTarget = {Vec3::Zero()};
  EXPECT_THROW(transferAnatomy({p}), InputError);  // fewer than 3 correspondences
  p.corrVertex = {0, 1, 7};
  p.corrTarget = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  EXPECT_THROW(transferAnatomy({p}), InputError);
}

TEST(PointTransfer, ExactForAffineMapsNearAndFar) {
  const core::TriMesh m = testing::entitySurface(testing::checkedInTemplate(), "hyoid");
  Matrix3d A;
  A << 1.1, 0.05, -0.02, 0.03, 0.95, 0.04, -0.01, 0.02, 1.02;
  const Vec3 b(2, -1, 3);
  std::vector<Vec3> moved;
  for (const Vec3& v : m.vertices) moved.push_back(A * v + b);
  const PointTransfer T(m.vertices, moved, 3.0);
  double worst = 0, worstJ = 0;
  for (const Vec3& q : {Vec3(-50, 0, -57), Vec3(-74, 21, -52), Vec3(0, 0, 80), Vec3(-200, 40, -100)}) {
    worst = std::max(worst, (T(q) - (A * q + b)).norm());
    worstJ = std::max(worstJ, (T.jacobian(q) - A).norm());
  }
  std::printf("  affine map: largest point error %.2e mm, Jacobian error %.2e\n", worst, worstJ);
  EXPECT_LT(worst, 1e-6);  // the 1e-12 relative ridge on the linear part, at 200 mm from the samples
  EXPECT_LT(worstJ, 1e-8);
}

TEST(PointTransfer, ElementGradientsAreExactForAffineNodeMaps) {
  const core::VolumeMesh t = testing::tongueMm();
  Matrix3d A;
  A << 0.9, 0.1, 0, -0.05, 1.2, 0.02, 0.03, 0, 1.05;
  std::vector<Vec3> x;
  for (const Vec3& p : t.nodes) x.push_back(A * p + Vec3(1, 2, 3));
  double worst = 0;
  for (const Matrix3d& F : elementDeformationGradients(t, x)) worst = std::max(worst, (F - A).norm());
  EXPECT_LT(worst, 1e-10);
}

}  // namespace
}  // namespace orosim::registration
