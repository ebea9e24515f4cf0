#include <algorithm>
// The generic template: mesh validity, anatomical dimensions, muscle groups, bodies, muscles,
// airway, symmetry, scaling, refinement and reproducibility of data/template.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "src/core/element_shape.h"
#include "src/core/error.h"
#include "src/core/model_loader.h"
#include "src/core/quality.h"
#include "src/core/surface_ops.h"
#include "src/template/airway.h"
#include "src/template/bones.h"
#include "src/template/generator.h"
#include "src/template/jaw_muscles.h"
#include "src/template/tongue.h"

using namespace orosim;
using core::Vec3;

namespace {

const tmpl::Template& defaultTemplate() {
  static const tmpl::Template t = tmpl::generateTemplate(tmpl::TemplateParams{});
  return t;
}

double meshVolume(const core::VolumeMesh& m) {
  double v = 0;
  for (std::size_t e = 0; e < m.numCells(); ++e) v += core::cellVolume(m, static_cast<int>(e));
  return v;
}

int nearestNode(const core::VolumeMesh& m, const Vec3& p) {
  int best = -1;
  double d = 1e300;
  for (std::size_t i = 0; i < m.numNodes(); ++i)
    if ((m.nodes[i] - p).norm() < d) {
      d = (m.nodes[i] - p).norm();
      best = static_cast<int>(i);
    }
  return best;
}

}  // namespace

TEST(TemplateTongue, CountsAndElementTypes) {
  const core::VolumeMesh& m = defaultTemplate().tongue;
  EXPECT_GE(m.numNodes(), 900u);
  EXPECT_LE(m.numNodes(), 1010u);
  EXPECT_GE(m.numCells(), 700u);
  EXPECT_LE(m.numCells(), 800u);
  for (const core::Cell& c : m.cells) EXPECT_EQ(c.type, core::CellType::Hex8);
  EXPECT_NO_THROW(m.validate("template tongue"));
}

TEST(TemplateTongue, VolumeTwoWaysAndInRange) {
  const core::VolumeMesh& m = defaultTemplate().tongue;
  const double v = meshVolume(m);
  const core::TriMesh s = m.boundarySurface();
  // Divergence theorem on the boundary (quads split into triangles) must agree with the
  // quadrature of det J up to the non-planarity of the hex faces.
  EXPECT_NEAR(core::enclosedVolume(s) / v, 1.0, 2e-3);
  EXPECT_GE(v * 1e6, 95.0);  // cm^3
  EXPECT_LE(v * 1e6, 105.0);
}

TEST(TemplateTongue, Dimensions) {
  const core::VolumeMesh& m = defaultTemplate().tongue;
  // Tip and root: the dorsal midline nodes at both ends of the tongue.
  const std::vector<int>& mid = m.nodeSets.at("midline");
  const std::vector<int>& dorsum = m.nodeSets.at("dorsum");
  std::set<int> dm;
  std::set_intersection(mid.begin(), mid.end(), dorsum.begin(), dorsum.end(), std::inserter(dm, dm.begin()));
  ASSERT_FALSE(dm.empty());
  int tip = *dm.begin(), root = *dm.begin();
  for (int i : dm) {
    if (m.nodes[i][0] > m.nodes[tip][0]) tip = i;
    if (m.nodes[i][2] < m.nodes[root][2]) root = i;
  }
  const double length = (m.nodes[tip] - m.nodes[root]).norm() * 1e3;
  EXPECT_GE(length, 70.0);
  EXPECT_LE(length, 80.0);
  const Eigen::AlignedBox3d b = core::boundingBox(m.nodes);
  EXPECT_NEAR(b.sizes()[1] * 1e3, 50.0, 2.0);
  EXPECT_NEAR(b.center()[1], 0.0, 1e-12);
}

TEST(TemplateTongue, QualityAboveFloor) {
  const core::QualitySummary q = core::summarizeQuality(defaultTemplate().tongue);
  EXPECT_EQ(q.inverted, 0);
  EXPECT_GT(q.scaledJacobian.min, 0.5);
  EXPECT_GT(q.shape.min, 0.3);
  EXPECT_GT(q.shape.mean, 0.6);
}

TEST(TemplateTongue, MirrorSymmetric) {
  const core::VolumeMesh& m = defaultTemplate().tongue;
  for (std::size_t i = 0; i < m.numNodes(); ++i) {
    const Vec3 mir(m.nodes[i][0], -m.nodes[i][1], m.nodes[i][2]);
    const int j = nearestNode(m, mir);
    ASSERT_LT((m.nodes[j] - mir).norm(), 1e-12) << "node " << i;
  }
  // Every left set mirrors its right set: same count and mirrored centroids.
  for (const std::string& g : tmpl::tongueMuscleGroups()) {
    if (!tmpl::isBilateral(g)) continue;
    const auto& L = m.elementSets.at(g + "_L");
    const auto& R = m.elementSets.at(g + "_R");
    ASSERT_EQ(L.size(), R.size()) << g;
    Vec3 cl = Vec3::Zero(), cr = Vec3::Zero();
    for (int e : L) cl += core::cellCentroid(m, e);
    for (int e : R) cr += core::cellCentroid(m, e);
    EXPECT_NEAR(cl[0], cr[0], 1e-12) << g;
    EXPECT_NEAR(cl[1], -cr[1], 1e-12) << g;
    EXPECT_NEAR(cl[2], cr[2], 1e-12) << g;
    for (int e : L) EXPECT_GT(core::cellCentroid(m, e)[1], 0.0) << g;
  }
}

TEST(TemplateTongue, MuscleGroupsNonEmptyWithUnitFibres) {
  const core::VolumeMesh& m = defaultTemplate().tongue;
  for (const std::string& g : tmpl::tongueMuscleGroups()) {
    const core::Field& f = m.cellData.at("fibre:" + g);
    std::vector<int> ids = tmpl::isBilateral(g) ? m.elementSets.at(g + "_L") : m.elementSets.at(g);
    if (tmpl::isBilateral(g)) {
      const auto& r = m.elementSets.at(g + "_R");
      ids.insert(ids.end(), r.begin(), r.end());
    }
    ASSERT_FALSE(ids.empty()) << g;
    std::set<int> in(ids.begin(), ids.end());
    for (std::size_t e = 0; e < m.numCells(); ++e) {
      const double n = f.vec(e).norm();
      if (in.count(static_cast<int>(e)))
        EXPECT_NEAR(n, 1.0, 1e-12) << g << " element " << e;
      else
        EXPECT_EQ(n, 0.0) << g << " element " << e;
    }
  }
}

TEST(TemplateTongue, FibreDirectionsAnatomical) {
  const core::VolumeMesh& m = defaultTemplate().tongue;
  auto mean = [&](const std::string& g, const std::string& set) {
    Vec3 s = Vec3::Zero();
    for (int e : m.elementSets.at(set)) s += m.cellData.at("fibre:" + g).vec(e).cwiseAbs();
    return Vec3(s / static_cast<double>(m.elementSets.at(set).size()));
  };
  EXPECT_GT(mean("TRANSM", "TRANSM_L")[1], 0.9);  // transverse: lateral
  EXPECT_GT(mean("SL", "SL")[0], 0.5);            // longitudinal: along the dorsum
  EXPECT_GT(mean("HG", "HG_L")[2], 0.6);          // from the hyoid upwards
  EXPECT_GT(mean("GGA", "GGA_L")[2], 0.8);        // the anterior fan rises to the blade
  // GGP runs from the genial tubercle back to the root: posterior component dominates.
  Vec3 ggp = Vec3::Zero();
  for (int e : m.elementSets.at("GGP_L")) ggp += m.cellData.at("fibre:GGP").vec(e);
  EXPECT_LT(ggp[0], 0.0);
  // STY runs forward and down from the styloid process (behind and above).
  Vec3 sty = Vec3::Zero();
  for (int e : m.elementSets.at("STY_L")) sty += m.cellData.at("fibre:STY").vec(e);
  EXPECT_GT(sty[0], 0.0);
}

TEST(TemplateTongue, BoundaryClosedAndOutward) {
  const core::TriMesh s = defaultTemplate().tongue.boundarySurface();
  const core::SurfaceTopology t = core::surfaceTopology(s);
  EXPECT_TRUE(t.watertight());
  EXPECT_TRUE(t.consistentlyOriented());
  EXPECT_GT(core::enclosedVolume(s), 0.0);
}

TEST(TemplateTongue, AttachmentsNearTheirBones) {
  const tmpl::Template& t = defaultTemplate();
  const tmpl::Anatomy a = tmpl::makeAnatomy(t.params);
  const auto& mand = t.tongue.nodeSets.at("attach_mandible");
  const auto& hyo = t.tongue.nodeSets.at("attach_hyoid");
  EXPECT_GE(mand.size() + hyo.size(), 100u);
  EXPECT_LE(mand.size() + hyo.size(), 160u);
  for (int n : mand) EXPECT_LT((t.tongue.nodes[n] * 1e3 - a.genialTubercle).norm(), 26.0);
  for (int n : hyo) EXPECT_LT(tmpl::hyoidField(a, t.tongue.nodes[n] * 1e3), 26.0);
}

TEST(TemplateBones, ClosedSurfacesWithMass) {
  const tmpl::Template& t = defaultTemplate();
  for (const char* name : {"mandible", "hyoid", "maxilla"}) {
    const core::TriMesh& s = t.surfaces.at(name);
    const core::SurfaceTopology top = core::surfaceTopology(s);
    EXPECT_TRUE(top.watertight()) << name;
    EXPECT_TRUE(top.consistentlyOriented()) << name;
    EXPECT_GT(core::enclosedVolume(s), 0.0) << name;
  }
  const core::BodySpec* mand = t.model.body("mandible");
  const core::BodySpec* hyoid = t.model.body("hyoid");
  ASSERT_TRUE(mand && hyoid);
  EXPECT_DOUBLE_EQ(mand->mass, 0.2);
  EXPECT_DOUBLE_EQ(hyoid->mass, 0.01);
  for (const core::BodySpec* b : {mand, hyoid}) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(b->inertia);
    const Vec3 I = es.eigenvalues();
    EXPECT_GT(I.minCoeff(), 0.0);
    EXPECT_LE(I[2], I[0] + I[1] + 1e-15);  // triangle inequality of principal moments
    EXPECT_NEAR(b->com[1], 0.0, 1e-4);     // symmetric bone
  }
  // A mandible's principal moments are of order m r^2 with r ~ 4-5 cm.
  EXPECT_GT(mand->inertia.trace(), 0.2 * 0.02 * 0.02);
  EXPECT_LT(mand->inertia.trace(), 0.2 * 0.08 * 0.08 * 3);
}

TEST(TemplateBones, MandibleHasItsProcesses) {
  const tmpl::Anatomy a = tmpl::makeAnatomy(tmpl::TemplateParams{});
  // Inside: condylar head, coronoid tip, gonial angle, symphysis; outside: the sigmoid notch
  // between coronoid and condyle and the space between the rami.
  EXPECT_LT(tmpl::mandibleField(a, a.condyle), 0.0);
  EXPECT_LT(tmpl::mandibleField(a, a.coronoid), 0.0);
  EXPECT_LT(tmpl::mandibleField(a, a.gonion + Vec3(0, 0, 3)), 0.0);
  EXPECT_LT(tmpl::mandibleField(a, Vec3(-11, 0, -21)), 0.0);
  EXPECT_GT(tmpl::mandibleField(a, Vec3(-75, 47, 9)), 0.0);   // above the notch
  EXPECT_GT(tmpl::mandibleField(a, Vec3(-60, 0, -20)), 0.0);  // floor of mouth
  const core::TriMesh& s = defaultTemplate().surfaces.at("mandible");
  const Eigen::AlignedBox3d b = core::boundingBox(s.vertices);
  EXPECT_NEAR(b.sizes()[1] * 1e3, 120.0, 12.0);  // bicondylar breadth
  EXPECT_NEAR(b.sizes()[0] * 1e3, 90.0, 10.0);   // length
}

TEST(TemplateMuscles, PeckParametersAndPlausibleLengths) {
  const tmpl::Template& t = defaultTemplate();
  int enabled = 0;
  for (const tmpl::PeckRow& r : tmpl::peckTable())
    for (const char* side : {"_L", "_R"}) {
      const core::PointMuscleSpec* m = nullptr;
      for (const auto& mm : t.model.muscles)
        if (mm.name == std::string(r.name) + side) m = &mm;
      ASSERT_NE(m, nullptr) << r.name << side;
      EXPECT_DOUBLE_EQ(m->maxForce, r.maxForce);
      EXPECT_NEAR(m->maxLength / m->optLength, r.lmax / r.lo, 1e-12);
      // Where Peck gives this muscle's own lengths (not the generic 35.1/45.1 mm of the
      // suprahyoids), the geometry puts it within 35 % of Peck's optimal length.
      if (r.lo != 35.1) EXPECT_NEAR(m->optLength * 1e3 / r.lo, 1.0, 0.35) << r.name;
      enabled += m->enabled;
    }
  EXPECT_EQ(enabled, 28);  // 11 Peck jaw/hyoid muscles (AM, PM off) and 3 infrahyoids, both sides
  std::vector<std::string> names;
  for (const auto& e : t.model.exciters) names.push_back(e.name);
  const std::vector<std::string> expected = {"GGA", "GGM", "GGP", "HG", "STY", "VERTA", "VERTM", "VERTP", "TRANSA",
                                             "TRANSM", "TRANSP", "IL", "SL", "GH", "MH", "AT", "MT", "PT", "SM",
                                             "DM", "MP", "SP", "IP", "AD", "PD", "SH", "IH"};
  EXPECT_EQ(names, expected);
  // IH drives the three infrahyoids on both sides, each from a fixed point below the hyoid.
  const auto ih = std::find_if(t.model.exciters.begin(), t.model.exciters.end(), [](const core::ExciterSpec& e) { return e.name == "IH"; });
  ASSERT_NE(ih, t.model.exciters.end());
  EXPECT_EQ(ih->targets, (std::vector<std::string>{"STH_L", "STH_R", "TH_L", "TH_R", "OH_L", "OH_R"}));
  for (const auto& mm : t.model.muscles)
    if (std::find(ih->targets.begin(), ih->targets.end(), mm.name) != ih->targets.end()) {
      EXPECT_EQ(mm.origin.body, "ground") << mm.name;
      EXPECT_EQ(mm.insertion.body, "hyoid") << mm.name;
      EXPECT_LT(mm.origin.point[2], mm.insertion.point[2] - 0.015) << mm.name << ": origin well below the hyoid";
    }
}

TEST(TemplateJoints, BiteContactsAtTheOcclusalHeight) {
  // The lower incisor and two first-molar points, all at the rest (teeth-together) height
  // of the lower incisor marker, allowed to move down only.
  const core::ModelSpec& m = defaultTemplate().model;
  const core::JointSpec* bite = nullptr;
  for (const auto& j : m.joints)
    if (j.type == "bite") bite = &j;
  ASSERT_NE(bite, nullptr);
  EXPECT_EQ(bite->body, "mandible");
  ASSERT_EQ(bite->points.size(), 3u);
  const core::Vec3 inc = m.body("mandible")->markers.front().position;
  for (const core::Vec3& p : bite->points) EXPECT_NEAR(p[2], inc[2], 1e-12);
  EXPECT_NEAR((bite->points[0] - inc).norm(), 0.0, 1e-12);
  EXPECT_NEAR(bite->points[1][1], -bite->points[2][1], 1e-12);  // symmetric molars
  EXPECT_NEAR(bite->normal.dot(core::Vec3(0, 0, -1)), 1.0, 1e-12);
}

TEST(TemplateJoints, TmjEminenceInclination) {
  for (const auto& j : defaultTemplate().model.joints) {
    if (j.type != "tmj") continue;
    EXPECT_NEAR(j.eminenceNormal.norm(), 1.0, 1e-12);
    const double tilt = std::acos(j.eminenceNormal[2]) * 180 / M_PI;
    EXPECT_NEAR(tilt, 40.0, 1e-9);
    EXPECT_GT(j.eminenceNormal[0], 0.0);  // descends forward
  }
}

TEST(TemplateAirway, ClosedTubeOfRealisticSize) {
  const tmpl::Template& t = defaultTemplate();
  const core::TriMesh& s = t.surfaces.at("airway");
  const core::SurfaceTopology top = core::surfaceTopology(s);
  EXPECT_TRUE(top.watertight());
  EXPECT_TRUE(top.consistentlyOriented());
  double len = 0;
  for (std::size_t i = 1; i < t.centreline.size(); ++i) len += (t.centreline[i] - t.centreline[i - 1]).norm();
  EXPECT_GE(len * 100, 15.0);  // cm
  EXPECT_LE(len * 100, 18.0);
  // Second method: the enclosed volume equals the integral of the ring areas along the
  // centre line (polygon area of a 24-gon is 0.989 x the ellipse's).
  const tmpl::AirwayGeometry air = tmpl::makeAirway(tmpl::makeAnatomy(t.params));
  double integral = 0;
  for (std::size_t i = 1; i < air.centreline.size(); ++i)
    integral += 0.5 * (air.nominalArea[i] + air.nominalArea[i - 1]) * (air.centreline[i] - air.centreline[i - 1]).norm();
  const double ngon = 24.0 / (2 * M_PI) * std::sin(2 * M_PI / 24.0);
  EXPECT_NEAR(core::enclosedVolume(s) * 1e9 / (integral * ngon), 1.0, 0.03);
  for (double a : air.nominalArea) {
    EXPECT_GE(a / 100, 0.3);  // cm^2
    EXPECT_LE(a / 100, 6.0);
  }
}

TEST(TemplateAirway, PalateAboveTheTongue) {
  const tmpl::Template& t = defaultTemplate();
  const tmpl::Anatomy a = tmpl::makeAnatomy(t.params);
  const tmpl::AirwayGeometry air = tmpl::makeAirway(a);
  int checked = 0;
  for (int n : t.tongue.nodeSets.at("dorsum")) {
    const Vec3 p = t.tongue.nodes[n] * 1e3;
    if (p[0] > air.palateMidline.front()[0] || p[0] < air.palateMidline.back()[0]) continue;
    EXPECT_GT(tmpl::palateHeightAt(a, air.palateMidline, p[0], p[1]), p[2]) << "dorsum node " << n;
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

TEST(TemplateModel, ValidatesAndRoundTripsThroughJson) {
  const core::ModelSpec& m = defaultTemplate().model;
  const std::string j1 = core::modelToJson(m);
  const core::ModelSpec back = core::parseModelJson(j1, "roundtrip");
  EXPECT_EQ(core::modelToJson(back), j1);
}

TEST(TemplateModel, WrittenFilesReloadWithinTolerance) {
  const tmpl::Template& t = defaultTemplate();
  const std::string dir = (std::filesystem::temp_directory_path() / "orosim_template_test").string();
  std::filesystem::remove_all(dir);
  tmpl::writeTemplate(t, dir);
  const core::LoadedModel L = core::loadModel(dir + "/model.json");
  const core::VolumeMesh& m = L.components.at("tongue");
  ASSERT_EQ(m.numNodes(), t.tongue.numNodes());
  double err = 0;
  for (std::size_t i = 0; i < m.numNodes(); ++i) err = std::max(err, (m.nodes[i] - t.tongue.nodes[i]).norm());
  EXPECT_LT(err, 1e-12);
  EXPECT_EQ(m.elementSets, t.tongue.elementSets);
  EXPECT_EQ(m.nodeSets, t.tongue.nodeSets);
  for (const auto& [name, s] : L.bodySurfaces) {
    const core::TriMesh& o = t.surfaces.at(name);
    ASSERT_EQ(s.numVertices(), o.numVertices());
    for (std::size_t i = 0; i < s.numVertices(); ++i) ASSERT_LT((s.vertices[i] - o.vertices[i]).norm(), 1e-12);
  }
  std::filesystem::remove_all(dir);
}

// "" when a and b agree (numbers to a relative 1e-9: the generator's mass integrals round
// differently on other vector units), else the path of the first difference.
static std::string jsonDifference(const nlohmann::json& a, const nlohmann::json& b, const std::string& path) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return std::abs(x - y) <= 1e-9 * std::max({1.0, std::abs(x), std::abs(y)}) ? "" : path + ": " + a.dump() + " vs " + b.dump();
  }
  if (a.type() != b.type() || a.size() != b.size()) return path + ": " + a.dump().substr(0, 80) + " vs " + b.dump().substr(0, 80);
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key())) return path + "." + it.key() + ": missing";
      const std::string d = jsonDifference(it.value(), b.at(it.key()), path + "." + it.key());
      if (!d.empty()) return d;
    }
    return "";
  }
  if (a.is_array()) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string d = jsonDifference(a[i], b[i], path + "[" + std::to_string(i) + "]");
      if (!d.empty()) return d;
    }
    return "";
  }
  return a == b ? "" : path + ": " + a.dump() + " vs " + b.dump();
}

TEST(TemplateModel, CheckedInTemplateIsReproduced) {
  const std::string path = std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json";
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  const core::LoadedModel L = core::loadModel(path);
  const tmpl::Template& t = defaultTemplate();
  EXPECT_EQ(jsonDifference(nlohmann::json::parse(core::modelToJson(L.spec)), nlohmann::json::parse(core::modelToJson(t.model)), "model"), "");
  const core::VolumeMesh& m = L.components.at("tongue");
  ASSERT_EQ(m.numNodes(), t.tongue.numNodes());
  for (std::size_t i = 0; i < m.numNodes(); ++i) ASSERT_LT((m.nodes[i] - t.tongue.nodes[i]).norm(), 1e-9);
  for (const auto& [name, s] : L.surfaces) {
    const core::TriMesh& o = t.surfaces.at(name);
    ASSERT_EQ(s.numVertices(), o.numVertices()) << name;
    for (std::size_t i = 0; i < s.numVertices(); ++i) ASSERT_LT((s.vertices[i] - o.vertices[i]).norm(), 1e-9) << name;
  }
  ASSERT_EQ(L.centreline.size(), t.centreline.size());
}

TEST(TemplateParams, UniformScaleScalesVolumeByTheCube) {
  tmpl::TemplateParams p;
  p.scale = 1.1;
  const tmpl::Template big = tmpl::generateTemplate(p);
  EXPECT_NEAR(meshVolume(big.tongue) / meshVolume(defaultTemplate().tongue), 1.331, 1e-9);
  // Mass is prescribed; inertia then scales with length squared.
  EXPECT_NEAR(big.model.body("mandible")->inertia.trace() / defaultTemplate().model.body("mandible")->inertia.trace(),
              1.21, 0.03);
}

TEST(TemplateParams, ShapeParametersChangeTheAnatomy) {
  tmpl::TemplateParams p;
  p.tongueWidth = 58;
  p.tongueLength = 1.15;
  const tmpl::Template t = tmpl::generateTemplate(p);
  const Eigen::AlignedBox3d b = core::boundingBox(t.tongue.nodes);
  EXPECT_NEAR(b.sizes()[1] * 1e3, 58.0, 2.0);
  EXPECT_GT(meshVolume(t.tongue), meshVolume(defaultTemplate().tongue) * 1.2);
}

TEST(TemplateParams, ResolutionAndRefinement) {
  tmpl::TemplateParams p;
  p.refine = 1;
  const tmpl::Template t = tmpl::generateTemplate(p);
  const core::VolumeMesh& c = defaultTemplate().tongue;
  EXPECT_EQ(t.tongue.numCells(), 8 * c.numCells());
  EXPECT_NEAR(meshVolume(t.tongue) / meshVolume(c), 1.0, 1e-3);
  for (const auto& [name, ids] : c.elementSets) EXPECT_EQ(t.tongue.elementSets.at(name).size(), 8 * ids.size()) << name;
  p.refine = 0;
  p.tongueElementsLong = 16;
  const tmpl::Template f = tmpl::generateTemplate(p);
  EXPECT_EQ(f.tongue.numCells(), 16u * 6 * 10);
  EXPECT_NEAR(meshVolume(f.tongue) / meshVolume(c), 1.0, 0.01);
}

TEST(TemplateParams, BadParameterFileNamesTheKey) {
  try {
    tmpl::parseTemplateParams(R"({"tongue_widht": 50})", "p.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tongue_widht"), std::string::npos);
  }
  try {
    tmpl::parseTemplateParams(R"({"scale": 9})", "p.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/scale"), std::string::npos);
  }
  EXPECT_THROW(tmpl::parseTemplateParams(R"({"tongue_elements_wide": 9})", "p.json"), InputError);
}
