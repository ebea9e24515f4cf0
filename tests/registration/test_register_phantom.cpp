// The whole registration against speakers whose truth is known independently: the mini
// virtual speaker's anatomy sampled like the phantom samples MRI (tongue with segmentation
// noise, bones with 40 % cut away, 10 % outliers and noise), compared with that speaker's own
// model; the ArtiSynth anatomy (when present); and the input checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "registration/surface_distance.h"
#include "speaker_test_util.h"
#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/surface_ops.h"
#include "src/phantom/phantom.h"
#include "src/phantom/sampling.h"

namespace orosim::registration {
namespace {

using core::Vec3;

class RegisterPhantom : public ::testing::TestWithParam<std::string> {};

TEST_P(RegisterPhantom, SpeakerSampledLikeMriWithinOneMillimetre) {
  const phantom::PhantomOptions preset = phantom::phantomPreset(GetParam());
  const core::LoadedModel truth = testing::generatedModel(preset.anatomy, GetParam() + "_truth");
  // Sampled as orosim phantom samples TF1 (src/phantom/phantom.cpp), with its noise levels.
  std::mt19937 rng(preset.seed);
  std::vector<SpeakerSurface> speaker;
  speaker.push_back({"tongue", "mini/tongue.ply", phantom::noisySurface(testing::entitySurface(truth, "tongue"), preset.surfaceNoise, rng), false});
  speaker.push_back({"palate", "mini/palate.ply", testing::entitySurface(truth, "palate"), false});
  speaker.push_back({"airway", "mini/airway.ply", testing::entitySurface(truth, "airway"), false});
  speaker.push_back({"mandible", "mini/mandible.ply",
                     phantom::partialSurface(testing::entitySurface(truth, "mandible"), Vec3(-0.4, 0, 1), preset.boneMissing,
                                             preset.boneOutliers, preset.boneNoise, rng),
                     true});
  speaker.push_back({"hyoid", "mini/hyoid.ply",
                     phantom::partialSurface(testing::entitySurface(truth, "hyoid"), Vec3(-1, 0, 0.2), preset.boneMissing,
                                             preset.boneOutliers, preset.boneNoise, rng),
                     true});
  const core::LoadedModel& t = testing::checkedInTemplate();
  const SpeakerRegistrationResult r = registerSpeaker(t, speaker);
  std::printf("%s speaker (tongue noise %.1f mm; bones %.0f %% missing, %.0f %% outliers, %.1f mm noise):\n", preset.name.c_str(), preset.surfaceNoise,
              100 * preset.boneMissing, 100 * preset.boneOutliers, preset.boneNoise);
  testing::printReport(r.report);
  testing::printSeedComparison();
  // Against the speaker's own model (not the sampled surfaces): complete bones included.
  std::vector<std::pair<std::string, core::TriMesh>> truthSurfaces;
  for (const std::string name : {"tongue", "palate", "airway", "mandible", "hyoid"})
    truthSurfaces.emplace_back(name, testing::entitySurface(truth, name));
  testing::expectNearTruth(t, r.model, truthSurfaces, 1.0, "the speaker's model");
  // Functional points against the speaker model's own (same generator, same names).
  double lsum = 0, lworst = 0;
  int ln = 0;
  for (const core::BodySpec& b : t.spec.bodies) {
    const core::BodySpec* rb = r.model.spec.body(b.name);
    const core::BodySpec* tb = truth.spec.body(b.name);
    ASSERT_TRUE(rb && tb);
    for (const auto& [name, p] : rb->landmarks) {
      const double e = 1000 * (p - tb->landmarks.at(name)).norm();
      lsum += e, lworst = std::max(lworst, e), ++ln;
    }
  }
  double msum = 0, mworst = 0, m0 = 0;
  int mn = 0;
  for (std::size_t k = 0; k < t.spec.muscles.size(); ++k) {
    const auto& a = r.model.spec.muscles[k];
    const auto& b = truth.spec.muscles[k];
    ASSERT_EQ(a.name, b.name);
    if (a.insertion.body == "ground") continue;
    const double e = 1000 * (a.insertion.point - b.insertion.point).norm();
    msum += e, mworst = std::max(mworst, e), m0 += 1000 * (t.spec.muscles[k].insertion.point - b.insertion.point).norm(), ++mn;
  }
  std::printf("  landmarks (%d) against the speaker model's: mean %.2f mm, worst %.2f; muscle insertions on bodies (%d): mean "
              "%.2f mm (template %.2f), worst %.2f\n",
              ln, lsum / ln, lworst, mn, msum / mn, m0 / mn, mworst);
  EXPECT_LT(lsum / ln, 2.0);
  EXPECT_LT(msum / mn, 1.5);
  if (m0 / mn > 1.0) EXPECT_LT(msum / mn, 0.5 * m0 / mn);  // where the speaker's bones differ from the template's
  const auto& hs = r.report.quality.at("tongue");
  EXPECT_EQ(hs.back().inverted, 0);
  EXPECT_EQ(hs.back().failing, 0);
  EXPECT_GE(hs.back().mean, hs.front().mean);
}

// mini: the speaker the phantom tests use (its bones are the template's, the tongue longer,
// the palate lower); a: the default-size speaker (everything 3 % smaller, longer and
// narrower tongue, lower palate).
INSTANTIATE_TEST_SUITE_P(Presets, RegisterPhantom, ::testing::Values("mini", "a"));

// ---------------------------------------------------------------- input checks

core::TriMesh tongueSurfaceMm() { return testing::entitySurface(testing::checkedInTemplate(), "tongue"); }

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RegisterInputs, WrongUnitOpenNonManifoldAndMissingAreErrorsNamingFileAndComponent) {
  const core::TriMesh s = tongueSurfaceMm();
  const double diag = core::boundingBox(s.vertices).diagonal().norm();
  core::TriMesh big = s;
  big.scale(1000);
  std::string e = errorOf([&] { checkSpeakerSurface(big, "spk/tongue.ply", "tongue", diag); });
  std::printf("  1000x: %s\n", e.c_str());
  EXPECT_NE(e.find("spk/tongue.ply"), std::string::npos);
  EXPECT_NE(e.find("'tongue'"), std::string::npos);
  EXPECT_NE(e.find("1000x"), std::string::npos);
  core::TriMesh metres = s;
  metres.scale(1e-3);
  e = errorOf([&] { checkSpeakerSurface(metres, "spk/tongue.ply", "tongue", diag); });
  EXPECT_NE(e.find("metres?"), std::string::npos) << e;

  core::TriMesh nm = s;  // a third face on one edge
  nm.vertices.push_back(s.vertices[s.faces[0][0]] + Vec3(0, 0, 5));
  nm.faces.push_back({s.faces[0][0], s.faces[0][1], static_cast<int>(nm.vertices.size()) - 1});
  e = errorOf([&] { checkSpeakerSurface(nm, "spk/tongue.ply", "tongue", diag); });
  std::printf("  non-manifold: %s\n", e.c_str());
  EXPECT_NE(e.find("non-manifold"), std::string::npos);

  core::TriMesh open = s;  // the upper third of the faces removed: a large hole
  const double zcut = core::boundingBox(s.vertices).max().z() - diag * 0.1;
  std::vector<std::array<int, 3>> keep;
  for (const auto& f : s.faces)
    if (s.vertices[f[0]].z() < zcut) keep.push_back(f);
  open.faces = keep;
  e = errorOf([&] { checkSpeakerSurface(open, "spk/tongue.ply", "tongue", diag); });
  std::printf("  open: %s\n", e.c_str());
  EXPECT_NE(e.find("is open"), std::string::npos);

  // A missing FE component.
  std::vector<SpeakerSurface> noTongue = {{"palate", "spk/palate.ply", testing::entitySurface(testing::checkedInTemplate(), "palate"), false}};
  e = errorOf([&] { registerSpeaker(testing::checkedInTemplate(), noTongue); });
  std::printf("  missing: %s\n", e.c_str());
  EXPECT_NE(e.find("no surface for the template's FE component 'tongue'"), std::string::npos);
}

TEST(RegisterInputs, SmallHolesAreFilledWithAWarningAndInwardSurfacesTurned) {
  const core::TriMesh s = tongueSurfaceMm();
  const double diag = core::boundingBox(s.vertices).diagonal().norm();
  core::TriMesh holed = s;  // two faces around one vertex removed
  const int v = s.faces[10][0];
  std::vector<std::array<int, 3>> keep;
  int removed = 0;
  for (const auto& f : s.faces)
    if (removed < 2 && (f[0] == v || f[1] == v || f[2] == v)) ++removed;
    else keep.push_back(f);
  holed.faces = keep;
  ASSERT_FALSE(core::surfaceTopology(holed).watertight());
  const SurfaceCheckResult r = checkSpeakerSurface(holed, "spk/tongue.ply", "tongue", diag);
  ASSERT_EQ(r.warnings.size(), 1u);
  std::printf("  %s\n", r.warnings[0].c_str());
  EXPECT_EQ(r.holesFilled, 1);
  EXPECT_TRUE(core::surfaceTopology(r.surface).watertight());
  EXPECT_TRUE(core::surfaceTopology(r.surface).consistentlyOriented());
  EXPECT_NEAR(core::enclosedVolume(r.surface), core::enclosedVolume(s), 2e-3 * core::enclosedVolume(s));
  core::TriMesh inward = s;
  for (auto& f : inward.faces) std::swap(f[1], f[2]);
  const SurfaceCheckResult q = checkSpeakerSurface(inward, "spk/tongue.ply", "tongue", diag);
  EXPECT_TRUE(q.flipped);
  EXPECT_NEAR(core::enclosedVolume(q.surface), core::enclosedVolume(s), 1e-9 * core::enclosedVolume(s));
}

// ---------------------------------------------------------------- ArtiSynth anatomy

const std::string kArtiSynth = "/work/shared/reference/artisynth/";

// ArtiSynth's frame has x posterior: a half turn about z gives the template's axes; then the
// centroid is put on the template's.
core::TriMesh artisynthInTemplateFrame(const std::string& file, const core::TriMesh& templ) {
  core::TriMesh m = core::readSurface(kArtiSynth + file);
  m.scale(1000);  // metres -> mm
  for (Vec3& v : m.vertices) v = Vec3(-v.x(), -v.y(), v.z());
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  for (const Vec3& v : templ.vertices) a += v;
  for (const Vec3& v : m.vertices) b += v;
  m.translate(a / templ.vertices.size() - b / m.vertices.size());
  return m;
}

TEST(RegisterArtiSynth, HyoidNeedsTheHoleRepairThenRegistersWithinOneMillimetre) {
  if (!std::filesystem::exists(kArtiSynth + "ubchyoid_symmetric.obj")) GTEST_SKIP() << kArtiSynth << " is absent";
  const core::TriMesh templ = testing::entitySurface(testing::checkedInTemplate(), "hyoid");
  const core::TriMesh raw = artisynthInTemplateFrame("ubchyoid_symmetric.obj", templ);
  ASSERT_GT(core::surfaceTopology(raw).boundaryEdges, 0);  // the file has small holes
  const SurfaceCheckResult c = checkSpeakerSurface(raw, "ubchyoid_symmetric.obj", "hyoid",
                                                   core::boundingBox(templ.vertices).diagonal().norm());
  ASSERT_FALSE(c.warnings.empty());
  std::printf("  %s\n", c.warnings[0].c_str());
  EXPECT_TRUE(core::surfaceTopology(c.surface).watertight());
  BoneCompletionOptions o;
  o.rigid.w = o.affineStage.w = o.nonRigid.w = 0.01;  // a clean, complete surface
  o.nonRigid.beta = 0.5;
  o.nonRigid.lambda = 1;
  const BoneCompletionResult b = completePartialBone(templ, {}, c.surface.vertices, o);
  const SurfaceDistanceStats before = surfaceDistance(templ, c.surface), after = surfaceDistance(b.surface, c.surface);
  std::printf("template hyoid -> ArtiSynth hyoid (%zu vertices): %.3f -> %.3f mm mean symmetric surface distance (max %.3f)\n",
              c.surface.vertices.size(), before.symmetricMean, after.symmetricMean, after.max);
  EXPECT_LT(after.symmetricMean, 1.0);
}

TEST(RegisterArtiSynth, TemplateTongueToTheArtiSynthTongueKeepsEveryElementAboveTheFloor) {
  if (!std::filesystem::exists(kArtiSynth + "tongueSurface.obj")) GTEST_SKIP() << kArtiSynth << " is absent";
  const core::LoadedModel& t = testing::checkedInTemplate();
  const core::TriMesh target = artisynthInTemplateFrame("tongueSurface.obj", testing::entitySurface(t, "tongue"));
  const SpeakerRegistrationResult r = registerSpeaker(t, {{"tongue", "tongueSurface.obj", target, false}});
  testing::printReport(r.report);
  const ComponentReport& c = r.report.components.at(0);
  std::printf("template tongue -> ArtiSynth tongue: %.3f -> %.3f +- %.3f mm (ICP + ASAP alone %.3f)\n", c.before.mean, c.after.mean,
              c.after.std, c.correspondence.mean);
  const auto& hs = r.report.quality.at("tongue");
  EXPECT_EQ(hs.back().failing, 0);
  EXPECT_EQ(hs.back().inverted, 0);
  const core::QualitySummary q = core::summarizeQuality(r.model.components.at("tongue"));
  EXPECT_EQ(q.inverted, 0);
  EXPECT_EQ(q.shape.beyondLimit, 0);
  EXPECT_LT(c.after.mean, 1.0);
}

}  // namespace
}  // namespace orosim::registration
