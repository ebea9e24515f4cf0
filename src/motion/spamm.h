// SPAMM tagging forward model: 2D tagged MR slices of a moving tissue.
//
// Physics (Axel & Dougherty 1989; Osman et al. 1999). A train of hard RF pulses with a
// dephasing gradient between them leaves the longitudinal magnetisation modulated by the
// phase phi = k . X of the reference position X (k the tag wave vector, 2 pi / spacing along
// the tag direction): {45, 45} degrees is 1-1 SPAMM, M_z/M0 = cos^2 - sin^2 cos(phi) =
// (1 - cos phi) / 2; {22.5, 45, 22.5} is 1-2-1 SPAMM (sharper tags, second harmonic). Two
// trains in sequence (grid tags) multiply their modulations. At time t after tagging the
// pattern has relaxed towards M0 with the effective T1:
//   s(x) = rho * (m(X(x)) e^{-t/T1} + 1 - e^{-t/T1}),
// and the magnitude image with Rician noise is |s + n1 + i n2|, n ~ N(0, sigma^2).
//
// The deformation is given as a REFERENCE MAP X(x): the current (deformed) position x (mm) at
// the imaging time -> the position X at TF1, when the tags were applied. The tagged
// intensity at a deformed point x is the tag pattern at X(x). The identity map is no motion.
//
// Acquisition: the slice is sampled on an oversampled grid and low-passed by keeping the
// central width x height k-space samples (what a scanner records), so sharp tags and tissue
// edges ring as in real images; oversampling 1 is plain point sampling at pixel centres.
//
// Frame (docs/template.md): x anterior, y left, z superior, mm. Slice axes (pixel i along u,
// j along v, normal n): sagittal u = x, v = z, n = y; coronal u = y, v = z, n = x; axial
// u = x, v = y, n = z.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "src/core/nifti.h"

namespace orosim::motion {

enum class SliceOrientation { Sagittal, Coronal, Axial };
const char* orientationName(SliceOrientation orientation);

struct SliceGeometry {
  SliceOrientation orientation = SliceOrientation::Sagittal;
  double position = 0.0;                            // mm along the normal n
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // mm along u and v of pixel (0, 0)'s centre
  int width = 64;                                   // pixels along u
  int height = 64;                                  // pixels along v
  double pixelSpacing = 1.875;                      // mm (the seeds' in-plane resolution)
  double thickness = 6.0;                           // mm
};

// Columns u, v, n (world unit vectors) of an orientation.
Eigen::Matrix3d sliceAxes(SliceOrientation orientation);
// Pixel (i, j, k) -> world mm; k steps by the thickness along n.
Eigen::Matrix4d sliceAffine(const SliceGeometry& slice);

// Current position (mm) -> reference position at TF1 (mm).
using ReferenceMap = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;
// Scalar field of a position in mm (tissue density, mask).
using ScalarField = std::function<double(const Eigen::Vector3d&)>;
// X(x) = x - u(x) for an Eulerian displacement u given at current positions (mm).
ReferenceMap referenceMapFromDisplacement(std::function<Eigen::Vector3d(const Eigen::Vector3d&)> u);
// Trilinear samples of a scalar 3D image at world mm (its affine), 0 outside it. The
// image is copied.
ScalarField scalarFieldFromImage(const core::Image& image);

struct TagSpec {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // normalised by the model
  double spacing = 6.0;                                   // mm
  double phaseOffset = 0.0;                               // rad added to k . X
  // 2 pi / spacing along the unit direction, rad/mm.
  Eigen::Vector3d waveVector() const;
};

struct SpammOptions {
  std::vector<TagSpec> tags{TagSpec{}};           // one (line tags) or more (grid) trains
  std::vector<double> flipAngles{45.0, 45.0};     // degrees per pulse of each train
  double time = 0.0;                              // s after tagging
  double t1 = 1.0;                                // s, effective T1 of the tag fading
  ScalarField tissue;                             // proton density; empty = 1 everywhere
  bool tissueAtReference = true;                  // tissue(X(x)) (moves with tissue) or tissue(x)
  // Rician noise sigma relative to the relaxed, untagged tissue signal (tissue = 1). The
  // default tissue/sigma = 20 is a typical tagged-cine SNR at 3 T.
  double noiseSigma = 0.05;
  std::uint64_t seed = 1;                         // same seed, same noise
  int oversampling = 3;                           // k-space truncation from this grid; 1 = none
  int throughPlaneSamples = 1;                    // averaged across the slice thickness
};

// 1-1 and 1-2-1 SPAMM pulse trains (degrees).
std::vector<double> spamm11Flips();
std::vector<double> spamm121Flips();

// M_z / M0 right after a train of hard pulses about x (degrees) with dephasing phi (rad)
// between consecutive pulses.
double spammModulation(const std::vector<double>& flipDegrees, double phi);

// One tagged magnitude slice (nz = 1, affine = sliceAffine). Throws InputError naming the
// bad option.
core::Image spammSlice(const SliceGeometry& slice, const ReferenceMap& reference,
                       const SpammOptions& options);

}  // namespace orosim::motion
