// MRI-like sampling of a simulated truth: point location in a volume mesh, voxel grids over
// a box, material points of the voxels inside the tongue at TF1 (the Lagrangian grid of the
// tagged-MRI displacement fields T(1->n)), occupancy images of a deformed mesh (cine), and
// partial, noisy bone segmentations. Everything here works in mm.
#pragma once
#include <Eigen/Geometry>
#include <optional>
#include <random>
#include <vector>

#include "src/core/mesh.h"
#include "src/core/nifti.h"

namespace orosim::phantom {

// Finds the element containing a point (bucketed element boxes; natural coordinates by
// Newton). Positions given with `nodes` override the mesh's (a deformed configuration).
class MeshLocator {
 public:
  MeshLocator(const core::VolumeMesh& mesh, const std::vector<core::Vec3>& nodes);
  explicit MeshLocator(const core::VolumeMesh& mesh) : MeshLocator(mesh, mesh.nodes) {}
  std::optional<core::MaterialPoint> locate(const core::Vec3& x) const;

 private:
  const core::VolumeMesh& mesh_;
  core::VolumeMesh deformed_;
  Eigen::AlignedBox3d box_;
  Eigen::Vector3i n_;
  core::Vec3 cell_;
  std::vector<std::vector<int>> buckets_;
  std::vector<Eigen::AlignedBox3d> boxes_;  // per element (deformed), a cheap test before Newton
};

// A grid of voxel centres over `box` (mm) with the given spacing per axis: dims rounded up,
// origin at the box's min corner; the affine maps voxel indices to world mm.
core::Image makeGrid(const Eigen::AlignedBox3d& box, const core::Vec3& spacing, int ncomp);

// Position (nodes interpolated by the element's shape functions) of a material point.
core::Vec3 materialPosition(const core::VolumeMesh& mesh, const std::vector<core::Vec3>& nodes, const core::MaterialPoint& p);

// For every voxel of `grid` whose centre lies in the mesh: its material point; others empty.
std::vector<std::optional<core::MaterialPoint>> voxelMaterialPoints(const core::VolumeMesh& mesh, const core::Image& grid);

// Fraction of each voxel inside the (deformed) mesh, sampled at `sub`^3 points per voxel.
core::Image occupancy(const core::VolumeMesh& mesh, const std::vector<core::Vec3>& nodes, const core::Image& grid, int sub);

// A bone seen in part: drops the `missing` fraction of vertices with the largest projection
// on `direction`, keeps faces whose corners all remain, adds Gaussian noise (sigma, mm) to
// the kept vertices and `outliers` (fraction of the kept count) uniform points in the box
// grown by 5 mm (unreferenced vertices).
core::TriMesh partialSurface(const core::TriMesh& bone, const core::Vec3& direction, double missing, double outliers,
                             double sigma, std::mt19937& rng);

// Gaussian noise along the vertex normals (a segmentation's boundary uncertainty), mm.
core::TriMesh noisySurface(const core::TriMesh& s, double sigma, std::mt19937& rng);

}  // namespace orosim::phantom
