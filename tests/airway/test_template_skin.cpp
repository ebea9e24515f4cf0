// The template's skinned airway: weights from the surfaces map, exact rest reproduction,
// exact rigidity of the mandible's vertices, and a rigid jaw opening about the condyle
// axis that changes the area function in the oral planes only and keeps it positive.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "src/airway/area_function.h"
#include "src/airway/default_skin.h"
#include "src/template/anatomy.h"
#include "src/template/generator.h"
#include "tests/airway/skin_test_util.h"

using namespace orosim;
using core::Vec3;

namespace {

bool print() { return std::getenv("OROSIM_PRINT") != nullptr; }

struct TemplateSkin {
  tmpl::Template t = tmpl::generateTemplate(tmpl::TemplateParams{});
  airway::SkinMesh skin = airway::makeAirwaySkin(t.surfaces.at("airway"), t.tongue, t.surfaces);
};

const TemplateSkin& templateSkin() {
  static const TemplateSkin s;
  return s;
}

}  // namespace

TEST(TemplateSkin, WeightsFromTheSurfacesAndExactRest) {
  airway::SkinMesh skin = templateSkin().skin;  // (copy: masters are shared, state is not)
  std::vector<int> leads(skin.numMasters(), 0);
  for (std::size_t v = 0; v < skin.numVertices(); ++v) {
    double sum = 0;
    const airway::VertexWeight* best = nullptr;
    for (const auto& w : skin.vertexWeights(v)) {
      sum += w.weight;
      if (!best || w.weight > best->weight) best = &w;
    }
    EXPECT_NEAR(sum, 1.0, 1e-14);
    ++leads[best->master];
  }
  if (print()) {
    std::printf("template skin (%zu vertices) led by:", skin.numVertices());
    for (int m = 0; m < skin.numMasters(); ++m) std::printf(" %s %d", skin.masterName(m).c_str(), leads[m]);
    std::printf("\n");
  }
  for (const char* name : {"tongue", "mandible", "maxilla", "palate", "pharynx_wall"}) EXPECT_GT(leads[skin.master(name)], 0) << name;
  EXPECT_GT(leads[skin.master("tongue")], static_cast<int>(skin.numVertices()) / 5);
  skin.update();
  double err = 0;
  for (std::size_t v = 0; v < skin.numVertices(); ++v) err = std::max(err, (skin.surface().vertices[v] - skin.restSurface().vertices[v]).norm());
  EXPECT_LT(err, 1e-15);
}

TEST(TemplateSkin, MandibleVerticesMoveExactlyRigidly) {
  airway::SkinMesh skin = templateSkin().skin;
  const int jaw = skin.master("mandible");
  // The template's geometry puts the upper incisors nearer the lip tube than the mandible,
  // so the automatic weights give the lower lip only partly to the jaw; override it (CSV):
  // the lower half of the first 9 rings (24 vertices a ring, k = 7..17 below the centre)
  // wholly on the mandible.
  std::string csv = "vertex,master,weight\n";
  std::vector<int> jawOnly;
  for (int ring = 0; ring < 9; ++ring)
    for (int k = 7; k <= 17; ++k) {
      jawOnly.push_back(ring * 24 + k);
      csv += std::to_string(ring * 24 + k) + ",mandible,1\n";
    }
  ASSERT_EQ(skin.applyWeightOverrides(csv, "lower-lip.csv"), 99);
  for (int v : jawOnly) ASSERT_EQ(skin.vertexWeights(v).size(), 1u);
  std::mt19937 rng(29);
  for (airway::FrameBlending b : {airway::FrameBlending::Linear, airway::FrameBlending::DualQuaternion}) {
    skin.setBlending(b);
    const Eigen::Isometry3d M = testutil::randomRigid(rng, 0.5, 0.02);
    skin.setFramePose(jaw, M);
    double err = 0;
    for (int v : jawOnly) err = std::max(err, (skin.vertexPosition(v) - M * skin.restSurface().vertices[v]).norm() / 0.1);
    if (print()) std::printf("template: %zu mandible vertices, rigid-motion relative error %.2e\n", jawOnly.size(), err);
    EXPECT_LT(err, 1e-12);
  }
}

TEST(TemplateSkin, JawOpeningChangesTheOralPlanesOnlyAndKeepsAreasPositive) {
  const TemplateSkin& T = templateSkin();
  airway::SkinMesh skin = T.skin;
  const std::vector<airway::Plane> planes = airway::centrelinePlanes(T.t.centreline, 20);
  skin.update();
  const std::vector<airway::CrossSection> rest = airway::crossSections(skin.surface(), planes);
  // Open the jaw by 6 degrees about the condyle axis (through both condyles, along y).
  const tmpl::Anatomy a = tmpl::makeAnatomy(T.t.params);
  const Vec3 c = a.condyle * 1e-3;  // mm -> m; the mirror condyle shares x and z
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.linear() = Eigen::AngleAxisd(6 * M_PI / 180, Vec3::UnitY()).toRotationMatrix();  // chin down
  M.translation() = c - M.linear() * c;
  skin.setFramePose(skin.master("mandible"), M);
  skin.update();
  const std::vector<airway::CrossSection> open = airway::crossSections(skin.surface(), planes);
  // Oral planes: in front of the pharynx (the centreline runs back, not down).
  int changed = 0, lastChanged = -1;
  double maxChange = 0;
  for (int j = 0; j < 20; ++j) {
    EXPECT_GT(open[j].area, 0.0) << "plane " << j + 1;
    EXPECT_EQ(open[j].status, airway::SectionStatus::Ok) << "plane " << j + 1;
    const double rel = std::abs(open[j].area / rest[j].area - 1);
    const bool oral = planes[j].normal.z() > -0.5 && planes[j].point.x() > -0.055;
    if (print()) std::printf("plane %2d %s: %.1f -> %.1f mm^2 (%+.2f %%)\n", j + 1, oral ? "oral   " : "pharynx", rest[j].area * 1e6,
                             open[j].area * 1e6, 100 * (open[j].area / rest[j].area - 1));
    if (rel > 1e-12) {
      ++changed;
      lastChanged = j;
      EXPECT_TRUE(oral) << "plane " << j + 1 << " changed by " << rel;
    }
    maxChange = std::max(maxChange, rel);
  }
  EXPECT_GE(changed, 1);
  EXPECT_GT(maxChange, 0.02);  // the jaw's vertices do move the oral sections
  EXPECT_LT(lastChanged, 10);
}
