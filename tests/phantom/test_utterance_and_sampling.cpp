// The ground-truth activation pattern and the MRI-like sampling pieces, against direct
// computations: pulses, point location (vs. EmbeddedPoint's exhaustive search), partial
// volumes (vs. the mesh volume), bone cropping counts.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fem/embedded_point.h"
#include "src/core/closest_point.h"
#include "src/core/element_shape.h"
#include "src/core/implicit_surface.h"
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

namespace {
// An axis-aligned box as 12 outward triangles.
core::TriMesh boxSurface(const Vec3& lo, const Vec3& hi) {
  core::TriMesh m;
  for (int c = 0; c < 8; ++c) m.vertices.emplace_back(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 4 ? hi.z() : lo.z());
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) m.faces.push_back({f[0], f[1], f[2]}), m.faces.push_back({f[0], f[2], f[3]});
  return m;
}
}  // namespace

// Line voxelisation of closed surfaces: a box whose faces lie exactly on sample lines (the
// tie rule counts each line once) has its volume to round-off; the tongue's boundary surface
// agrees voxel by voxel with the point-location occupancy of its FE mesh.
TEST(Sampling, SurfaceOccupancyIsExactOnLinesThroughEdgesAndMatchesTheMeshOccupancy) {
  // Voxels of 1 mm, 2 lines per axis at +-0.25 mm: x = 0.25 and 2.25 lie on sample lines.
  Eigen::AlignedBox3d gb(Vec3(-1, -1, -1), Vec3(4, 4, 4));
  const core::Image grid = makeGrid(gb, Vec3::Ones(), 1);
  const core::TriMesh box = boxSurface(Vec3(0.25, 0.25, 0.1), Vec3(2.25, 1.75, 1.3));
  const core::Image occ = occupancy(box, grid, 2);
  double sum = 0;
  for (float v : occ.data) sum += v;
  std::printf("box of %.3f mm^3 with faces on sample lines: occupancy sums to %.6f mm^3\n", core::enclosedVolume(box), sum);
  EXPECT_NEAR(sum, 2.0 * 1.5 * 1.2, 1e-5);
  // Voxel (2, 2, 2) spans 0.5..1.5 on each axis: its 4 lines are in, z 0.5..1.3 of them inside.
  EXPECT_NEAR(occ.at(2, 2, 2), 0.8, 1e-6);
  EXPECT_NEAR(occ.at(3, 2, 2), 0.4, 1e-6);  // x 1.5..2.5: the line at 2.25 is on the box's face, counted on one side only

  const core::VolumeMesh& mesh = tmplMm().tongue;
  const core::TriMesh surface = mesh.boundarySurface();
  Eigen::AlignedBox3d tb = core::boundingBox(mesh.nodes);
  tb.extend(tb.min() - Vec3::Constant(4));
  tb.extend(tb.max() + Vec3::Constant(4));
  const core::Image tg = makeGrid(tb, Vec3::Constant(1.875), 1);
  const core::Image a = occupancy(surface, tg, 4), b = occupancy(mesh, mesh.nodes, tg, 4);
  double sa = 0, sb = 0, diff = 0, worst = 0;
  for (std::size_t v = 0; v < a.data.size(); ++v) {
    sa += a.data[v], sb += b.data[v];
    diff += std::abs(a.data[v] - b.data[v]), worst = std::max(worst, double(std::abs(a.data[v] - b.data[v])));
  }
  const double vox = std::pow(1.875, 3), vol = core::enclosedVolume(surface);
  std::printf("tongue at 1.875 mm: surface lines %.1f mm^3, mesh points %.1f mm^3, enclosed volume %.1f mm^3; mean |difference| "
              "%.4f, worst %.3f of a voxel\n",
              sa * vox, sb * vox, vol, diff / a.data.size(), worst);
  EXPECT_NEAR(sa * vox / vol, 1.0, 2e-3);
  EXPECT_NEAR(sb / sa, 1.0, 0.01);
  EXPECT_LT(worst, 0.2);  // 4 x 4 lines against 4^3 points per voxel

  core::TriMesh open = box;
  open.faces.erase(open.faces.begin());  // half of the bottom: lines through it never enter
  EXPECT_THROW(occupancy(open, grid, 2), InputError);
  core::Image rotated = grid;
  rotated.affine(0, 1) = 0.1;
  EXPECT_THROW(occupancy(box, rotated, 2), InputError);
}

// Segmentation of a voxelised sphere (r = 8 mm at 1.875 mm voxels): the iso-surface of the
// partial volumes lies on the sphere to a fraction of a voxel, closed and outward. It lies
// about 0.1 mm inside: a convex surface fills less than half of the voxel it passes through
// (h^2 / 12 r = 0.04 mm) and the linear interpolation between voxel centres falls short of a
// curved profile (of the order of h^2 / 6 r = 0.07 mm), as a segmentation at this resolution would.
TEST(Sampling, IsoSurfaceOfAVoxelisedSphereLiesOnTheSphere) {
  const Vec3 c(1.3, -0.7, 2.1);
  const double r = 8;
  const core::TriMesh sphere = core::meshImplicit([&](const Vec3& x) { return (x - c).norm() - r; }, c - Vec3::Constant(r),
                                                  c + Vec3::Constant(r), 0.5);
  for (const double sigma : {0.0, 8.0}) {
    std::mt19937 rng(3);
    const core::TriMesh s = segmentedSurface(sphere, Vec3::Constant(1.875), sigma, rng);
    double mean = 0, worst = 0;
    for (const Vec3& v : s.vertices) {
      const double e = std::abs((v - c).norm() - r);
      mean += e, worst = std::max(worst, e);
    }
    mean /= s.vertices.size();
    const core::SurfaceTopology t = core::surfaceTopology(s);
    std::printf("sphere r = 8 mm segmented at 1.875 mm, cine noise %.0f: %zu vertices, radial error mean %.3f mm, worst %.3f; "
                "volume %.0f of %.0f mm^3\n",
                sigma, s.vertices.size(), mean, worst, core::enclosedVolume(s), 4.0 / 3 * M_PI * r * r * r);
    EXPECT_TRUE(t.watertight());
    EXPECT_TRUE(t.consistentlyOriented());
    EXPECT_GT(core::enclosedVolume(s), 0);
    EXPECT_LT(mean, sigma > 0 ? 0.2 : 0.15);
  }
  core::Image empty = makeGrid(Eigen::AlignedBox3d(Vec3::Zero(), Vec3::Constant(10)), Vec3::Ones(), 1);
  EXPECT_THROW(isoSurface(empty, 0.5), InputError);
  empty.at(0, 3, 3) = 1;  // on the border
  EXPECT_THROW(isoSurface(empty, 0.5), InputError);
}

// A sheet (the template's palate) made a solid: closed, outward, its volume area x depth for
// a gently curved sheet; the part of its segmentation facing like the sheet lies on it.
TEST(Sampling, SolidBehindASheetIsClosedAndItsSegmentationsFacingPartLiesOnTheSheet) {
  const core::TriMesh& palate = tmplMm().surfaces.at("palate");
  ASSERT_FALSE(core::surfaceTopology(palate).watertight());
  const core::TriMesh solid = solidBehind(palate, 4.0);
  const core::SurfaceTopology t = core::surfaceTopology(solid);
  EXPECT_TRUE(t.watertight());
  EXPECT_TRUE(t.consistentlyOriented());
  const double area = core::surfaceArea(palate), vol = core::enclosedVolume(solid);
  std::printf("palate solid 4 mm deep: volume %.0f mm^3, area x depth %.0f mm^3\n", vol, 4 * area);
  EXPECT_NEAR(vol / (4 * area), 1.0, 0.1);
  std::mt19937 rng(4);
  const core::TriMesh seg = facingPart(segmentedSurface(solid, Vec3::Constant(1.875), 0.0, rng), palate, 1.5, 60);
  const core::TriangleTree tree(palate);
  double mean = 0;
  for (const Vec3& v : seg.vertices) mean += tree.distance(v);
  mean /= seg.vertices.size();
  std::printf("its segmentation at 1.875 mm, the part facing like the sheet: %zu faces (area %.0f of %.0f mm^2), %.3f mm mean "
              "distance to the sheet\n",
              seg.faces.size(), core::surfaceArea(seg), area, mean);
  EXPECT_LT(mean, 0.25);
  EXPECT_NEAR(core::surfaceArea(seg) / area, 1.0, 0.15);
  EXPECT_THROW(solidBehind(palate, 0), InputError);
}
