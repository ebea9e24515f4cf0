// MRI-like sampling of a simulated truth: point location in a volume mesh, voxel grids over
// a box, material points of the voxels inside the tongue at TF1 (the Lagrangian grid of the
// tagged-MRI displacement fields T(1->n)), occupancy images of a deformed mesh (cine), and
// partial, noisy bone segmentations. Everything here works in mm.
#pragma once
#include <Eigen/Geometry>
#include <optional>
#include <random>
#include <vector>

#include "src/core/element_shape.h"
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
using core::materialPosition;

// For every voxel of `grid` whose centre lies in the mesh: its material point; others empty.
std::vector<std::optional<core::MaterialPoint>> voxelMaterialPoints(const core::VolumeMesh& mesh, const core::Image& grid);

// Fraction of each voxel inside the (deformed) mesh, sampled at `sub`^3 points per voxel.
core::Image occupancy(const core::VolumeMesh& mesh, const std::vector<core::Vec3>& nodes, const core::Image& grid, int sub);

// Fraction of each voxel of `grid` (axis-aligned: the affine's linear part diagonal) inside a
// closed, outward surface (mm): per voxel sub x sub lines along the grid's z axis, on each the
// exact inside length from the surface's crossings (winding number; a tie rule counts a line
// through an edge or a vertex once). Unlike the mesh overload, no point location: cheap
// enough for sub = 4 on a whole jaw. InputError for a rotated grid, sub < 1, or a surface that
// is not closed and consistently oriented (a line whose winding does not return to 0).
core::Image occupancy(const core::TriMesh& closedSurface, const core::Image& grid, int sub);

// The cine volumes' contrast (the phantom's): background and tissue intensities.
constexpr double kCineBackground = 60, kCineTissue = 200;
// The displacement fields are stored as int16 in steps of this many mm (scl_slope): 0.005 mm
// at worst, far below the fields' noise (0.3 mm by default), and a third of float32's bytes.
constexpr double kFieldStepMm = 0.01;
// In place: occupancy v -> background + (tissue - background) v with Rician noise of sigma
// (magnitude of a complex Gaussian), rounded to integers like the phantom's cine volumes.
void cineIntensities(core::Image& image, double sigma, std::mt19937& rng);

// The level set {image = level} of a scalar image (voxels above the level inside) as a closed
// outward surface (mm): marching tetrahedra (core::meshImplicit) over the trilinear
// interpolation of the voxel centres, at the shortest voxel edge. InputError when no voxel is
// above the level, or one on the image's border is (the object would be cut open).
core::TriMesh isoSurface(const core::Image& image, double level);

// A structure segmented from a cine-like volume: the closed surface voxelised at `spacing`
// (grid over its box plus two voxels, occupancy with sub = 4 lines per voxel and axis),
// cine intensities with Rician noise `cineNoise`, and the iso-surface halfway between
// background and tissue. mm.
core::TriMesh segmentedSurface(const core::TriMesh& closedSurface, const core::Vec3& spacing, double cineNoise, std::mt19937& rng);

// The solid of thickness `depth` behind an open, consistently oriented surface (on the side
// its normals point away from): the sheet, its copy offset by -depth along the vertex normals,
// and walls along its boundary. Closed and outward where depth stays under the sheet's
// curvature radius. For segmenting a sheet (the palate) like a solid.
core::TriMesh solidBehind(const core::TriMesh& sheet, double depth);

// The faces of `surface` whose centroid lies within maxDistance of `reference` and whose
// normal is within maxAngleDeg of the reference face's normal there (re-indexed, unused
// vertices dropped): the side of a segmented solidBehind(sheet) that the sheet describes.
core::TriMesh facingPart(const core::TriMesh& surface, const core::TriMesh& reference, double maxDistance, double maxAngleDeg);

// A bone seen in part: drops the `missing` fraction of vertices with the largest projection
// on `direction`, keeps faces whose corners all remain, adds Gaussian noise (sigma, mm) to
// the kept vertices and `outliers` (fraction of the kept count) uniform points in the box
// grown by 5 mm (unreferenced vertices).
core::TriMesh partialSurface(const core::TriMesh& bone, const core::Vec3& direction, double missing, double outliers,
                             double sigma, std::mt19937& rng);

// Gaussian noise along the vertex normals (a segmentation's boundary uncertainty), mm.
core::TriMesh noisySurface(const core::TriMesh& s, double sigma, std::mt19937& rng);

}  // namespace orosim::phantom
