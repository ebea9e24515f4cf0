// The whole registration (registerSpeaker): a known smooth random warp of the template's own
// geometry is recovered (surfaces < 0.3 mm; muscle points, landmarks and fibres against the
// warp itself), and the registered model is complete: every bundle, fibre field, attachment,
// muscle and exciter survives, it loads from disk, and it runs a forward simulation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "icp_test_util.h"
#include "registration/surface_distance.h"
#include "speaker_test_util.h"
#include "src/core/model_loader.h"
#include "src/core/surface_ops.h"
#include "src/model/coupled_model.h"

namespace orosim::registration {
namespace {

using core::Vec3;
using testing::GaussianWarp;

// The template's vertices in mm (for the warp's centres and normalisation).
std::vector<Vec3> allVerticesMm(const core::LoadedModel& m) {
  std::vector<Vec3> v;
  for (const auto& [n, c] : m.components)
    for (const Vec3& p : c.nodes) v.push_back(1000 * p);
  for (const auto& [n, s] : m.bodySurfaces)
    for (const Vec3& p : s.vertices) v.push_back(1000 * p);
  return v;
}

struct Warped {
  std::vector<SpeakerSurface> surfaces;
  std::map<std::string, core::TriMesh> truth;  // mm
};

Warped warpedSpeaker(const core::LoadedModel& t, const GaussianWarp& w, double scale) {
  Warped s;
  const auto add = [&](const std::string& name, bool partial) {
    core::TriMesh m = testing::entitySurface(t, name);
    for (Vec3& v : m.vertices) v = scale * w(v);
    s.truth[name] = m;
    s.surfaces.push_back({name, "warped/" + name + ".ply", m, partial});
  };
  add("tongue", false);
  add("palate", false);
  add("airway", false);
  add("mandible", true);  // bones go through CPD completion as in a real dataset (here complete)
  add("hyoid", true);
  return s;
}

double angleDeg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / M_PI;
}

class KnownWarp : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const core::LoadedModel& t = testing::checkedInTemplate();
    warp_ = new GaussianWarp(allVerticesMm(t), 10, 25, 3.0, 41);
    speaker_ = new Warped(warpedSpeaker(t, *warp_, kScale));
    result_ = new SpeakerRegistrationResult(registerSpeaker(t, speaker_->surfaces));
    std::printf("known warp (10 Gaussian bumps, sigma 25 mm, 3 mm mean, then x %.2f):\n", kScale);
    testing::printReport(result_->report);
  }
  static void TearDownTestSuite() {
    delete result_, delete speaker_, delete warp_;
    result_ = nullptr, speaker_ = nullptr, warp_ = nullptr;
  }
  static void SurfacesAreRecoveredWithinAThirdOfAMillimetre();
  static void MeshQualityIsKeptAndNothingInverts();
  static void FunctionalityFollowsTheWarp();
  static void EveryFunctionalEntitySurvivesOnDiskAndTheModelSimulates();
  static Vec3 truth(const Vec3& pSI) { return kScale * (*warp_)(1000 * pSI) / 1000; }  // m -> m
  static constexpr double kScale = 1.04;
  static GaussianWarp* warp_;
  static Warped* speaker_;
  static SpeakerRegistrationResult* result_;
};
GaussianWarp* KnownWarp::warp_ = nullptr;
Warped* KnownWarp::speaker_ = nullptr;
SpeakerRegistrationResult* KnownWarp::result_ = nullptr;

void KnownWarp::SurfacesAreRecoveredWithinAThirdOfAMillimetre() {
  const core::LoadedModel& m = result_->model;
  const core::LoadedModel& t = testing::checkedInTemplate();
  testing::printSeedComparison();
  for (const auto& [name, truthMesh] : speaker_->truth) {
    const SurfaceDistanceStats before = surfaceDistance(testing::entitySurface(t, name), truthMesh);
    const SurfaceDistanceStats after = surfaceDistance(testing::entitySurface(m, name), truthMesh);
    std::printf("  %-9s mean symmetric surface distance to the warped truth %.3f -> %.3f mm (max %.3f)\n", name.c_str(),
                before.symmetricMean, after.symmetricMean, after.max);
    EXPECT_LT(after.symmetricMean, 0.3) << name;
    EXPECT_LT(after.symmetricMean, 0.25 * before.symmetricMean) << name;
  }
  // Followers (no speaker surface): the warp applied to them is the truth.
  for (const std::string name : {"pharynx_wall", "maxilla", "eminence_L"}) {
    core::TriMesh rest = testing::entitySurface(t, name), truthMesh = rest;
    for (Vec3& v : truthMesh.vertices) v = kScale * (*warp_)(v);
    const core::TriMesh got = testing::entitySurface(m, name);
    double err = 0, moved = 0;
    for (std::size_t k = 0; k < got.vertices.size(); ++k)
      err += (got.vertices[k] - truthMesh.vertices[k]).norm(), moved += (truthMesh.vertices[k] - rest.vertices[k]).norm();
    err /= got.vertices.size(), moved /= got.vertices.size();
    std::printf("  follower %-12s mean vertex error against the warp %.3f mm (the warp moves it %.3f mm)\n", name.c_str(), err,
                moved);
    EXPECT_LT(err, 0.25 * moved) << name;
  }
}

void KnownWarp::MeshQualityIsKeptAndNothingInverts() {
  const auto& hs = result_->report.quality.at("tongue");
  ASSERT_EQ(hs.size(), 3u);
  EXPECT_EQ(hs.back().inverted, 0);
  EXPECT_EQ(hs.back().failing, 0);
  EXPECT_GE(hs.back().mean, hs.front().mean);
  // Independent of the report: the model's own mesh.
  const core::QualitySummary q = core::summarizeQuality(result_->model.components.at("tongue"));
  EXPECT_EQ(q.inverted, 0);
  EXPECT_NEAR(q.shape.mean, hs.back().mean, 1e-12);
}

void KnownWarp::FunctionalityFollowsTheWarp() {
  const core::LoadedModel& t = testing::checkedInTemplate();
  const core::LoadedModel& m = result_->model;
  // Muscle attachment points (point-to-point muscles) against the warp of the template's.
  // Points on the bodies and skull points within 10 mm of the template's vertices are inside
  // the region the speaker's surfaces describe; farther skull points (temporal fossa,
  // mastoid) are extrapolated, and the warp there is itself an assumption: reported only.
  std::vector<Vec3> anatomy;
  for (const Vec3& v : allVerticesMm(t)) anatomy.push_back(v);
  for (const auto& [name, s] : t.surfaces)
    for (const Vec3& v : s.vertices) anatomy.push_back(1000 * v);
  const auto nearestMm = [&](const Vec3& pSI) {
    double d = 1e300;
    for (const Vec3& v : anatomy) d = std::min(d, (v - 1000 * pSI).norm());
    return d;
  };
  double sum = 0, worst = 0, moved = 0, farSum = 0, farWorst = 0;
  int n = 0, nFar = 0;
  ASSERT_EQ(m.spec.muscles.size(), t.spec.muscles.size());
  for (std::size_t k = 0; k < t.spec.muscles.size(); ++k)
    for (const auto& [a, b] : {std::pair{t.spec.muscles[k].origin, m.spec.muscles[k].origin},
                               std::pair{t.spec.muscles[k].insertion, m.spec.muscles[k].insertion}}) {
      const double e = 1000 * (b.point - truth(a.point)).norm();
      if (a.body == "ground" && nearestMm(a.point) > 10) {
        farSum += e, farWorst = std::max(farWorst, e), ++nFar;
        continue;
      }
      sum += e, worst = std::max(worst, e), moved += 1000 * (truth(a.point) - a.point).norm(), ++n;
    }
  std::printf("  muscle origins and insertions near the anatomy (%d): mean error %.3f mm, worst %.3f mm (the warp moves them "
              "%.3f mm); %d skull points farther than 10 mm from it: mean %.3f, worst %.3f mm\n",
              n, sum / n, worst, moved / n, nFar, nFar ? farSum / nFar : 0.0, farWorst);
  EXPECT_LT(sum / n, 0.5);
  EXPECT_LT(worst, 2.0);
  // Landmarks and markers of the bodies.
  double lsum = 0, lworst = 0;
  int ln = 0;
  for (std::size_t b = 0; b < t.spec.bodies.size(); ++b)
    for (const auto& [name, p] : t.spec.bodies[b].landmarks) {
      const double e = 1000 * (m.spec.bodies[b].landmarks.at(name) - truth(p)).norm();
      lsum += e, lworst = std::max(lworst, e), ++ln;
    }
  std::printf("  landmarks (%d): mean error %.3f mm, worst %.3f mm\n", ln, lsum / ln, lworst);
  EXPECT_LT(lsum / ln, 0.5);
  // TMJ condyles.
  for (std::size_t j = 0; j < t.spec.joints.size(); ++j)
    if (t.spec.joints[j].type == "tmj") {
      const double e = 1000 * (m.spec.joints[j].condyle - truth(t.spec.joints[j].condyle)).norm();
      std::printf("  %s condyle error %.3f mm, eminence angle %.2f -> %.2f deg\n", t.spec.joints[j].name.c_str(), e,
                  t.spec.joints[j].eminenceAngleDeg, m.spec.joints[j].eminenceAngleDeg);
      EXPECT_LT(e, 1.0);
      EXPECT_NEAR(m.spec.joints[j].eminenceNormal.norm(), 1.0, 1e-12);
    }
  // Fibres: the warp's own push-forward at each element centre (finite-difference Jacobian).
  const core::VolumeMesh& rest = t.components.at("tongue");
  const core::VolumeMesh& reg = m.components.at("tongue");
  double fsum = 0, fworst = 0;
  int fn = 0, fields = 0;
  for (const auto& [name, f] : rest.cellData) {
    if (name.rfind("fibre:", 0) != 0) continue;
    ++fields;
    ASSERT_TRUE(reg.cellData.count(name)) << name;
    for (std::size_t e = 0; e < rest.cells.size(); ++e) {
      const Vec3 a = f.vec(e);
      if (a.norm() == 0) {
        EXPECT_EQ(reg.cellData.at(name).vec(e).norm(), 0.0);
        continue;
      }
      Vec3 c = Vec3::Zero();
      for (int k = 0; k < rest.cells[e].size(); ++k) c += 1000 * rest.nodes[rest.cells[e][k]];
      c /= rest.cells[e].size();
      const double h = 1e-3;
      const Vec3 expect = kScale * ((*warp_)(c + h * a) - (*warp_)(c - h * a));
      const Vec3 got = reg.cellData.at(name).vec(e);
      EXPECT_NEAR(got.norm(), 1.0, 1e-12);
      const double ang = angleDeg(got, expect);
      fsum += ang, fworst = std::max(fworst, ang), ++fn;
    }
  }
  std::printf("  fibre directions (%d fields, %d element values): mean angle to the warp's push-forward %.2f deg, worst %.2f\n",
              fields, fn, fsum / fn, fworst);
  // The registration cannot see tangential sliding of the surface, so element shapes (and
  // fibres) differ a little from the warp's: measured 2.5 deg mean.
  EXPECT_LT(fsum / fn, 4.0);
  // The centreline follows the airway.
  double csum = 0;
  for (std::size_t k = 0; k < t.centreline.size(); ++k) csum += 1000 * (m.centreline[k] - truth(t.centreline[k])).norm();
  std::printf("  centreline (%zu points): mean error %.3f mm\n", t.centreline.size(), csum / t.centreline.size());
  EXPECT_LT(csum / t.centreline.size(), 1.0);
}

void KnownWarp::EveryFunctionalEntitySurvivesOnDiskAndTheModelSimulates() {
  const core::LoadedModel& t = testing::checkedInTemplate();
  const core::LoadedModel& m = result_->model;
  const std::string dir = (std::filesystem::temp_directory_path() / "orosim_reg_test_written").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  writeModelDirectory(m, dir);
  writeRegistrationReport(result_->report, dir);
  const core::LoadedModel back = core::loadModel(dir + "/model.json");  // the loader's own cross checks
  for (const char* f : {"registration.json", "registration_errors.csv", "element_quality.csv", "element_quality.svg"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  std::filesystem::remove_all(dir);
  ASSERT_EQ(back.spec.components.size(), t.spec.components.size());
  for (std::size_t c = 0; c < t.spec.components.size(); ++c) {
    const auto& tb = t.spec.components[c].bundles;
    const auto& bb = back.spec.components[c].bundles;
    ASSERT_EQ(bb.size(), tb.size());
    const core::VolumeMesh& tm = t.components.at(t.spec.components[c].name);
    const core::VolumeMesh& bm = back.components.at(t.spec.components[c].name);
    for (std::size_t b = 0; b < tb.size(); ++b) {
      EXPECT_EQ(bb[b].name, tb[b].name);
      EXPECT_EQ(bm.elementSets.at(bb[b].elementSet), tm.elementSets.at(tb[b].elementSet)) << tb[b].name;
      EXPECT_TRUE(bm.cellData.count(bb[b].fibreField)) << tb[b].fibreField;
    }
    EXPECT_EQ(bm.nodeSets, tm.nodeSets);
    for (std::size_t k = 0; k < bm.nodes.size(); ++k) EXPECT_LT((bm.nodes[k] - m.components.at(t.spec.components[c].name).nodes[k]).norm(), 1e-9);
  }
  EXPECT_EQ(back.spec.muscles.size(), t.spec.muscles.size());
  EXPECT_EQ(back.spec.exciters.size(), t.spec.exciters.size());
  for (std::size_t k = 0; k < t.spec.exciters.size(); ++k) EXPECT_EQ(back.spec.exciters[k].targets, t.spec.exciters[k].targets);
  EXPECT_EQ(back.spec.attachments.size(), t.spec.attachments.size());
  EXPECT_EQ(back.spec.joints.size(), t.spec.joints.size());
  EXPECT_EQ(back.spec.surfaces.size(), t.spec.surfaces.size());
  EXPECT_EQ(back.centreline.size(), t.centreline.size());
  EXPECT_EQ(back.spec.pointSets.size(), t.spec.pointSets.size());
  const FunctionalityTransferReport& f = result_->report.functionality;
  EXPECT_EQ(f.muscles, static_cast<int>(t.spec.muscles.size()));
  EXPECT_EQ(f.attachments, static_cast<int>(t.spec.attachments.size()));

  // A short forward simulation of the registered model (the coupling issue's system), the
  // loaded-from-disk copy, against the same simulation of the template: it runs, stays
  // finite, and moves like the template does (the speaker is the template 4 % larger).
  const auto run = [](const core::LoadedModel& model, double& maxMove, double& constraint) {
    model::CoupledModel sim(model);
    sim.initialize();
    std::vector<double> a(sim.exciters().size(), 0.0);
    for (const auto& [name, v] : {std::pair{"GGP", 0.2}, std::pair{"GH", 0.1}, std::pair{"AT", 0.02}}) {
      const int k = sim.exciters().index(name);
      ASSERT_GE(k, 0) << name;
      a[k] = v;
    }
    const Eigen::VectorXd x0 = sim.solver().positions();
    constraint = 0;
    for (int s = 0; s < 5; ++s) constraint = std::max(constraint, sim.step(0.01, a).constraintError);
    const Eigen::VectorXd x1 = sim.solver().positions();
    ASSERT_TRUE(x1.allFinite());
    maxMove = (x1 - x0).cwiseAbs().maxCoeff();
  };
  double moveReg = 0, moveTpl = 0, cReg = 0, cTpl = 0;
  run(back, moveReg, cReg);
  run(t, moveTpl, cTpl);
  std::printf("  forward simulation, 5 steps of 10 ms (GGP 0.2, GH 0.1, AT 0.02): largest node motion %.3f mm registered, "
              "%.3f mm template; constraint error %.1e / %.1e m\n",
              1000 * moveReg, 1000 * moveTpl, cReg, cTpl);
  EXPECT_LT(cReg, 1e-9);
  EXPECT_GT(moveReg, 0.5 * moveTpl);
  EXPECT_LT(moveReg, 2.0 * moveTpl);
}

// One test for all checks: under ctest every test is its own process, and the registration
// in SetUpTestSuite (about 30 s) would run once per test.
TEST_F(KnownWarp, RecoveredQualityKeptFunctionalityCompleteAndSimulates) {
  {
    SCOPED_TRACE("SurfacesAreRecoveredWithinAThirdOfAMillimetre");
    SurfacesAreRecoveredWithinAThirdOfAMillimetre();
  }
  {
    SCOPED_TRACE("MeshQualityIsKeptAndNothingInverts");
    MeshQualityIsKeptAndNothingInverts();
  }
  {
    SCOPED_TRACE("FunctionalityFollowsTheWarp");
    FunctionalityFollowsTheWarp();
  }
  {
    SCOPED_TRACE("EveryFunctionalEntitySurvivesOnDiskAndTheModelSimulates");
    EveryFunctionalEntitySurvivesOnDiskAndTheModelSimulates();
  }
}

// A speaker given in another lab's axes: the known-warp speaker turned (and moved 80 mm) is
// registered with the orientation search within the known warp's bound of the turned truth,
// and the model's gravity turns with it. From the identity alone (orientationSearch off) the
// same pre-alignment ends far off (SimilarityIcp.OrientationSearchAlignsTurnedAxesLikeTheUnturned).
class TurnedAxes : public ::testing::TestWithParam<std::string> {};

Eigen::Matrix3d turn(const std::string& name) {
  const auto aa = [](double deg, const Vec3& axis) { return Eigen::AngleAxisd(deg * M_PI / 180, axis.normalized()).toRotationMatrix(); };
  if (name == "HalfTurnAboutZ") return aa(180, Vec3::UnitZ());  // ArtiSynth's axes: x posterior, y right
  if (name == "QuarterTurnAboutY") return aa(90, Vec3::UnitY());  // x and z exchanged: supine axes
  return aa(20, Vec3(1, 2, -1)) * aa(90, Vec3::UnitX()) * aa(90, Vec3::UnitZ());  // two quarter turns, 20 deg oblique
}

TEST_P(TurnedAxes, KnownWarpInTurnedAxesIsRecoveredWithinAThirdOfAMillimetre) {
  const core::LoadedModel& t = testing::checkedInTemplate();
  const GaussianWarp warp(allVerticesMm(t), 10, 25, 3.0, 41);
  Warped s = warpedSpeaker(t, warp, 1.04);
  const Eigen::Matrix3d R = turn(GetParam());
  const Vec3 shift(40, -50, 50);
  const auto move = [&](core::TriMesh& m) {
    for (Vec3& v : m.vertices) v = R * v + shift;
  };
  for (SpeakerSurface& sp : s.surfaces) move(sp.mesh);
  for (auto& [name, m] : s.truth) move(m);
  const SpeakerRegistrationResult r = registerSpeaker(t, s.surfaces);
  const RegistrationReport& rep = r.report;
  const auto deg = [](const Eigen::Matrix3d& A) { return Eigen::AngleAxisd(A).angle() * 180 / M_PI; };
  std::printf("known warp turned (%s): pre-alignment from %d candidates, start %.1f deg from the turn, result %.2f deg from it, "
              "scale %.4f; %.1f s\n",
              GetParam().c_str(), rep.preAlignmentCandidates, deg(rep.preAlignmentStart.R * R.transpose()),
              deg(rep.preAlignment.R * R.transpose()), rep.preAlignment.s, rep.seconds.at("total"));
  testing::printReport(rep);
  for (const auto& [name, truthMesh] : s.truth) {
    const SurfaceDistanceStats after = surfaceDistance(testing::entitySurface(r.model, name), truthMesh);
    std::printf("  %-9s mean symmetric surface distance to the turned truth %.3f mm (max %.3f)\n", name.c_str(), after.symmetricMean,
                after.max);
    EXPECT_LT(after.symmetricMean, 0.3) << name;
  }
  EXPECT_LT(deg(rep.preAlignment.R * R.transpose()), 5);  // the warp tilts the best similarity a little
  // Gravity turns with the quarter and half turns (the oblique 20 deg are posture, not axes).
  Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
  for (const Eigen::Matrix3d& A : axisRotations())
    if (deg(A * R.transpose()) < 45) Q = A;
  std::printf("  gravity (%.2f %.2f %.2f), the template's turned by the axis part of the turn (%.2f %.2f %.2f)\n", r.model.spec.gravity.x(),
              r.model.spec.gravity.y(), r.model.spec.gravity.z(), (Q * t.spec.gravity).x(), (Q * t.spec.gravity).y(), (Q * t.spec.gravity).z());
  EXPECT_LT((r.model.spec.gravity - Q * t.spec.gravity).norm(), 1e-12);
  const auto& hs = rep.quality.at("tongue");
  EXPECT_EQ(hs.back().inverted, 0);
  EXPECT_EQ(hs.back().failing, 0);
}

INSTANTIATE_TEST_SUITE_P(Lab, TurnedAxes, ::testing::Values("HalfTurnAboutZ", "QuarterTurnAboutY", "ObliqueAfterTwoQuarterTurns"),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

}  // namespace
}  // namespace orosim::registration
