// A dense displacement field u on a voxel grid: the map x -> x + u(x) in world coordinates
// (mm), stored as a 3-component core::Image (NIfTI vector image, voxel->world affine in mm,
// displacement components in mm along the world axes). Trilinear interpolation anywhere in
// world space, its exact spatial gradient, per-voxel central-difference gradients and the
// Jacobian determinant det(I + grad u) of x -> x + u(x).
//
// Outside the grid (continuous voxel index outside [0, n-1] on an axis) the field follows
// its OutsidePolicy: Edge (default) clamps the index onto the grid, i.e. the value of the
// nearest boundary point, with a zero derivative along each clamped axis; Throw raises an
// InputError naming the field, the point and the grid's index range.
#pragma once
#include <Eigen/Core>
#include <array>
#include <functional>
#include <string>

#include "src/core/nifti.h"

namespace orosim::motion {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Index3 = std::array<int, 3>;

enum class OutsidePolicy { Edge, Throw };

class DisplacementField {
 public:
  // `image` must have ncomp = 3, every dimension >= 2, finite values and an invertible
  // affine (InputError naming `name` otherwise). Values are mm.
  DisplacementField(core::Image image, std::string name, OutsidePolicy outside = OutsidePolicy::Edge);
  // A zero field on the grid (dims, affine), e.g. to fill voxel by voxel.
  static DisplacementField zeros(const Index3& dims, const Eigen::Matrix4d& affine, std::string name);
  // u sampled at every voxel centre of the grid.
  static DisplacementField fromFunction(const Index3& dims, const Eigen::Matrix4d& affine, std::string name,
                                        const std::function<Vec3(const Vec3&)>& u);
  // readNifti plus the unit the file declared: values of a file in m (or um) become mm.
  static DisplacementField read(const std::string& path, OutsidePolicy outside = OutsidePolicy::Edge);
  void write(const std::string& path) const;  // atomic, float32, intent VECTOR

  const core::Image& image() const { return image_; }
  const std::string& name() const { return name_; }
  const Index3& dims() const { return image_.dims; }
  std::size_t numVoxels() const { return image_.numVoxels(); }
  OutsidePolicy outsidePolicy() const { return outside_; }
  void setOutsidePolicy(OutsidePolicy p) { outside_ = p; }
  // Shortest voxel edge (mm): the smallest column norm of the affine's linear part.
  double minSpacing() const { return minSpacing_; }
  // Linear part of the affine: world offset (mm) per unit of voxel index.
  const Mat3& indexToWorld() const { return A_; }

  Vec3 worldOf(int i, int j, int k) const;
  // Continuous voxel index (i, j, k) of a world point.
  Vec3 indexOf(const Vec3& x) const;
  // True when the continuous index lies in [0, n-1] on every axis (1e-9 voxel slack).
  bool contains(const Vec3& x) const;

  Vec3 voxel(int i, int j, int k) const;
  void setVoxel(int i, int j, int k, const Vec3& u);

  // Trilinear interpolation at world point x (mm), outside the grid by the policy.
  Vec3 operator()(const Vec3& x) const { return sample(x, nullptr); }
  // Also the gradient d u / d x (row = component, column = world axis) of the trilinear
  // interpolant; within a cell it is exact, on a cell face the upper cell's is taken.
  Vec3 sample(const Vec3& x, Mat3* gradient) const;

  // Trilinear interpolation over the corners of x's cell that lie in `roi` (nonzero), their
  // weights renormalised, so no voxel outside the mask contributes. False (u untouched)
  // when x is outside the grid or no corner with a nonzero weight is in the mask.
  bool sampleInRoi(const Vec3& x, const core::Image& roi, Vec3* u) const;

  // Central differences at voxel (i, j, k) (one-sided on the grid's faces), in world axes.
  Mat3 voxelGradient(int i, int j, int k) const;
  // det(I + voxelGradient).
  double jacobianDeterminant(int i, int j, int k) const;
  core::Image jacobianDeterminantImage() const;  // scalar image on the same grid
  // Largest spectral norm ||grad u||_2 over the voxels (the contraction factor of the
  // fixed-point inversion).
  double maxGradientNorm() const;

  // Throws InputError naming the field, the voxel (i j k), its world position and the value
  // when det(I + grad u) <= 0 at any voxel with roi != 0 (every voxel when roi is null);
  // the message also counts the folding voxels. `roi` must be a scalar image on this grid.
  // Returns the smallest determinant there (inf when the roi is empty).
  double requireNoFolding(const core::Image* roi = nullptr) const;
  // roi voxel test (true for every voxel when roi is null; InputError on a grid mismatch).
  bool inRoi(const core::Image* roi, int i, int j, int k) const;

  std::string describeVoxel(int i, int j, int k) const;  // "voxel (i j k) at (x y z) mm"

 private:
  // The cell of x: lower corner index, fractions in [0, 1], which axes were clamped (by the
  // policy: throws for Throw).
  struct CellPosition {
    int i0[3];
    double f[3];
    bool clamped[3];
  };
  CellPosition locate(const Vec3& x) const;
  core::Image image_;
  std::string name_;
  OutsidePolicy outside_;
  Mat3 A_, Ainv_;
  Vec3 origin_;
  double minSpacing_ = 1;
};

// Calls f(i, j, k) for every voxel, x fastest (the NIfTI order).
template <class F>
void forEachVoxel(const Index3& dims, F&& f) {
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) f(i, j, k);
}

}  // namespace orosim::motion
