// The phantom's cine airway (airway_truth.h), built from the envelope of the rest tube minus
// the truth tongue, against independent expectations: at rest it is the template's airway
// (area function along the template's own centreline); a tongue lowered by d leaves about
// width x d more air over the tongue planes and raised by d takes it away; a tongue raised
// into the palate closes planes (area exactly 0, never negative); a narrowing multiplies the
// area at its plane by its scale and leaves planes two spacings away unchanged.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "src/airway/area_function.h"
#include "src/airway/default_skin.h"
#include "src/core/atomic_file.h"
#include "src/core/dataset.h"
#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/nifti.h"
#include "src/core/text_input.h"
#include "src/core/surface_ops.h"
#include "src/phantom/airway_truth.h"
#include "src/phantom/phantom.h"
#include "src/template/generator.h"

using namespace orosim;
using namespace orosim::phantom;
using core::Vec3;

namespace {

struct Mini {
  tmpl::Template t = tmpl::generateTemplate(phantomPreset("mini").anatomy);
  core::TriMesh airwayMm;
  std::vector<Vec3> restNodes;  // mm
  Mini() {
    airwayMm = t.surfaces.at("airway");
    airwayMm.scale(1e3);
    for (const Vec3& x : t.tongue.nodes) restNodes.push_back(x * 1e3);
  }
  std::vector<Vec3> moved(const Vec3& d) const {
    std::vector<Vec3> n = restNodes;
    for (Vec3& x : n) x += d;
    return n;
  }
};

const Mini& mini() {
  static const Mini m;
  return m;
}

// Areas (mm^2) of the surface (mm) at the template's 20 centreline planes.
std::vector<double> areasOnTemplatePlanes(const core::TriMesh& sMm, const tmpl::Template& t) {
  core::TriMesh s = sMm;
  s.scale(1e-3);
  std::vector<double> a;
  for (const airway::CrossSection& c : airway::crossSections(s, t.centreline, 20)) a.push_back(c.area * 1e6);
  return a;
}

}  // namespace

TEST(AirwayTruth, AtRestTheCineAirwayIsTheTemplateAirway) {
  const Mini& M = mini();
  AirwayTruthOptions o;
  const AirwayTruthBuilder b(M.airwayMm, M.t.tongue, M.restNodes, o);
  const core::TriMesh s = b.surface(M.restNodes, 0.0);
  const core::SurfaceTopology topo = core::surfaceTopology(s);
  EXPECT_TRUE(topo.watertight() && topo.consistentlyOriented());
  EXPECT_GT(core::enclosedVolume(s), 0.0);  // outward
  const std::vector<double> truth = areasOnTemplatePlanes(s, M.t), tmplA = areasOnTemplatePlanes(M.airwayMm, M.t);
  double worst = 0;
  for (int j = 0; j < 20; ++j) {
    std::printf("plane %2d: template %.1f mm^2, cine truth at rest %.1f mm^2 (%+.2f %%)\n", j + 1, tmplA[j], truth[j], 100 * (truth[j] / tmplA[j] - 1));
    worst = std::max(worst, std::abs(truth[j] / tmplA[j] - 1));
  }
  EXPECT_LT(worst, 0.02);
  const airway::SegmentedAreaFunction own = areaFunctionOfMm(s);
  for (int j = 0; j < 20; ++j) EXPECT_NEAR(own.sections[j].area * 1e6 / truth[j], 1.0, 0.05) << "plane " << j + 1;
  std::printf("rest cine airway: %zu faces, own centreline %.1f mm, largest difference to the template %.1f %%\n", s.faces.size(),
              own.length * 1e3, 100 * worst);
}

TEST(AirwayTruth, TheAirFollowsTheTongueDownAndUp) {
  const Mini& M = mini();
  AirwayTruthOptions o;
  const AirwayTruthBuilder b(M.airwayMm, M.t.tongue, M.restNodes, o);
  const std::vector<double> rest = areasOnTemplatePlanes(b.surface(M.restNodes, 0.0), M.t);
  const double d = 2.0;  // mm
  const std::vector<double> down = areasOnTemplatePlanes(b.surface(M.moved(Vec3(0, 0, -d)), 0.0), M.t);
  const std::vector<double> up = areasOnTemplatePlanes(b.surface(M.moved(Vec3(0, 0, d)), 0.0), M.t);
  // Over the oral tongue (the tube runs nearly horizontally above the dorsum, planes 3-8)
  // the floor moves with the tongue (by 1 - 1/8 of d at the 1 mm clearance) and the roof
  // stays: the area changes by a chord of the tube (10-30 mm) times d, and lowering and
  // raising change it by about as much.
  int checked = 0;
  for (int j = 2; j < 8; ++j) {
    std::printf("plane %d: rest %.1f, tongue down %.1f (%+.1f), up %.1f (%+.1f) mm^2\n", j + 1, rest[j], down[j], down[j] - rest[j], up[j], up[j] - rest[j]);
    EXPECT_GT(down[j] - rest[j], 8 * d) << "plane " << j + 1;
    EXPECT_LT(down[j] - rest[j], 30 * d) << "plane " << j + 1;
    EXPECT_LT(up[j] - rest[j], -8 * d) << "plane " << j + 1;
    EXPECT_GT(up[j] - rest[j], -30 * d) << "plane " << j + 1;
    EXPECT_NEAR((rest[j] - up[j]) / (down[j] - rest[j]), 1.0, 0.6) << "plane " << j + 1;
    ++checked;
  }
  EXPECT_EQ(checked, 6);
}

TEST(AirwayTruth, ATongueRaisedIntoThePalateClosesTheTractWithoutNegativeAreas) {
  const Mini& M = mini();
  const AirwayTruthBuilder b(M.airwayMm, M.t.tongue, M.restNodes, AirwayTruthOptions{});
  const core::TriMesh s = b.surface(M.moved(Vec3(0, 0, 14)), 0.0);
  const airway::SegmentedAreaFunction a = areaFunctionOfMm(s);
  int zero = 0;
  for (const auto& c : a.sections) {
    EXPECT_GE(c.area, 0.0);
    zero += c.area == 0;
  }
  std::printf("tongue raised 14 mm: %d pieces, %d of 20 planes closed\n", a.components, zero);
  EXPECT_GE(a.components, 2);
  EXPECT_GE(zero, 1);
}

TEST(AirwayTruth, ANarrowingScalesItsPlaneByItsFactor) {
  const Mini& M = mini();
  AirwayTruthOptions o;
  o.narrowing = {{1, 0.5}, {kVelumPlane, 0.6}};
  const AirwayTruthBuilder b(M.airwayMm, M.t.tongue, M.restNodes, o);
  const std::vector<double> none = areasOnTemplatePlanes(b.surface(M.restNodes, 0.0), M.t);
  const std::vector<double> full = areasOnTemplatePlanes(b.surface(M.restNodes, 1.0), M.t);
  const std::vector<double> half = areasOnTemplatePlanes(b.surface(M.restNodes, 0.5), M.t);
  std::printf("narrowing: plane 1 %.1f -> %.1f (x%.3f), plane %d %.1f -> %.1f (x%.3f); at level 0.5 x%.3f and x%.3f\n", none[0], full[0],
              full[0] / none[0], kVelumPlane, none[kVelumPlane - 1], full[kVelumPlane - 1], full[kVelumPlane - 1] / none[kVelumPlane - 1],
              half[0] / none[0], half[kVelumPlane - 1] / none[kVelumPlane - 1]);
  // The template's planes and the rest centreline's arc length agree, so the factor is exact
  // up to the surface's resolution.
  EXPECT_NEAR(full[0] / none[0], 0.5, 0.02);
  EXPECT_NEAR(full[kVelumPlane - 1] / none[kVelumPlane - 1], 0.6, 0.02);
  EXPECT_NEAR(half[0] / none[0], 0.75, 0.02);
  for (int j : {4, 5, 6, 7, 8, 15, 16, 17, 18, 19}) EXPECT_NEAR(full[j] / none[j], 1.0, 0.01) << "plane " << j + 1;
  // The levels: none at TF 1, raised cosine to 1 at the full TF, 1 after.
  const std::vector<double> l = narrowingLevels(9, 3);
  EXPECT_EQ(l[0], 0.0);
  EXPECT_NEAR(l[1], 0.5, 1e-12);
  EXPECT_EQ(l[2], 1.0);
  EXPECT_EQ(l[8], 1.0);
}

TEST(AirwayTruth, BadNarrowingsAreInputErrors) {
  EXPECT_THROW(parseAirwayNarrowing("1-0.5"), InputError);
  EXPECT_THROW(parseAirwayNarrowing("21:0.5"), InputError);
  EXPECT_THROW(parseAirwayNarrowing("3:1.5"), InputError);
  EXPECT_THROW(parseAirwayNarrowing("3:0"), InputError);
  const std::vector<AirwayNarrowing> n = parseAirwayNarrowing("1:0.5,12:0.75");
  ASSERT_EQ(n.size(), 2u);
  EXPECT_EQ(n[1].plane, 12);
  EXPECT_EQ(n[1].scale, 0.75);
}

TEST(AirwayTruth, DatasetListsTheAirwayPerTfAndChecksIt) {
  namespace fs = std::filesystem;
  const std::string dir = (fs::temp_directory_path() / "orosim_airway_dataset").string();
  fs::remove_all(dir);
  fs::create_directories(dir + "/airway");
  core::TriMesh box;
  for (int i = 0; i < 8; ++i) box.vertices.push_back(core::Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1) * 40.0);
  box.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  core::SpeakerDataset d;
  d.name = "air";
  d.times = {0.0, 0.04};
  for (const std::string& c : core::requiredSurfaces()) {
    d.surfaces[c] = dir + "/" + c + ".obj";
    core::writeSurface(d.surfaces[c], box);
  }
  core::Image u;
  u.dims = {4, 4, 4};
  u.ncomp = 3;
  u.data.assign(u.numVoxels() * 3, 0.0f);
  for (int n = 1; n <= 2; ++n) {
    d.motionFields.push_back(dir + "/T_0" + std::to_string(n) + ".nii");
    core::writeNifti(d.motionFields.back(), u);
    d.airwaySurfaces.push_back(dir + "/airway/airway_0" + std::to_string(n) + ".ply");
    core::writeSurface(d.airwaySurfaces.back(), box);
  }
  d.airwayAreaFunction = dir + "/airway/area_function.csv";
  core::writeFileAtomic(d.airwayAreaFunction, "# order: lips-first\ntime_s,area_1_mm2,section_length_mm\n0,300,8\n0.04,290,8\n");
  core::writeDatasetManifest(d, dir);
  const core::SpeakerDataset r = core::readDataset(dir);
  ASSERT_EQ(r.airwaySurfaces.size(), 2u);
  EXPECT_EQ(fs::path(r.airwaySurfaces[1]).filename(), "airway_02.ply");
  EXPECT_EQ(fs::path(r.airwayAreaFunction).filename(), "area_function.csv");
  EXPECT_NO_THROW(core::validateDatasetData(r));
  // One surface per TF, or an error naming the key.
  nlohmann::json j = nlohmann::json::parse(core::readFileBytes(dir + "/manifest.json"));
  j["airway"]["surfaces"].erase(1);
  std::ofstream(dir + "/manifest.json") << j.dump(2);
  try {
    core::readDataset(dir);
    ADD_FAILURE() << "a missing airway surface was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("airway.surfaces"), std::string::npos) << e.what();
  }
  // A surface in metres is named with its file.
  core::writeDatasetManifest(d, dir);
  core::TriMesh metres = box;
  metres.scale(1e-3);
  core::writeSurface(d.airwaySurfaces[1], metres);
  try {
    core::validateDatasetData(core::readDataset(dir));
    ADD_FAILURE() << "an airway surface in metres was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("airway_02.ply"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("millimetres"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(AirwayTruth, TheModelsSkinAndTheCineTruthSeeTheSameTongueMotion) {
  // Second method: the model's skinned airway (src/airway, default weights) driven by the same
  // tongue translations. The two constructions share nothing but the rest geometry; over the
  // oral tongue both move the floor with the tongue and keep the roof, so the area changes
  // agree in sign and order (within a factor 3), and at rest they coincide. Measured: the
  // skin's vertices on the tongue move fully with it (+-30..57 mm^2 for 2 mm), the truth's air
  // follows with the fall-off over 8 mm from the current tongue, less on the way down
  // (+22..27, 0.45-0.69 of the skin's) than up (-29..-40, 0.67-0.95): a difference between
  // the model's airway and the measured one that the model cannot absorb, as with real data.
  const Mini& M = mini();
  const AirwayTruthBuilder b(M.airwayMm, M.t.tongue, M.restNodes, AirwayTruthOptions{});
  airway::SkinMesh skin = airway::makeAirwaySkin(M.t.surfaces.at("airway"), M.t.tongue, M.t.surfaces);
  const int tongue = skin.master("tongue");
  auto skinAreas = [&](const Vec3& dMm) {
    std::vector<Vec3> x = M.t.tongue.nodes;
    for (Vec3& p : x) p += dMm * 1e-3;
    skin.setFeNodes(tongue, x);
    skin.update();
    std::vector<double> a;
    for (const airway::CrossSection& c : airway::crossSections(skin.surface(), M.t.centreline, 20)) a.push_back(c.area * 1e6);
    return a;
  };
  const std::vector<double> s0 = skinAreas(Vec3::Zero()), sDown = skinAreas(Vec3(0, 0, -2)), sUp = skinAreas(Vec3(0, 0, 2));
  const std::vector<double> t0 = areasOnTemplatePlanes(b.surface(M.restNodes, 0.0), M.t);
  const std::vector<double> tDown = areasOnTemplatePlanes(b.surface(M.moved(Vec3(0, 0, -2)), 0.0), M.t);
  const std::vector<double> tUp = areasOnTemplatePlanes(b.surface(M.moved(Vec3(0, 0, 2)), 0.0), M.t);
  for (int j = 2; j < 8; ++j) {
    const double ds = sDown[j] - s0[j], dt = tDown[j] - t0[j], us = sUp[j] - s0[j], ut = tUp[j] - t0[j];
    std::printf("plane %d: tongue 2 mm down: skin %+.1f, cine truth %+.1f mm^2; 2 mm up: skin %+.1f, truth %+.1f mm^2\n", j + 1, ds, dt, us, ut);
    EXPECT_NEAR(t0[j] / s0[j], 1.0, 0.01) << "plane " << j + 1;
    EXPECT_GT(ds, 0.0) << "plane " << j + 1;
    EXPECT_LT(us, 0.0) << "plane " << j + 1;
    EXPECT_GT(dt / ds, 1 / 3.0) << "plane " << j + 1;
    EXPECT_LT(dt / ds, 3.0) << "plane " << j + 1;
    EXPECT_GT(ut / us, 1 / 3.0) << "plane " << j + 1;
    EXPECT_LT(ut / us, 3.0) << "plane " << j + 1;
  }
}
