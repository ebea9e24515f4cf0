// The whole registration against surfaces segmented from MRI-like volumes: a speaker's
// anatomy (phantom preset a: the generator's parameters plus the phantom's smooth random
// warp, src/phantom/warp.h) is voxelised at the cine resolution (partial volumes, the cine
// contrast and Rician noise; src/phantom/sampling.h), segmented by the iso-surface halfway
// between tissue and background, then given the phantom's segmentation noise (0.2 mm along
// the normals; bones 40 % cut away, 10 % outliers, 0.3 mm noise). The checked-in template
// (about 16 s CPU a registration) is registered to those surfaces and compared with the true,
// unvoxelised warped surfaces.
#include <gtest/gtest.h>

#include <cstdio>
#include <ctime>
#include <random>

#include "registration/surface_distance.h"
#include "speaker_test_util.h"
#include "src/phantom/phantom.h"
#include "src/phantom/sampling.h"
#include "src/phantom/warp.h"
#include "src/template/generator.h"

namespace orosim::registration {
namespace {

using core::Vec3;

struct VoxelisedSpeaker {
  std::map<std::string, core::TriMesh> truth;  // mm, the warped anatomy
  std::vector<SpeakerSurface> surfaces;        // segmented
  double warpMax = 0;
};

// The palate is a sheet: segmented as the face of the 4 mm solid behind it that faces like it
// (the roof of the oral cavity a segmentation outlines).
VoxelisedSpeaker voxelisedSpeaker(const phantom::PhantomOptions& preset, const Vec3& spacing) {
  tmpl::Template t = tmpl::generateTemplate(preset.anatomy);
  const phantom::SmoothWarp warp(phantom::templateBoxMm(t), preset.warp, preset.seed);
  phantom::warpTemplate(t, warp);
  VoxelisedSpeaker s;
  s.warpMax = warp.maxDisplacement();
  core::VolumeMesh tongue = t.tongue;
  tongue.scale(1000);
  s.truth["tongue"] = tongue.boundarySurface();
  for (const char* n : {"palate", "airway", "mandible", "hyoid"}) {
    core::TriMesh m = t.surfaces.at(n);
    m.scale(1000);
    s.truth[n] = m;
  }
  std::mt19937 rng(preset.seed);
  const auto segmented = [&](const std::string& n) {
    if (n == "palate")
      return phantom::facingPart(phantom::segmentedSurface(phantom::solidBehind(s.truth[n], 4.0), spacing, preset.cineNoise, rng),
                                 s.truth[n], 1.5, 60);
    return phantom::segmentedSurface(s.truth[n], spacing, preset.cineNoise, rng);
  };
  for (const char* n : {"tongue", "palate", "airway"})
    s.surfaces.push_back({n, std::string("voxelised/") + n + ".ply", phantom::noisySurface(segmented(n), preset.surfaceNoise, rng), false});
  // The phantom's cut directions (src/phantom/phantom.cpp): the mandible's top and front, the hyoid's back.
  const std::pair<const char*, Vec3> bones[] = {{"mandible", Vec3(-0.4, 0, 1)}, {"hyoid", Vec3(-1, 0, 0.2)}};
  for (const auto& [n, dir] : bones)
    s.surfaces.push_back({n, std::string("voxelised/") + n + ".ply",
                          phantom::partialSurface(segmented(n), dir, preset.boneMissing, preset.boneOutliers, preset.boneNoise, rng), true});
  return s;
}

// "isotropic": the seeds' super-resolution volumes (1.875 mm isotropic, segmented there);
// "sagittal": one cine stack, 1.875 mm in-plane and sagittal slices 6 mm apart.
class RegisterVoxelised : public ::testing::TestWithParam<std::string> {};

TEST_P(RegisterVoxelised, WarpedSpeakerSegmentedFromCineWithinOneMillimetre) {
  const std::clock_t c0 = std::clock();
  const phantom::PhantomOptions preset = phantom::phantomPreset("a");
  const Vec3 spacing = GetParam() == "isotropic" ? Vec3::Constant(preset.cineIsotropicSpacing) : preset.cineSpacing;
  const VoxelisedSpeaker s = voxelisedSpeaker(preset, spacing);
  const double cpuVoxelise = double(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf("speaker a (warp up to %.2f mm) voxelised at %.3f x %.3f x %.3f mm, cine noise %.0f, then %.1f mm along the normals; "
              "bones %.0f %% cut, %.0f %% outliers, %.1f mm noise (%.1f s CPU):\n",
              s.warpMax, spacing.x(), spacing.y(), spacing.z(), preset.cineNoise, preset.surfaceNoise, 100 * preset.boneMissing,
              100 * preset.boneOutliers, preset.boneNoise, cpuVoxelise);
  for (const SpeakerSurface& sp : s.surfaces) {
    // How far the segmentation itself is from the truth (partial bones: from their faces' vertices).
    const core::TriMesh& truth = s.truth.at(sp.component);
    const DistanceSummary e = surfaceError(truth, sp.mesh, sp.partial);
    std::printf("  segmented %-9s %6zu vertices, %.3f +- %.3f mm from the true surface\n", sp.component.c_str(), sp.mesh.vertices.size(),
                e.mean, e.std);
  }
  const core::LoadedModel& t = testing::checkedInTemplate();
  const std::clock_t c1 = std::clock();
  const SpeakerRegistrationResult r = registerSpeaker(t, s.surfaces);
  const double cpuRegister = double(std::clock() - c1) / CLOCKS_PER_SEC;
  testing::printReport(r.report);
  testing::printSeedComparison();
  testing::expectNearTruth(t, r.model, {s.truth.begin(), s.truth.end()}, 1.0, "the true warped surface");
  const auto& hs = r.report.quality.at("tongue");
  EXPECT_EQ(hs.back().inverted, 0);
  EXPECT_EQ(hs.back().failing, 0);
  std::printf("  CPU: voxelisation and segmentation %.1f s, registration %.1f s\n", cpuVoxelise, cpuRegister);
}

INSTANTIATE_TEST_SUITE_P(Cine, RegisterVoxelised, ::testing::Values("isotropic", "sagittal"),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

}  // namespace
}  // namespace orosim::registration
