// ICP + ASAP surface registration: a smooth random warp of the template tongue surface is
// recovered (symmetric surface distance and the vertex-wise error against the known warp),
// also from a noisy target; the similarity pre-alignment undoes a known similarity.
#include <gtest/gtest.h>

#include <cmath>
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

// A closed outward UV sphere (rings x segments quads split in two, plus two pole fans).
core::TriMesh uvSphere(const Vec3& c, double r, int rings, int segments) {
  core::TriMesh m;
  m.vertices.push_back(c + Vec3(0, 0, r));
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double th = M_PI * i / rings, ph = 2 * M_PI * j / segments;
      m.vertices.push_back(c + r * Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  m.vertices.push_back(c + Vec3(0, 0, -r));
  const int south = static_cast<int>(m.vertices.size()) - 1;
  const auto id = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) {
    m.faces.push_back({0, id(1, j), id(1, j + 1)});
    m.faces.push_back({south, id(rings - 1, j + 1), id(rings - 1, j)});
    for (int i = 1; i + 1 < rings; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

// An outlier blob (a 4 mm sphere of 100 vertices, 17 % of the target's, 20 mm beyond the
// anterior tip) is part of the target: distance rejection keeps its backward pairs out, and
// without rejection they drag the tip towards it.
TEST(IcpAsap, DistanceRejectionIgnoresOutlierBlob) {
  const core::TriMesh tmpl = tongueSurfaceMm();
  const GaussianWarp warp(tmpl.vertices, 8, 20.0, 3.0, 11);
  const core::TriMesh clean = warp(tmpl);
  core::TriMesh target = clean;
  Vec3 tip = clean.vertices[0];
  for (const Vec3& v : clean.vertices)
    if (v.x() > tip.x()) tip = v;
  const core::TriMesh blob = uvSphere(tip + Vec3(24, 0, 0), 4, 8, 14);
  const int offset = static_cast<int>(target.vertices.size());
  target.vertices.insert(target.vertices.end(), blob.vertices.begin(), blob.vertices.end());
  for (const auto& f : blob.faces) target.faces.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  const IcpAsapResult kept = registerIcpAsap(tmpl, target);
  IcpAsapOptions all;
  all.correspondence.rejectFactor = 0;
  const IcpAsapResult dragged = registerIcpAsap(tmpl, target, all);
  const double dKept = surfaceDistance(kept.surface, clean).symmetricMean;
  const double dAll = surfaceDistance(dragged.surface, clean).symmetricMean;
  const CorrespondenceStats& last = kept.history.back().pairs;
  std::printf("outlier blob of %zu vertices: with rejection %.4f mm from the true surface (last iteration rejected %d pairs by "
              "distance), without %.4f mm\n",
              blob.vertices.size(), dKept, last.rejectedDistance, dAll);
  EXPECT_LT(dKept, 0.3);
  EXPECT_GE(last.rejectedDistance, static_cast<int>(blob.vertices.size()));
  EXPECT_GT(dAll, 2 * dKept);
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
  // The principal frame of a similar copy is exact; from the identity, ICP does the work.
  Similarity small = T;
  small.R = Eigen::AngleAxisd(0.25, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  small.t = Vec3(3, -2, 4);
  SimilarityIcpOptions fromIdentity;
  fromIdentity.principalAxes = false;
  const SimilarityIcpResult q = alignSimilarity(tmpl, transformed(tmpl, small), fromIdentity);
  const double angle2 = Eigen::AngleAxisd(q.transform.R * small.R.transpose()).angle() * 180 / M_PI;
  std::printf("similarity ICP from the identity (14.3 deg, 1.15x, 5.4 mm): %d iterations, rotation error %.2e deg, scale %.8f, "
              "translation error %.2e mm\n",
              q.iterations, angle2, q.transform.s, (q.transform.t - small.t).norm());
  EXPECT_GT(q.iterations, 3);
  EXPECT_LT(angle2, 0.02);  // point-to-point ICP converges linearly: 60 fits reach ~6e-3 deg
  EXPECT_LT((q.transform.t - small.t).norm(), 0.02);
  EXPECT_NEAR(q.transform.s, 1.15, 1e-4);
}

// The pre-alignment's pairs reject by distance like ICP + ASAP's: a known similarity of the
// tongue with the outlier blob of DistanceRejectionIgnoresOutlierBlob in the target is
// undone exactly. With the rejection floor at 90 mm (what the positional
// correspondence{true, 3.0, 90} once set instead of the 90 deg normal limit) the blob's pairs
// are kept and pull the fit off.
TEST(SimilarityIcp, DefaultPairsRejectAnOutlierBlob) {
  const SimilarityIcpOptions defaults;
  EXPECT_LT(defaults.correspondence.rejectFloor, 0);  // the default floor (2 x mean edge)
  EXPECT_EQ(defaults.correspondence.maxNormalAngleDeg, 90);
  EXPECT_EQ(defaults.correspondence.rejectFactor, 3.0);
  EXPECT_TRUE(defaults.correspondence.symmetric);
  const core::TriMesh tmpl = tongueSurfaceMm();
  Similarity T;
  T.R = Eigen::AngleAxisd(0.4, Vec3(0.2, 0.9, -0.3).normalized()).toRotationMatrix();
  T.s = 1.08;
  T.t = Vec3(-6, 9, 14);
  const core::TriMesh clean = transformed(tmpl, T);
  core::TriMesh target = clean;
  Vec3 tip = clean.vertices[0];
  const Vec3 ax = T.R * Vec3::UnitX();  // the tongue's anterior direction in the target
  for (const Vec3& v : clean.vertices)
    if (v.dot(ax) > tip.dot(ax)) tip = v;
  const core::TriMesh blob = uvSphere(tip + 24 * ax, 4, 8, 14);
  const int offset = static_cast<int>(target.vertices.size());
  target.vertices.insert(target.vertices.end(), blob.vertices.begin(), blob.vertices.end());
  for (const auto& f : blob.faces) target.faces.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  const auto errors = [&](const SimilarityIcpResult& r, double& deg, double& mm) {
    deg = Eigen::AngleAxisd(r.transform.R * T.R.transpose()).angle() * 180 / M_PI;
    mm = surfaceDistance(transformed(tmpl, r.transform), clean).symmetricMean;
  };
  double deg = 0, mm = 0, degOld = 0, mmOld = 0;
  const SimilarityIcpResult r = alignSimilarity(tmpl, target);
  errors(r, deg, mm);
  SimilarityIcpOptions old = defaults;
  old.correspondence.rejectFloor = 90;
  old.correspondence.maxNormalAngleDeg = 60;
  const SimilarityIcpResult q = alignSimilarity(tmpl, target, old);
  errors(q, degOld, mmOld);
  std::printf("similarity ICP with an outlier blob (%zu vertices): default pairs %d fits, rotation error %.2e deg, scale %.6f "
              "(true 1.08), %.2e mm from the true surface; floor 90 mm: %.3f deg, scale %.4f, %.3f mm\n",
              blob.vertices.size(), r.iterations, deg, r.transform.s, mm, degOld, q.transform.s, mmOld);
  EXPECT_LT(deg, 1e-3);
  EXPECT_NEAR(r.transform.s, 1.08, 1e-5);
  EXPECT_LT(mm, 1e-3);
  EXPECT_GT(mmOld, 0.1);
}

TEST(SimilarityIcp, AxisRotationsAreTheTwentyFourProperSignedPermutations) {
  const std::vector<Eigen::Matrix3d> rs = axisRotations();
  ASSERT_EQ(rs.size(), 24u);
  EXPECT_TRUE(rs.front().isIdentity());
  for (std::size_t a = 0; a < rs.size(); ++a) {
    EXPECT_NEAR(rs[a].determinant(), 1.0, 1e-15);
    EXPECT_TRUE((rs[a] * rs[a].transpose()).isIdentity(1e-15));
    for (std::size_t b = 0; b < a; ++b) EXPECT_GT((rs[a] - rs[b]).norm(), 1.0);  // all different
  }
}

// The orientation search: a warped tongue (3 mm, x 1.05) given in turned axes (a half turn
// about z, as ArtiSynth's frame; a quarter turn about y; a quarter turn about x after one about
// z, then 25 deg off about an oblique axis) is aligned as the unturned one is from the
// identity; from the identity alone the turned ones are not.
TEST(SimilarityIcp, OrientationSearchAlignsTurnedAxesLikeTheUnturned) {
  const core::TriMesh tmpl = tongueSurfaceMm();
  const GaussianWarp warp(tmpl.vertices, 8, 20.0, 3.0, 17);
  core::TriMesh target0 = warp(tmpl);
  target0.scale(1.05);
  SimilarityIcpOptions fromIdentity;
  fromIdentity.principalAxes = false;
  const SimilarityIcpResult a0 = alignSimilarity(tmpl, target0, fromIdentity);
  SimilarityIcpOptions search = fromIdentity;  // the identity and the 24 axis rotations
  search.axisRotations = true;
  const auto aa = [](double deg, const Vec3& axis) { return Eigen::AngleAxisd(deg * M_PI / 180, axis.normalized()).toRotationMatrix(); };
  const std::pair<const char*, Eigen::Matrix3d> turns[] = {
      {"half turn about z", aa(180, Vec3::UnitZ())},
      {"quarter turn about y", aa(90, Vec3::UnitY())},
      {"quarter turns about z then x, 25 deg oblique", aa(25, Vec3(1, 2, -1)) * aa(90, Vec3::UnitX()) * aa(90, Vec3::UnitZ())}};
  std::printf("unturned, from the identity: %d fits, mean distance %.4f mm\n", a0.iterations, a0.meanDistance);
  for (const auto& [name, R] : turns) {
    const Vec3 shift(40, -25, 60);
    core::TriMesh target = target0;
    for (Vec3& v : target.vertices) v = R * v + shift;
    const SimilarityIcpResult r = alignSimilarity(tmpl, target, search);
    const SimilarityIcpResult q = alignSimilarity(tmpl, target, fromIdentity);
    const Eigen::Matrix3d expected = R * a0.transform.R;
    const double err = Eigen::AngleAxisd(r.transform.R * expected.transpose()).angle() * 180 / M_PI;
    const double errT = (r.transform.t - (R * a0.transform.t + shift)).norm();
    const double errIdentity = Eigen::AngleAxisd(q.transform.R * expected.transpose()).angle() * 180 / M_PI;
    std::printf("%s: %d candidates, chosen start %.1f deg from the truth (screening %.3f mm), %d fits: rotation error %.2e deg, "
                "translation %.2e mm, mean distance %.4f mm; from the identity alone: %.1f deg off, %.2f mm\n",
                name, r.candidates, Eigen::AngleAxisd(r.start.R * expected.transpose()).angle() * 180 / M_PI, r.searchScore,
                r.iterations, err, errT, r.meanDistance, errIdentity, q.meanDistance);
    EXPECT_EQ(r.candidates, 25);
    EXPECT_LT(err, 0.05);
    EXPECT_LT(errT, 0.05);
    EXPECT_NEAR(r.transform.s, a0.transform.s, 1e-4);
    EXPECT_NEAR(r.meanDistance, a0.meanDistance, 1e-3);
    EXPECT_GT(errIdentity, 20);
  }
  search.searchPoints = 2;
  EXPECT_THROW(alignSimilarity(tmpl, target0, search), InputError);
}

TEST(IcpAsap, RejectsBadOptions) {
  const core::TriMesh tmpl = tongueSurfaceMm();
  IcpAsapOptions o;
  o.asapSchedule = {1, 0};
  EXPECT_THROW(registerIcpAsap(tmpl, tmpl, o), InputError);
  o.asapSchedule.clear();
  EXPECT_THROW(registerIcpAsap(tmpl, tmpl, o), InputError);
  EXPECT_THROW(registerIcpAsap(tmpl, core::TriMesh{}), InputError);
  core::TriMesh inward = tmpl;
  for (auto& f : inward.faces) std::swap(f[1], f[2]);
  try {
    registerIcpAsap(tmpl, inward);
    ADD_FAILURE() << "no InputError for an inward target";
  } catch (const InputError& e) {
    std::printf("inward target: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("registration target surface: a closed surface oriented inward"), std::string::npos);
  }
  EXPECT_THROW(alignSimilarity(inward, tmpl), InputError);
}

}  // namespace
}  // namespace orosim::registration
