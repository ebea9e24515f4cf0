// Functionality transfer of muscle ends on the FE tongue: an end on a node goes with the
// node, an end embedded in an element with the element (same natural coordinates). Under an
// affine map of the whole model both are exact (trilinear elements reproduce affine maps).
#include <gtest/gtest.h>

#include "registration/functionality_transfer.h"
#include "src/core/element_shape.h"
#include "src/core/model_loader.h"

using namespace orosim;

TEST(FunctionalityTransfer, MuscleEndsOnTheTongueMoveWithTheirNodeOrElement) {
  core::LoadedModel T = core::loadModel(std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json");
  const std::string tongue = T.spec.components.front().name;
  const core::VolumeMesh& mesh = T.components.at(tongue);
  const int node = mesh.nodeSets.at("dorsum")[mesh.nodeSets.at("dorsum").size() / 2];
  const core::Vec3 inside = core::cellCentroid(mesh, static_cast<int>(mesh.cells.size()) / 2);
  for (int k = 0; k < 2; ++k) {
    core::PointMuscleSpec m;
    m.name = k ? "EMBEDDED" : "ON_NODE";
    m.origin.body = "hyoid";
    m.origin.point = T.spec.body("hyoid")->com;
    m.insertion.body = tongue;
    m.insertion.node = k ? -1 : node;
    m.insertion.point = k ? inside : mesh.nodes[node];
    m.maxForce = 1;
    m.optLength = (m.insertion.point - m.origin.point).norm();
    m.maxLength = 1.5 * m.optLength;
    T.spec.muscles.push_back(m);
  }
  // The moved model: every node and vertex through x -> A x + b.
  Eigen::Matrix3d A;
  A << 1.05, 0.02, -0.01, -0.03, 0.97, 0.02, 0.01, 0.04, 1.02;
  const core::Vec3 b(0.002, -0.001, 0.003);
  auto f = [&](const core::Vec3& x) { return core::Vec3(A * x + b); };
  core::LoadedModel moved = T;
  for (auto& [name, c] : moved.components)
    for (auto& x : c.nodes) x = f(x);
  for (auto* group : {&moved.bodySurfaces, &moved.surfaces})
    for (auto& [name, s] : *group)
      for (auto& x : s.vertices) x = f(x);
  for (auto& x : moved.airway.vertices) x = f(x);
  const core::LoadedModel out = registration::transferFunctionality(T, moved, {{"component:" + tongue}});
  const core::PointMuscleSpec& onNode = out.spec.muscles[out.spec.muscles.size() - 2];
  const core::PointMuscleSpec& embedded = out.spec.muscles.back();
  ASSERT_EQ(onNode.name, "ON_NODE");
  ASSERT_EQ(embedded.name, "EMBEDDED");
  EXPECT_EQ(onNode.insertion.node, node);
  EXPECT_LT((onNode.insertion.point - f(mesh.nodes[node])).norm(), 1e-12);
  EXPECT_EQ(embedded.insertion.node, -1);
  const double err = (embedded.insertion.point - f(inside)).norm();
  std::printf("embedded muscle end carried by its element: %.3g m from the affine image\n", err);
  EXPECT_LT(err, 1e-12);
}
