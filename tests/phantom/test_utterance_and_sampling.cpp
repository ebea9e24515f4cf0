// The ground-truth activation pattern and the MRI-like sampling pieces, against direct
// computations: pulses, point location (vs. EmbeddedPoint's exhaustive search), partial
// volumes (vs. the mesh volume), bone cropping counts.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fem/embedded_point.h"
#include "src/core/element_shape.h"
#include "src/core/error.h"
#include "src/core/surface_ops.h"
#include "src/phantom/sampling.h"
#include "src/phantom/utterance.h"
#include "src/template/generator.h"

using namespace orosim;
using namespace orosim::phantom;
using core::Vec3;

namespace {
const tmpl::Template& tmplMm() {
  static const tmpl::Template t = [] {
    tmpl::Template x = tmpl::generateTemplate(tmpl::TemplateParams{});
    x.tongue.scale(1e3);
    for (auto& [n, s] : x.surfaces) s.scale(1e3);
    return x;
  }();
  return t;
}
}  // namespace

TEST(Utterance, PulsesPeakBeforeTheKeyFrameAndVanishFarFromIt) {
  const Utterance u = agisUtterance(0.1, 0.05);
  const std::vector<std::string> ex = {"GGA", "TRANSM", "SM", "GH", "IL"};
  // GGA is active only for /@/ (key TF 8): peak at TF 8 - 1.5.
  const double peak = u.frameTime(8) - 1.5 * u.framePeriod;
  EXPECT_NEAR(u.activationsAt(ex, peak)[0], 0.1, 1e-12);
  EXPECT_EQ(u.activationsAt(ex, peak + 3.01 * u.framePeriod)[0], 0.0);
  EXPECT_EQ(u.activationsAt(ex, 0.0)[0], 0.0);  // rest at TF 1
  // IL is in no phoneme of the table; GH only in /s/ (TF 23).
  for (int tf = 1; tf <= 26; ++tf) EXPECT_EQ(u.activationsAt(ex, u.frameTime(tf))[4], 0.0);
  EXPECT_NEAR(u.activationsAt(ex, u.frameTime(23) - 1.5 * u.framePeriod)[3], 0.1, 1e-12);
  // C1: the derivative of the raised cosine vanishes at the peak and at the ends.
  const double e = 1e-6;
  EXPECT_NEAR((u.activationsAt(ex, peak + e)[0] - u.activationsAt(ex, peak - e)[0]) / (2 * e), 0.0, 1e-6);
  // Jaw closers of /i/ at the jaw level; the table's TRANS maps onto TRANSA/M/P.
  EXPECT_NEAR(u.activationsAt(ex, u.frameTime(14) - 1.5 * u.framePeriod)[2], 0.05, 1e-12);
  EXPECT_NEAR(u.activationsAt(ex, u.frameTime(10) - 1.5 * u.framePeriod)[1], 0.1, 1e-3);
}

TEST(Utterance, CompressionKeepsThePhonemeOrderAndValidationRejectsBadPatterns) {
  const Utterance c = compressUtterance(agisUtterance(), 9, 0.03);
  ASSERT_EQ(c.phonemes.size(), 4u);
  for (std::size_t i = 1; i < c.phonemes.size(); ++i) EXPECT_GT(c.phonemes[i].keyFrame, c.phonemes[i - 1].keyFrame);
  EXPECT_LE(c.phonemes.back().keyFrame, 9);
  EXPECT_NO_THROW(validateUtterance(c));
  Utterance bad = c;
  bad.phonemes[1].keyFrame = bad.phonemes[0].keyFrame;
  EXPECT_THROW(validateUtterance(bad), InputError);
  bad = c;
  bad.phonemes[0].levels["GGA"] = 1.5;
  EXPECT_THROW(validateUtterance(bad), InputError);
}

TEST(Utterance, AsymmetrySplitsLeftAndRightAroundTheBilateralLevel) {
  const Utterance u = agisUtterance(0.1, 0.05);
  const double t = u.frameTime(10) - 1.5 * u.framePeriod;  // the /g/ peak: GGP at 0.1
  const std::vector<double> a = sidedActivations(u, {"GGP_L", "GGP_R", "GGP", "SM_L", "IL_R"}, 0.3, t);
  EXPECT_NEAR(a[0], 0.13, 1e-12);
  EXPECT_NEAR(a[1], 0.07, 1e-12);
  EXPECT_NEAR(a[2], 0.1, 1e-12);  // an unsplit exciter keeps its level
  EXPECT_NEAR(a[3], 0.05 * 1.3, 1e-12);
  EXPECT_EQ(a[4], 0.0);
  EXPECT_EQ(sidedActivations(u, {"GGP_L"}, 0.0, t), u.activationsAt({"GGP"}, t));
}

TEST(Sampling, LocatorAgreesWithTheExhaustiveSearchAndReproducesThePoint) {
  const core::VolumeMesh& mesh = tmplMm().tongue;
  const MeshLocator loc(mesh);
  const Eigen::AlignedBox3d box = core::boundingBox(mesh.nodes);
  std::mt19937 rng(3);
  int inside = 0, agree = 0;
  double worst = 0;
  for (int i = 0; i < 400; ++i) {
    Vec3 x;
    for (int a = 0; a < 3; ++a) x[a] = std::uniform_real_distribution<double>(box.min()[a], box.max()[a])(rng);
    const auto p = loc.locate(x);
    bool exhaustive = true;
    try {
      fem::EmbeddedPoint::atReferencePosition(mesh, x, 1e-9);
    } catch (const InputError&) {
      exhaustive = false;
    }
    if (p) {
      ++inside;
      worst = std::max(worst, (materialPosition(mesh, mesh.nodes, *p) - x).norm());
    }
    agree += (p.has_value() == exhaustive);
  }
  std::printf("locator: %d of 400 random points inside the tongue, %d agree with the exhaustive search, worst %.2e mm\n",
              inside, agree, worst);
  EXPECT_GT(inside, 40);
  EXPECT_EQ(agree, 400);
  EXPECT_LT(worst, 1e-8);
}

TEST(Sampling, PartialVolumesAddUpToTheMeshVolume) {
  const core::VolumeMesh& mesh = tmplMm().tongue;
  double vol = 0;
  for (int e = 0; e < static_cast<int>(mesh.cells.size()); ++e) vol += core::cellVolume(mesh, e);
  Eigen::AlignedBox3d box = core::boundingBox(mesh.nodes);
  box.extend(box.min() - Vec3::Constant(4));
  box.extend(box.max() + Vec3::Constant(4));
  const core::Image grid = makeGrid(box, Vec3(1.875, 6.0, 1.875), 1);
  const core::Image occ = occupancy(mesh, mesh.nodes, grid, 3);
  double sampled = 0;
  for (float v : occ.data) sampled += v;
  sampled *= 1.875 * 6.0 * 1.875;
  std::printf("tongue volume %.0f mm^3, from 1.875 x 6 x 1.875 mm partial volumes %.0f mm^3 (%+.2f %%)\n", vol, sampled,
              100 * (sampled / vol - 1));
  EXPECT_NEAR(sampled / vol, 1.0, 0.02);
}

TEST(Sampling, PartialBonesKeepTheStatedFractionAndAddOutliers) {
  const core::TriMesh& bone = tmplMm().surfaces.at("mandible");
  std::mt19937 rng(9);
  const core::TriMesh p = partialSurface(bone, Vec3(0, 0, 1), 0.4, 0.1, 0.0, rng);
  const int kept = static_cast<int>(std::lround(0.6 * bone.vertices.size()));
  EXPECT_EQ(static_cast<int>(p.vertices.size()), kept + static_cast<int>(std::lround(0.1 * kept)));
  // The kept part lies below the cut along +z; every face references kept vertices only.
  double zcut = -1e300;
  for (int v = 0; v < kept; ++v) zcut = std::max(zcut, p.vertices[v][2]);
  int above = 0;
  for (const Vec3& v : bone.vertices) above += v[2] > zcut + 1e-9;
  EXPECT_NEAR(above, static_cast<int>(bone.vertices.size()) - kept, 1 + 0.01 * bone.vertices.size());
  for (const auto& f : p.faces)
    for (int v : f) EXPECT_LT(v, kept);
  EXPECT_THROW(partialSurface(bone, Vec3(0, 0, 1), 1.0, 0.1, 0.0, rng), InputError);
}
