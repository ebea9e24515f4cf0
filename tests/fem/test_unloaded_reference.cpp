// The unloaded reference configuration (fem/unloaded_reference.h) against a known answer:
// the template tongue sagged under gravity from its rest shape R (attached nodes held) gives
// the loaded shape L; the unloaded reference of L must be R again, and loading it must give L.
#include <gtest/gtest.h>

#include "fem/component_builder.h"
#include "fem/fe_solver.h"
#include "fem/unloaded_reference.h"
#include "src/core/error.h"
#include "src/core/model_loader.h"

using namespace orosim;

TEST(UnloadedReference, TheSaggedTongueUnloadsToItsRestShape) {
  core::LoadedModel L = core::loadModel(std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json");
  core::FeComponentSpec cs = L.spec.components.front();
  cs.material.incompressibility = "soft";
  const core::VolumeMesh& rest = L.components.at(cs.name);
  const std::vector<int> fixed = fem::attachedNodes(L.spec, cs.name, rest);
  const fem::Vec3 g(-9.81, 0, 0);  // supine, as in the MRI
  // The loaded shape: a static solve from the rest shape.
  std::unique_ptr<fem::FeModel> model = fem::buildComponent(cs, rest, g, "test");
  fem::FeSolver solver(*model);
  solver.fixNodes(fixed);
  solver.solveStatic();
  core::VolumeMesh loaded = rest;
  double sag = 0;
  for (std::size_t v = 0; v < rest.nodes.size(); ++v) {
    loaded.nodes[v] = solver.positions().segment<3>(3 * static_cast<int>(v));
    sag = std::max(sag, (loaded.nodes[v] - rest.nodes[v]).norm());
  }
  const fem::UnloadedResult u = fem::unloadedReference(cs, loaded, g, fixed);
  double back = 0;
  for (std::size_t v = 0; v < rest.nodes.size(); ++v) back = std::max(back, (u.rest[v] - rest.nodes[v]).norm());
  std::printf("supine sag up to %.3f mm; unloaded in %d static solves (residual %.2e mm), max |X0 - R| %.2e mm; history (mm):",
              sag * 1e3, u.iterations, u.residual * 1e3, back * 1e3);
  for (double h : u.history) std::printf(" %.2e", h * 1e3);
  std::printf("\n");
  EXPECT_GT(sag, 1e-3);            // a load worth unloading
  EXPECT_LE(u.residual, 1e-7);     // loading X0 gives the target
  EXPECT_LT(back, 1e-3 * sag);     // and X0 is the rest shape the target came from
  EXPECT_LE(u.iterations, 20);
  // Not converging within the allowed solves is an error naming the distance left.
  fem::UnloadedOptions tight;
  tight.maxIterations = 1;
  try {
    fem::unloadedReference(cs, loaded, g, fixed, tight);
    ADD_FAILURE() << "accepted";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("after 1 iterations"), std::string::npos) << e.what();
  }
}
