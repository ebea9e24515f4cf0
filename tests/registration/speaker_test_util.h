// Shared by the whole-registration tests: the checked-in template, speakers made from it with
// a known truth, and helpers to compare a registered model with that truth.
#pragma once
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "registration/speaker_registration.h"
#include "registration/surface_distance.h"
#include "src/core/model_loader.h"
#include "src/template/generator.h"

namespace orosim::registration::testing {

inline const core::LoadedModel& checkedInTemplate() {
  static const core::LoadedModel L = core::loadModel(std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json");
  return L;
}

// A generated template written to a scratch directory and loaded like any model.
inline core::LoadedModel generatedModel(const tmpl::TemplateParams& p, const std::string& tag) {
  const std::string dir = (std::filesystem::temp_directory_path() / ("orosim_reg_test_" + tag)).string();
  std::filesystem::remove_all(dir);
  tmpl::writeTemplate(tmpl::generateTemplate(p), dir);
  core::LoadedModel m = core::loadModel(dir + "/model.json");
  std::filesystem::remove_all(dir);
  return m;
}

inline core::TriMesh mm(const core::TriMesh& m) {
  core::TriMesh x = m;
  x.scale(1000);
  return x;
}

// The surface of one entity of a model, mm (FE components: the boundary).
inline core::TriMesh entitySurface(const core::LoadedModel& m, const std::string& name) {
  if (m.components.count(name)) {
    core::VolumeMesh v = m.components.at(name);
    v.scale(1000);
    return v.boundarySurface();
  }
  if (m.bodySurfaces.count(name)) return mm(m.bodySurfaces.at(name));
  if (m.surfaces.count(name)) return mm(m.surfaces.at(name));
  if (name == "airway") return mm(m.airway);
  ADD_FAILURE() << "no entity " << name;
  return {};
}

// For each (entity, true surface in mm): the mean symmetric surface distance of the template's
// and of the registered model's surface to the truth, printed ("to WHAT"); the model's must be
// under `bound` and, where the template was more than 0.5 mm off, under the template's.
inline void expectNearTruth(const core::LoadedModel& templ, const core::LoadedModel& model,
                            const std::vector<std::pair<std::string, core::TriMesh>>& truth, double bound, const char* what) {
  for (const auto& [name, truthMesh] : truth) {
    const SurfaceDistanceStats before = surfaceDistance(entitySurface(templ, name), truthMesh);
    const SurfaceDistanceStats after = surfaceDistance(entitySurface(model, name), truthMesh);
    std::printf("  %-9s mean symmetric surface distance to %s %.3f -> %.3f mm (max %.2f)\n", name.c_str(), what,
                before.symmetricMean, after.symmetricMean, after.max);
    EXPECT_LT(after.symmetricMean, bound) << name;
    if (before.symmetricMean > 0.5) EXPECT_LT(after.symmetricMean, before.symmetricMean) << name;
  }
}

inline void printSeedComparison() {
  std::printf("  seed 1 Table 2 (mean +- std, mm):");
  for (const SeedError& e : seedTable2()) std::printf(" %s %s %.2f+-%.2f;", e.speaker.c_str(), e.structure.c_str(), e.mean, e.std);
  std::printf("\n");
}

inline void printReport(const RegistrationReport& r) {
  for (const ComponentReport& c : r.components)
    std::printf("  %-9s %-8s %s: before %.3f +- %.3f, correspondences %.3f, transferred %.3f, registered %.3f +- %.3f mm (max %.2f) [%s]\n",
                c.name.c_str(), c.method.c_str(), c.partial ? "partial " : "complete", c.before.mean, c.before.std,
                c.correspondence.mean, c.transferred.mean, c.after.mean, c.after.std, c.after.max, c.detail.c_str());
  for (const SubgroupReport& g : r.subgroups)
    std::printf("  subgroup '%s': %d vertices, %d correspondences, %d links, %d local/global iterations, rms %.3f mm\n",
                g.name.c_str(), g.vertices, g.correspondences, g.links, g.iterations, g.correspondenceRms);
  for (const auto& [name, hs] : r.quality)
    for (const QualityHistogram& h : hs)
      std::printf("  %s %-11s shape mean %.4f min %.3f, %d inverted, %d under the floor\n", name.c_str(), h.stage.c_str(), h.mean,
                  h.min, h.inverted, h.failing);
  for (const auto& [stage, s] : r.seconds) std::printf("  %s: %.2f s\n", stage.c_str(), s);
  for (const std::string& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
}

}  // namespace orosim::registration::testing
