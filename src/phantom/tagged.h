// SPAMM-tagged slices of a virtual speaker, generated from the true deformation
// (src/motion/spamm.h is the forward model). The reference map X(x) of each tagged frame
// (current position -> position at TF1, when the tags were applied) is rasterised once per
// frame, so each slice costs only interpolation:
//  1. once: the material points of a reference grid's voxels inside the TF1 tongue
//     (`mapSpacing`, 1.25 mm); the proton density is that mask smoothed over about a voxel;
//  2. per frame: the Lagrangian displacement u(X) = x_f(X) - X at those voxels, extended
//     outside the tongue layer by layer (mean of the already filled neighbours, then
//     smoothed) so that it stays continuous; then the inverse v(x) = X(x) - x on a grid over
//     the frame's current tongue by the fixed point v = -u(x + v) with Newton fallback
//     (motion::invertAtPoint);
//  3. per slice and tag direction: spammSlice with X(x) = x + v(x) (trilinear).
// The tagged frames may be finer in time than the TFs (sub-frames of the truth's steps):
// HARP needs the change of the motion between tagged frames below half a tag period.
// Stacks: `slicesPerOrientation` sagittal, coronal and axial slices through the TF1 tongue,
// spread over the middle half of its extent along the slice normal; each slice is imaged
// with tags along its two in-plane axes. Lengths in mm, times in s after tagging (TF1).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/dataset_tagged.h"
#include "src/core/mesh.h"

namespace orosim::phantom {

// Tagged slices: int16 counts for the relaxed untagged tissue (1.0). With the default Rician
// sigma 0.05 the noise is 10 counts RMS; the rounding (0.29 counts RMS) adds 0.04 % to it.
constexpr double kTaggedCounts = 200;

struct TaggedOptions {
  bool enabled = true;
  int subframes = 1;              // tagged frames per TF interval (must divide the truth's steps per TF)
  double tagSpacing = 6.0;        // mm
  double pixelSpacing = 1.875;    // mm
  double thickness = 6.0;         // mm
  int slicesPerOrientation = 3;
  int throughPlaneSamples = 3;    // depths averaged over the thickness
  double noiseSigma = 0.05;       // Rician, relative to the relaxed tissue signal (SNR 20)
  double t1 = 1.0;                // s, effective T1 of the tag fading
  double mapSpacing = 1.25;       // mm, grid of the rasterised reference map
  double margin = 8.0;            // mm of slice field of view around the tongue (all frames)
  std::uint64_t seed = 1;
};

struct TaggedReport {
  int frames = 0, slices = 0, images = 0;
  double seconds = 0;
};

// framesMm[f]: the truth tongue's nodes (mm) at tagged frame f (f = 0: TF1); times[f] in s
// after TF1; tfFrames: the tagged frame of each TF. Writes DATASET/tagged/*.nii.gz and
// tagged/tagged.json (paths inside `datasetDir`), returns the description (file paths
// absolute). Intensities are stored as int16, 1000 x the relaxed tissue signal.
core::TaggedSeries writeTaggedSlices(const core::VolumeMesh& mesh, const std::vector<std::vector<core::Vec3>>& framesMm,
                                     const std::vector<double>& times, const std::vector<int>& tfFrames,
                                     const TaggedOptions& options, const std::string& datasetDir, TaggedReport* report = nullptr);

}  // namespace orosim::phantom
