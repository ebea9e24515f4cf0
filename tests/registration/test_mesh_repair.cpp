// Mesh repair: a deliberately distorted template tongue (interior nodes jittered until many
// elements fail the floors, some inverted) is repaired to pass them with the surface fixed;
// the whole pipeline (ICP + ASAP to a warped tongue, volume transfer, repair) ends with no
// element under the floor and a mean quality no lower than the template's; and the template
// is registered to the ArtiSynth tongue when that reference is present.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <random>

#include "icp_test_util.h"
#include "registration/icp_asap.h"
#include "registration/mesh_repair.h"
#include "registration/surface_distance.h"
#include "registration/volume_transfer.h"
#include "src/core/io_surface.h"
#include "src/core/surface_ops.h"

namespace orosim::registration {
namespace {

using core::Vec3;

void printSummary(const char* what, const core::QualitySummary& s) {
  std::printf("  %s: %d elements, %d inverted, shape min %.3f mean %.4f (%d < floor), scaled Jacobian min %.3f (%d < floor), "
              "Jacobian ratio min %.3f (%d < floor)\n",
              what, s.elements, s.inverted, s.shape.min, s.shape.mean, s.shape.beyondLimit, s.scaledJacobian.min,
              s.scaledJacobian.beyondLimit, s.jacobianRatio.min, s.jacobianRatio.beyondLimit);
}

TEST(MeshRepair, DistortedTongueIsRepairedToPassTheFloors) {
  core::VolumeMesh m = testing::generatedTemplate().tongue;  // m
  const core::TriMesh surface = m.boundarySurface();
  const std::vector<int> onSurface = boundaryNodeIds(m, surface);
  std::vector<char> fixed(m.nodes.size(), 0);
  for (int n : onSurface) fixed[n] = 1;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t n = 0; n < m.nodes.size(); ++n)
    if (!fixed[n]) m.nodes[n] += 2.5e-3 * Vec3(u(rng), u(rng), u(rng));  // up to 2.5 mm a coordinate
  const MeshRepairReport r = repairMesh(m, nullptr);
  std::printf("distorted tongue: %d failing before, %d after, %d sweeps, %d node moves, %d patch smoothings\n", r.failingBefore,
              r.failingAfter, r.sweeps, r.nodeMoves, r.patchSmoothings);
  printSummary("before", r.before);
  printSummary("after ", r.after);
  EXPECT_GT(r.failingBefore, 20);
  EXPECT_GT(r.before.inverted, 0);
  EXPECT_EQ(r.failingAfter, 0);
  EXPECT_EQ(r.after.inverted, 0);
  EXPECT_GE(r.after.shape.min, 0.2);
  EXPECT_GE(r.after.scaledJacobian.min, 0.2);
  // The surface did not move.
  const core::TriMesh after = m.boundarySurface();
  double moved = 0;
  for (std::size_t k = 0; k < surface.vertices.size(); ++k) moved = std::max(moved, (after.vertices[k] - surface.vertices[k]).norm());
  EXPECT_EQ(moved, 0.0);
  EXPECT_NO_THROW(requireRepaired(r, "distorted tongue"));
}

// ICP + ASAP of `tmpl` (mm) onto `target`, volume transfer and repair; returns the report.
MeshRepairReport registerAndRepair(const core::VolumeMesh& tmpl, const core::TriMesh& target, core::VolumeMesh& out,
                                   double& meanDistance, double tolerance, const IcpAsapOptions& icpOptions = {}) {
  const IcpAsapResult icp = registerIcpAsap(tmpl.boundarySurface(), target, icpOptions);
  VolumeTransferResult vt = transferVolume(tmpl, icp.surface.vertices);
  MeshRepairOptions o;
  o.surfaceTolerance = tolerance;  // mm
  o.polishSweeps = 6;
  const MeshRepairReport r = repairMesh(vt.mesh, &target, o);
  meanDistance = surfaceDistance(vt.mesh.boundarySurface(), target).symmetricMean;
  std::printf("  transfer: mean boundary displacement %.3f mm, interior %.3f mm; repair: %d failing before, %d after, "
              "%d sweeps, %d moves, surface nodes moved stay within %.3f mm of the target\n",
              vt.meanBoundaryDisplacement, vt.meanInteriorDisplacement, r.failingBefore, r.failingAfter, r.sweeps, r.nodeMoves,
              r.maxSurfaceDistance);
  out = std::move(vt.mesh);
  return r;
}

TEST(MeshRepair, WarpedTonguePipelineKeepsQuality) {
  const core::VolumeMesh tmpl = testing::tongueMm();
  const core::QualitySummary q0 = core::summarizeQuality(tmpl);
  const testing::GaussianWarp warp(tmpl.boundarySurface().vertices, 8, 20.0, 3.0, 11);
  const core::TriMesh target = warp(tmpl.boundarySurface());
  core::VolumeMesh out;
  double dist = 0;
  const MeshRepairReport r = registerAndRepair(tmpl, target, out, dist, 0.1);
  printSummary("template ", q0);
  printSummary("transfer ", r.before);
  printSummary("repaired ", r.after);
  std::printf("warped tongue: mean symmetric surface distance after repair %.4f mm\n", dist);
  EXPECT_EQ(r.after.inverted, 0);
  EXPECT_EQ(r.failingAfter, 0);
  EXPECT_GE(r.after.shape.mean, q0.shape.mean);
  EXPECT_LT(dist, 0.3);
  EXPECT_LE(r.maxSurfaceDistance, 0.1 + 1e-9);
}

TEST(MeshRepair, TemplateRegisteredToArtiSynthTongue) {
  const std::string path = "/work/shared/reference/artisynth/tongueSurface.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  core::TriMesh target = core::readSurface(path);
  target.scale(1000);  // the file is in metres (extent about 0.06)
  const double volume = core::enclosedVolume(target);
  ASSERT_GT(volume, 0);  // outward-oriented, as the correspondences need
  const core::VolumeMesh tmpl = testing::tongueMm();
  const SimilarityIcpResult pre = alignSimilarity(tmpl.boundarySurface(), target);
  core::VolumeMesh aligned = tmpl;
  for (Vec3& v : aligned.nodes) v = pre.transform(v);
  const IcpAsapResult icp = registerIcpAsap(aligned.boundarySurface(), target);
  MeshRepairOptions o;
  o.surfaceTolerance = 0.5;  // mm
  const TransferAndRepairResult tr = transferAndRepair(aligned, icp, target, o);
  const MeshRepairReport& r = tr.repair;
  std::string tried;
  for (int f : tr.failingByLevel) tried += " " + std::to_string(f);
  const double icpDist = surfaceDistance(core::TriMesh{icp.levelVertices[tr.level], icp.surface.faces}, target).symmetricMean;
  const double dist = surfaceDistance(tr.transfer.mesh.boundarySurface(), target).symmetricMean;
  std::printf("ArtiSynth tongue: %zu vertices, volume %.0f mm^3; similarity pre-alignment scale %.3f, mean distance %.3f mm; "
              "ICP + ASAP %.3f mm at the most relaxed level; elements failing after repair, levels tried from relaxed:%s; level %d "
              "(wASAP %g) used: %.3f mm after ICP, %.3f mm after repair (moved surface nodes within %.3f mm)\n",
              target.vertices.size(), volume, pre.transform.s, pre.meanDistance,
              surfaceDistance(icp.surface, target).symmetricMean, tried.c_str(), tr.level,
              IcpAsapOptions{}.asapSchedule[tr.level], icpDist, dist, r.maxSurfaceDistance);
  printSummary("transfer", r.before);
  printSummary("repaired", r.after);
  EXPECT_EQ(r.failingAfter, 0);
  EXPECT_EQ(r.after.inverted, 0);
  EXPECT_LT(dist, 1.0);
  EXPECT_LE(r.maxSurfaceDistance, 0.5 + 1e-9);
}

}  // namespace
}  // namespace orosim::registration
