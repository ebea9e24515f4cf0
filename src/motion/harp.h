// HARP: harmonic phase analysis of SPAMM-tagged slices (Osman, McVeigh & Prince 1999, 2000).
//
// Harmonic image. The tagged image's spectrum (cv::dft) is band-passed about the first
// harmonic peak at the tag frequency w = A^T k (rad/pixel; k the tag wave vector in rad/mm,
// A the pixel -> mm part of the affine): a disc of radius bandRadius |w| with a raised-
// cosine edge over its outer `rolloff` fraction. The inverse transform is the complex
// harmonic image I(p); its angle, wrapped to (-pi, pi], is the harmonic phase, which a
// material point keeps as it moves (the tags move with the tissue). I is stored demodulated,
// I(p) = B(p) e^{i w.p}, with B and its spectral gradient on the pixel grid, so bilinear
// interpolation between pixels is accurate although the carrier has a period of only ~3
// pixels; the phase gradient is w + Im(conj(B) grad B) / |B|^2 (no unwrapping needed).
//
// Tracking. Two tag directions (two acquisitions, e.g. horizontal and vertical line tags)
// give a phase vector a(p, t) = (a1, a2). A material point at p0 at TF1 (t = 0) is at p_t
// with W(a(p_t, t) - a(p0, 0)) = 0 (W wraps to (-pi, pi]); this is solved frame after frame
// by Newton-Raphson, p <- p - [grad a]^{-1} W(a(p) - a*). Osman et al. 2000 start from the
// previous frame's position, so the motion between frames must stay below half a tag period
// or the solution jumps a tag; by default (predict) Newton starts from the constant-velocity
// prediction 2 p_{t-1} - p_{t-2} instead, so only the change of the per-frame motion must
// stay below it (tissue starts from rest at TF1). A solution is accepted when it converged
// inside tissue within maxStep tag periods of that start. Refinement: otherwise Newton
// restarts from the previous position, the prediction, a ring of guesses a quarter period
// around the start and (dense tracker) the already tracked neighbours' solutions, and keeps
// the accepted solution nearest the start.
//
// Positions are in world mm (in the slice plane); displacements are in-plane projections
// of the 3D motion of whatever material is in the slice.
#pragma once
#include <Eigen/Core>
#include <complex>
#include <vector>

#include "src/core/nifti.h"
#include "src/motion/spamm.h"

namespace orosim::motion {

struct HarpOptions {
  double bandRadius = 0.5;       // band-pass radius / |w|
  double rolloff = 0.3;          // outer fraction of the radius where the filter falls to 0
  double phaseTolerance = 1e-4;  // rad, Newton stops when both wrapped residuals are below
  int maxIterations = 25;
  double maxStep = 0.45;         // largest distance of a solution from its start, in tag periods
  double minMagnitude = 0.25;    // tissue: harmonic magnitude >= this x the frame's 95th percentile
  int ringGuesses = 8;           // restart guesses on a ring of a quarter tag period
  bool predict = true;           // start from the constant-velocity prediction (else previous)
  bool sweepAcceleration = true; // denseReferences: constant-acceleration prediction (else constant velocity)
};

class HarmonicImage {
 public:
  // `tagged` must be a 2D scalar slice (nz = 1); throws InputError otherwise or when the
  // tag frequency is zero or above the Nyquist limit of the pixel grid.
  HarmonicImage(const core::Image& tagged, const Eigen::Vector3d& waveVector, const HarpOptions& options = {});

  int width() const { return width_; }
  int height() const { return height_; }
  const Eigen::Matrix4d& affine() const { return affine_; }
  const Eigen::Vector2d& frequency() const { return frequency_; }  // rad/pixel
  double tissueThreshold() const { return threshold_; }           // magnitude for "tissue"

  bool inside(const Eigen::Vector2d& pixel) const;
  std::complex<double> value(const Eigen::Vector2d& pixel) const;  // 0 outside
  double phase(const Eigen::Vector2d& pixel) const;                // wrapped
  double magnitude(const Eigen::Vector2d& pixel) const;
  Eigen::Vector2d phaseGradient(const Eigen::Vector2d& pixel) const;  // rad/pixel

  // Same geometry as the input: wrapped phase (rad) and magnitude per pixel.
  core::Image phaseImage() const;
  core::Image magnitudeImage() const;

 private:
  // Bilinear samples of the demodulated grid and of its gradient at one point.
  void sample(const Eigen::Vector2d& pixel, std::complex<double>& b, std::complex<double>& bu,
              std::complex<double>& bv) const;

  int width_ = 0, height_ = 0;
  Eigen::Matrix4d affine_ = Eigen::Matrix4d::Identity();
  Eigen::Vector2d frequency_ = Eigen::Vector2d::Zero();
  std::vector<std::complex<double>> base_, baseU_, baseV_;
  double threshold_ = 0.0;
};

// Solution of W(a(p) - target) = 0 in one frame.
struct PhaseSolution {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  bool converged = false;
  int iterations = 0;
};

// The two harmonic images of one time frame of one slice (first and second tag direction).
struct HarpFrame {
  HarmonicImage first;
  HarmonicImage second;
  Eigen::Vector2d phase(const Eigen::Vector2d& pixel) const;
  // Newton from `guess`; converged only inside tissue.
  PhaseSolution solve(const Eigen::Vector2d& target, const Eigen::Vector2d& guess, const HarpOptions& options) const;
};

struct HarpTrack {
  std::vector<Eigen::Vector3d> positions;  // world mm, one per frame (frame 0 = the start)
  std::vector<bool> tracked;               // false from the first frame where it was lost
  int restarts = 0;                        // frames that needed the refinement
};

struct DenseReference {
  core::Image reference;     // 3 components: TF1 position (world mm) of the material at each pixel
  core::Image displacement;  // 3 components: x - X, in-plane (mm); 0 where not tracked
  core::Image tracked;       // 1 where the pixel is tissue and was tracked back to TF1, else 0
  int restarts = 0;
};

class HarpSlice {
 public:
  // first[t], second[t]: the slice at frame t (t = 0 is TF1, when tags were applied) with the
  // first and the second tag direction, all on the same pixel grid.
  HarpSlice(const std::vector<core::Image>& first, const std::vector<core::Image>& second, const TagSpec& firstTags,
            const TagSpec& secondTags, const HarpOptions& options = {});

  int numFrames() const { return int(frames_.size()); }
  const HarpFrame& frame(int t) const { return frames_.at(std::size_t(t)); }
  Eigen::Vector2d pixelOf(const Eigen::Vector3d& world) const;  // projected onto the plane
  Eigen::Vector3d worldOf(const Eigen::Vector2d& pixel) const;

  // Material point at `world` (projected onto the slice) at TF1, followed through all frames.
  HarpTrack track(const Eigen::Vector3d& world) const;
  // Reference position of the material at each tissue pixel of frame t (tracked back
  // through frames t-1 ... 0).
  DenseReference denseReference(int t) const;
  // The same at each of `frames` from one sweep forward in time (what the tagged pipeline
  // uses): at frame t every tissue pixel x is solved in frame t-1 from the Eulerian constant-
  // velocity guess x - v(x), v the one-frame motion that frame t-1's own solution found at x
  // (so even the first step back has a prediction, which denseReference's chain lacks); its
  // TF1 position is read from frame t-1's map there and then solved in frame 0 against the
  // pixel's phase from that estimate (phase constancy with TF1 itself: errors do not add up
  // along the frames). The prediction extrapolates the last two frames' motion (constant
  // acceleration; sweepAcceleration = false: the last frame's, constant velocity). A pixel
  // whose displacement differs from its tracked neighbours' median by more than half a tag
  // period (a tag jump) is dropped. (Region growing, solving a pixel left without a solution
  // from its neighbours' displacement, was tried and left out: on preset a with 101 frames it
  // spread wrong tags, 399 pixels more than 3 mm off at TF 22 against 1 without it.)
  std::vector<DenseReference> denseReferences(const std::vector<int>& frames) const;

 private:
  // Newton with the refinement restarts; `extra` are further guesses (neighbours).
  PhaseSolution refine(const HarpFrame& frame, const Eigen::Vector2d& target, const Eigen::Vector2d& previous,
                       const Eigen::Vector2d& predicted, const std::vector<Eigen::Vector2d>& extra,
                       int& restarts) const;

  DenseReference emptyReference() const;
  void setReference(DenseReference& out, int i, int j, const Eigen::Vector2d& referencePixel) const;
  bool tissue(const HarpFrame& f, const Eigen::Vector2d& pixel) const;
  void checkFrame(int t) const;  // InputError outside 0 .. numFrames() - 1

  std::vector<HarpFrame> frames_;
  HarpOptions options_;
  Eigen::Matrix4d affine_;
  double periodPixels_ = 0.0;  // the shorter of the two tag periods, pixels
};

}  // namespace orosim::motion
