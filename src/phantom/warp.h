// A smooth random warp of a speaker's anatomy on top of the template generator's
// parameters: the speaker is not a scaled template. The warp is a sum of Gaussian bumps
//   w(x) = sum_m a_m exp(-|x - c_m|^2 / (2 s^2)),
// centres c_m uniform in the anatomy's box and amplitudes a_m random (seeded), scaled so
// that the largest displacement over the box is `amplitude` and the largest gradient norm
// ||grad w||_2 is at most `maxGradient` (< 1, so x -> x + w(x) is a diffeomorphism and every
// element's Jacobian changes by at most that factor). It is applied to every position of the
// template (tongue nodes, fibre directions by the deformation gradient, surfaces, bodies'
// centres of mass, markers and landmarks, joints, muscle points, point sets, centreline), so
// the attachments and the bodies stay consistent. Lengths in mm.
#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "src/core/mesh.h"
#include "src/template/generator.h"

namespace orosim::phantom {

struct WarpOptions {
  double amplitude = 2.5;     // mm, largest displacement over the box (0: no warp)
  double width = 22.0;        // mm, Gaussian sigma of each bump
  int bumps = 10;
  double maxGradient = 0.12;  // bound on ||grad w||_2 (checked on a 2 mm lattice of the box)
};

class SmoothWarp {
 public:
  SmoothWarp() = default;  // the identity
  // InputError for amplitude < 0, width <= 0, bumps < 1 or maxGradient outside (0, 0.5].
  SmoothWarp(const Eigen::AlignedBox3d& boxMm, const WarpOptions& options, unsigned seed);

  core::Vec3 displacement(const core::Vec3& xMm) const;
  Eigen::Matrix3d gradient(const core::Vec3& xMm) const;  // dw_i / dx_j
  core::Vec3 apply(const core::Vec3& xMm) const { return xMm + displacement(xMm); }
  double maxDisplacement() const { return maxDisplacement_; }  // over the box's lattice
  double maxGradientNorm() const { return maxGradient_; }      // over the box's lattice
  bool identity() const { return centres_.empty(); }

 private:
  std::vector<core::Vec3> centres_, amplitudes_;
  double width_ = 1;
  double maxDisplacement_ = 0, maxGradient_ = 0;
};

// The box (mm) of everything the template places: tongue nodes, surfaces, centreline.
Eigen::AlignedBox3d templateBoxMm(const tmpl::Template& t);

// Moves every position of the template (SI inside; the warp is in mm) by the warp. Fibre
// fields named by the tongue's bundles are mapped by the deformation gradient at the
// element centre and renormalised; eminence and bite normals by its inverse transpose.
void warpTemplate(tmpl::Template& t, const SmoothWarp& warp);

}  // namespace orosim::phantom
