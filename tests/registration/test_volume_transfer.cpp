// Volume transfer: on a regular hex grid (every interior node the average of the nodes it
// shares an element with) an affine boundary map is reproduced exactly inside; on the
// template tongue a translation is.
#include <gtest/gtest.h>

#include <cstdio>

#include "icp_test_util.h"
#include "registration/volume_transfer.h"
#include "src/core/error.h"

namespace orosim::registration {
namespace {

using core::Vec3;

core::VolumeMesh hexGrid(int n) {
  core::VolumeMesh m;
  const auto id = [n](int i, int j, int k) { return (k * (n + 1) + j) * (n + 1) + i; };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) m.nodes.push_back(Vec3(i, j, k));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        m.addCell(core::CellType::Hex8, {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                                         id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  return m;
}

TEST(VolumeTransfer, AffineBoundaryMapIsExactInsideRegularGrid) {
  const core::VolumeMesh grid = hexGrid(5);
  Eigen::Matrix3d A;
  A << 1.2, 0.1, -0.2, 0.05, 0.9, 0.1, 0.0, 0.2, 1.1;
  const Vec3 b(0.3, -0.2, 0.5);
  std::vector<Vec3> moved;
  for (const Vec3& v : grid.boundarySurface().vertices) moved.push_back(A * v + b);
  const VolumeTransferResult r = transferVolume(grid, moved);
  double err = 0;
  for (std::size_t n = 0; n < grid.nodes.size(); ++n) err = std::max(err, (r.mesh.nodes[n] - (A * grid.nodes[n] + b)).norm());
  std::printf("5^3 hex grid, affine boundary map: %zu boundary nodes, max node error %.2e\n", r.boundaryNodes.size(), err);
  EXPECT_EQ(r.boundaryNodes.size(), 6u * 16 + 12u * 4 + 8u);  // face, edge and corner nodes of a 6^3 lattice
  EXPECT_LT(err, 1e-12);
  EXPECT_THROW(transferVolume(grid, {Vec3::Zero()}), InputError);
  core::TriMesh stray = grid.boundarySurface();
  stray.vertices[3] += Vec3(0.5, 0, 0);
  EXPECT_THROW(boundaryNodeIds(grid, stray), InputError);
}

TEST(VolumeTransfer, TranslationOfTemplateTongueIsExact) {
  const core::VolumeMesh t = testing::tongueMm();
  const Vec3 d(2, -1, 3);
  std::vector<Vec3> moved = t.boundarySurface().vertices;
  for (Vec3& v : moved) v += d;
  const VolumeTransferResult r = transferVolume(t, moved);
  double err = 0;
  for (std::size_t n = 0; n < t.nodes.size(); ++n) err = std::max(err, (r.mesh.nodes[n] - t.nodes[n] - d).norm());
  std::printf("template tongue translated by |d| = %.3f mm: %zu interior nodes, max error %.2e mm\n", d.norm(),
              t.nodes.size() - r.boundaryNodes.size(), err);
  EXPECT_LT(err, 1e-10);
}

}  // namespace
}  // namespace orosim::registration
