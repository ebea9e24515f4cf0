// Diffeomorphic log-domain demons (Vercauteren, Pennec, Perchant & Ayache 2008, 2009) for
// cine-MRI motion: the deformation between the TF1 volume (fixed F) and another TF's volume
// (moving M) as phi = exp(v) of a stationary velocity field v, so that M(phi(x)) ~ F(x).
// phi(x) = x + s(x) carries the material at x at TF1 to its position at TF n: s is T(1->n)
// in this folder's displacement convention (Lagrangian, on the TF1 grid).
//
// Per iteration: s = exp(v) by scaling and squaring (v / 2^N composed with itself N times);
// the demons force with the symmetric (ESM) gradient J = (grad F + grad M(phi)) / 2,
//   u = (F - M(phi)) J / (|J|^2 + (F - M(phi))^2 / K),   K = maxStep^2,
// smoothed by a Gaussian (fluid-like, `fluidSigma`); v <- v + u (the first-order
// Baker-Campbell-Hausdorff update), then smoothed by a Gaussian (diffusion-like,
// `diffusionSigma`). Coarse-to-fine over `levels` (each halves the grid); the images are
// normalised to the fixed image's 1st-99th percentile range and pre-smoothed. Because phi is
// the exponential of a smooth field, it is invertible (det > 0) by construction.
//
// What demons sees: intensity edges. Inside a homogeneous tissue and along its boundary the
// tangential motion is not observable (the aperture problem); the normal motion of the
// boundary is what cine MRI gives to the 3D motion estimate (E-IDEA), and that is what the
// tests check against the phantom's truth.
//
// Own implementation (not ITK): a compact one on this folder's grids (core::Image,
// DisplacementField), no extra dependency; see docs/motion.md.
#pragma once
#include <vector>

#include "src/core/nifti.h"
#include "src/motion/displacement_field.h"

namespace orosim::motion {

struct DemonsOptions {
  int levels = 2;                  // multi-resolution levels (1 = full resolution only)
  int iterations = 60;             // per level
  double maxStep = 0.5;            // voxels (K = maxStep^2 in the force's denominator)
  double fluidSigma = 1.0;         // voxels, Gaussian on the update
  double diffusionSigma = 1.5;     // voxels, Gaussian on the velocity field
  double imageSigma = 1.0;         // voxels, pre-smoothing of both images
  int squaringSteps = 6;           // exp(v) = (x + v / 2^N) composed N times
  double tolerance = 1e-4;         // stop a level when the mean squared intensity error changes less (relative)
};

struct DemonsResult {
  DisplacementField displacement;  // s: phi(x) = x + s(x), mm, on the fixed image's grid
  DisplacementField velocity;      // v (mm), for warm starts
  double initialError = 0, finalError = 0;  // mean squared normalised intensity difference
  int iterations = 0;
};

// fixed and moving: scalar volumes on one grid (InputError otherwise). `initialVelocity`
// (optional, same grid) warm-starts v, e.g. with the previous TF's result.
DemonsResult logDomainDemons(const core::Image& fixed, const core::Image& moving, const DemonsOptions& options = {},
                             const DisplacementField* initialVelocity = nullptr);

// exp(v) by scaling and squaring: the displacement of the unit-time flow of v.
DisplacementField exponentialMap(const DisplacementField& v, int squaringSteps);

// Separable Gaussian smoothing (sigma in voxels) of every component of an image, in place.
void gaussianSmooth(core::Image& image, double sigmaVoxels);

// Intensity of `image` at x + s(x) for every voxel x of s's grid (trilinear, edge-clamped).
core::Image warpImage(const core::Image& image, const DisplacementField& s);

}  // namespace orosim::motion
