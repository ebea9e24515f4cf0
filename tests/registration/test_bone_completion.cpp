// Completing partial bones: the template mandible and hyoid (mm) registered to a warped copy
// of themselves from which a plane cut away 40 % of the surface, with 0.2 mm noise and 10 %
// outliers; and, when the ArtiSynth reference jaw is on this machine, to that jaw.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "registration/bone_completion.h"
#include "registration/surface_distance.h"
#include "registration_test_util.h"
#include "src/core/error.h"
#include "src/template/anatomy.h"

using namespace orosim;
using namespace orosim::registration;
using namespace orosim::registration::testing;
using core::Vec3;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180;

std::map<std::string, Vec3> mandibleLandmarks() {
  const tmpl::Anatomy a = tmpl::makeAnatomy(tmpl::TemplateParams{});
  std::map<std::string, Vec3> l{{"lower_incisor", a.lowerIncisor}, {"menton", a.menton}};
  for (const auto& [name, p] : std::map<std::string, Vec3>{{"gonion", a.gonion}, {"condyle", a.condyle},
                                                          {"coronoid", a.coronoid}, {"mental", a.mentalPoint}}) {
    l[name + "_L"] = p;
    l[name + "_R"] = tmpl::Anatomy::mirror(p);
  }
  return l;
}

std::map<std::string, Vec3> hyoidLandmarks() {
  const tmpl::Anatomy a = tmpl::makeAnatomy(tmpl::TemplateParams{});
  return {{"body", a.hyoidBody}, {"horn_L", a.hyoidHorn}, {"horn_R", tmpl::Anatomy::mirror(a.hyoidHorn)}};
}

// The "speaker": a similarity transform after a smooth TPS warp of the template.
struct Speaker {
  core::TriMesh surface;
  std::map<std::string, Vec3> landmarks;
};

Speaker makeSpeaker(const core::TriMesh& templ, const std::map<std::string, Vec3>& lm, double warpMm, unsigned seed) {
  const PointSet V = toPointSet(templ.vertices);
  const ThinPlateWarp warp = randomWarp(V, 8, warpMm, seed);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(8 * kDeg, Vec3(0.2, 1, 0.3).normalized()).toRotationMatrix();
  const Vec3 c = V.colwise().mean().transpose();
  const auto move = [&](const PointSet& p) {
    return PointSet(((1.05 * (warp(p).rowwise() - c.transpose()) * R.transpose()).rowwise() +
                     (c + Vec3(3, -2, 4)).transpose()));
  };
  Speaker s;
  s.surface.faces = templ.faces;
  s.surface.vertices = toVec3List(move(V));
  for (const auto& [name, p] : lm) s.landmarks[name] = move(p.transpose()).row(0).transpose();
  return s;
}

// What MRI segmentation gives: area-uniform samples of the surface without the part beyond
// a plane (the `missing` fraction of the area), Gaussian noise, then outliers.
PointSet partialScan(const core::TriMesh& m, int samples, const Vec3& normal, double missing, double noiseMm,
                     double outliers, unsigned seed) {
  std::vector<double> cum;
  double area = 0;
  for (const auto& f : m.faces) {
    area += 0.5 * (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]).norm();
    cum.push_back(area);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> nd(0, noiseMm);
  PointSet p(samples, 3);
  for (int i = 0; i < samples; ++i) {
    const auto f = m.faces[static_cast<std::size_t>(std::lower_bound(cum.begin(), cum.end(), u(rng) * area) - cum.begin())];
    double a = u(rng), b = u(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    p.row(i) = (m.vertices[f[0]] + a * (m.vertices[f[1]] - m.vertices[f[0]]) + b * (m.vertices[f[2]] - m.vertices[f[0]]))
                   .transpose();
  }
  const Eigen::VectorXd h = p * normal.normalized();
  std::vector<double> hs(h.data(), h.data() + h.size());
  std::nth_element(hs.begin(), hs.begin() + static_cast<long>((1 - missing) * samples), hs.end());
  const double cut = hs[static_cast<std::size_t>((1 - missing) * samples)];
  std::vector<int> keep;
  for (int i = 0; i < samples; ++i)
    if (h[i] < cut) keep.push_back(i);
  PointSet kept = selectRows(p, keep);
  for (Eigen::Index i = 0; i < kept.rows(); ++i)
    for (int d = 0; d < 3; ++d) kept(i, d) += nd(rng);
  return addOutliers(kept, toPointSet(m.vertices), outliers, seed + 7);
}

// Errors of a completed surface against the truth, split at the cut into the part the scan
// saw and the part it missed (vertex errors include sliding along the surface, which no
// surface registration can see; surface errors are vertex-to-true-surface distances).
struct Errors {
  double vertexVisible = 0, vertexMissing = 0, surfVisible = 0, surfMissing = 0;
  double landmarkVisible = 0, landmarkMissing = 0;  // worst landmark of each part
  SurfaceDistanceStats surface;
};

Errors compare(const core::TriMesh& result, const std::map<std::string, Vec3>& landmarks, const Speaker& truth,
               const Vec3& normal, double cut) {
  Errors e;
  const SurfaceDistance sd(truth.surface);
  int nm = 0, nv = 0;
  for (std::size_t i = 0; i < truth.surface.vertices.size(); ++i) {
    const double d = (result.vertices[i] - truth.surface.vertices[i]).norm(), ds = sd.distance(result.vertices[i]);
    const bool missing = truth.surface.vertices[i].dot(normal) >= cut;
    (missing ? e.vertexMissing : e.vertexVisible) += d;
    (missing ? e.surfMissing : e.surfVisible) += ds;
    ++(missing ? nm : nv);
  }
  e.vertexVisible /= std::max(1, nv), e.surfVisible /= std::max(1, nv);
  e.vertexMissing /= std::max(1, nm), e.surfMissing /= std::max(1, nm);
  for (const auto& [name, p] : truth.landmarks) {
    double& worst = p.dot(normal) >= cut ? e.landmarkMissing : e.landmarkVisible;
    worst = std::max(worst, (landmarks.at(name) - p).norm());
  }
  e.surface = surfaceDistance(result, truth.surface);
  return e;
}

void completeAndCheck(const std::string& bone, const std::map<std::string, Vec3>& lm, Vec3 normal, double warpMm) {
  normal.normalize();
  const core::TriMesh templ = templateBone(bone);
  const Speaker truth = makeSpeaker(templ, lm, warpMm, 17);
  const PointSet scan = partialScan(truth.surface, 3000, normal, 0.4, 0.2, 0.1, 5);
  // The cut's height: the highest inlier (the outliers are the last 10 % of the scan).
  const double cut = (scan.topRows(scan.rows() - std::lround(0.1 * static_cast<double>(scan.rows()))) * normal).maxCoeff();

  BoneCompletionOptions o;
  o.maxTemplatePoints = 1500;
  const BoneCompletionResult r = completePartialBone(templ, lm, toVec3List(scan), o);
  core::TriMesh linear = templ;  // the rigid and affine stages alone
  linear.vertices = toVec3List(r.affine->apply(r.rigid.apply(toPointSet(templ.vertices))));
  std::map<std::string, Vec3> linearLm;
  for (const auto& [name, p] : lm) linearLm[name] = r.affine->apply(r.rigid.apply(p.transpose())).row(0).transpose();
  const Errors e = compare(r.surface, r.landmarks, truth, normal, cut);
  const Errors el = compare(linear, linearLm, truth, normal, cut);
  const Errors e0 = compare(templ, lm, truth, normal, cut);
  std::printf("%s: %zu template vertices (CPD on 1500), %ld scan points (40 %% cut away, 0.2 mm noise, 10 %% outliers); "
              "iterations rigid %d (s = %.4f), affine %d, non-rigid %d (rank %d, final sigma %.3f mm)\n",
              bone.c_str(), templ.vertices.size(), static_cast<long>(scan.rows()), r.rigid.stats.iterations, r.rigid.s,
              r.affine->stats.iterations, r.nonRigid.stats.iterations, r.nonRigid.rank, std::sqrt(r.nonRigid.stats.sigma2));
  for (const auto& [stage, x] : {std::pair<const char*, const Errors*>{"template", &e0}, {"rigid+affine", &el},
                                 {"completed", &e}})
    std::printf("  %-12s mean symmetric surface distance %.3f mm (max %.2f); surface error seen %.3f / missing %.3f mm; "
                "vertex error seen %.3f / missing %.3f mm; worst landmark seen %.2f / missing %.2f mm\n",
                stage, x->surface.symmetricMean, x->surface.max, x->surfVisible, x->surfMissing, x->vertexVisible,
                x->vertexMissing, x->landmarkVisible, x->landmarkMissing);
  EXPECT_LT(e.surface.symmetricMean, 1.0);
  EXPECT_LT(e.surfVisible, 0.3);
  EXPECT_LT(e.surfVisible, el.surfVisible);  // the non-rigid stage fits what was seen better
  EXPECT_LT(e.landmarkVisible, 2.0);
  // Every vertex moves by the same transformation as any other point.
  EXPECT_LT((r.apply({templ.vertices[123]})[0] - r.surface.vertices[123]).norm(), 1e-9);
}

}  // namespace

TEST(BoneCompletion, MandibleWith40PercentCutAway) {
  completeAndCheck("mandible", mandibleLandmarks(), Vec3(-1, 0, 1), 3.0);
}

TEST(BoneCompletion, HyoidWith40PercentCutAway) {
  completeAndCheck("hyoid", hyoidLandmarks(), Vec3(-0.3, 1, 0), 3.0);
}

TEST(BoneCompletion, InputErrors) {
  const core::TriMesh templ = templateBone("hyoid");
  EXPECT_NE(inputErrorMessage([&] { completePartialBone(templ, {}, {Vec3(0, 0, 0), Vec3(1, 0, 0)}); })
                .find("partial segmentation: expected at least 4 points, got 2"),
            std::string::npos);
  EXPECT_NE(inputErrorMessage([&] {
              completePartialBone(templ, {{"tip", Vec3(0, std::nan(""), 0)}}, templ.vertices);
            }).find("landmark 'tip'"),
            std::string::npos);
}

TEST(BoneCompletion, TemplateMandibleToTheArtiSynthJaw) {
  const std::string path = "/work/shared/reference/artisynth/ubcjaw_symmetric.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is not on this machine";
  core::TriMesh jaw = core::readSurface(path);
  jaw.scale(1000);  // metres -> mm
  // ArtiSynth's jaw frame has x posterior: a half turn about z gives the template's x anterior,
  // y left; then centroids are put together. Rigid CPD does the rest.
  const core::TriMesh templ = templateBone("mandible");
  Vec3 ct = Vec3::Zero(), cj = Vec3::Zero();
  for (const Vec3& v : templ.vertices) ct += v;
  for (Vec3& v : jaw.vertices) v = Vec3(-v.x(), -v.y(), v.z());
  for (const Vec3& v : jaw.vertices) cj += v;
  jaw.translate(ct / static_cast<double>(templ.vertices.size()) - cj / static_cast<double>(jaw.vertices.size()));

  BoneCompletionOptions o;
  o.maxTemplatePoints = 2000;
  o.rigid.w = o.affineStage.w = o.nonRigid.w = 0.01;  // a clean, complete surface
  // Complete data: a more flexible field than completion of partial data needs (measured
  // 1.24 mm with beta 2 / lambda 3, 0.75 with beta 1, 0.43 with beta 0.5 / lambda 1).
  o.nonRigid.beta = 0.5;
  o.nonRigid.lambda = 1;
  const BoneCompletionResult r = completePartialBone(templ, mandibleLandmarks(), jaw.vertices, o);
  const SurfaceDistanceStats before = surfaceDistance(templ, jaw), after = surfaceDistance(r.surface, jaw);
  core::TriMesh rigidOnly = templ, affineOnly = templ;
  rigidOnly.vertices = toVec3List(r.rigid.apply(toPointSet(templ.vertices)));
  affineOnly.vertices = toVec3List(r.affine->apply(toPointSet(rigidOnly.vertices)));
  std::printf("template mandible -> ArtiSynth jaw (%zu vertices): mean symmetric surface distance %.3f mm "
              "(centroids only) -> %.3f (rigid, s = %.4f) -> %.3f (affine) -> %.3f mm (non-rigid; max %.3f mm)\n",
              jaw.vertices.size(), before.symmetricMean, surfaceDistance(rigidOnly, jaw).symmetricMean, r.rigid.s,
              surfaceDistance(affineOnly, jaw).symmetricMean, after.symmetricMean, after.max);
  EXPECT_LT(after.symmetricMean, 1.0);
}
