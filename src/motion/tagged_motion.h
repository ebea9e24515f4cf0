// The tagged-MRI pipeline of the seeds on a speaker dataset (docs/motion.md, "Tagged
// pipeline"): for every TF n,
//  1. HARP on each tagged slice (harp.h): the dense reference of the tagged frame of TF n,
//     i.e. the in-plane Eulerian displacement x - X at the slice's tissue pixels, tracked
//     through every tagged frame from the tagging (TF1); pixels within `edgeErosion` pixels
//     of the tracked region's edge are left out (the band-pass mixes in the background there);
//  2. demons between the TF1 cine volume and TF n's (demons.h; the isotropic super-
//     resolution volumes when the dataset has them), warm-started from TF n-1: the normal
//     motion of the TF1 tongue surface (the part of the boundary motion cine MRI observes);
//  3. E-IDEA: one incompressible 3D field from both, the unit-time flow of a divergence-free
//     vector spline fitted to the in-plane and the surface-normal samples (eidea_flow.h;
//     `linear` uses the linear divergence-free spline of eidea.h instead; so does a TF whose
//     flow fit does not converge, with a warning and flowIterations -1 in the report).
// The result maps a TF1 point p to its position at TF n: x with X(x) = p (Newton on the
// reference map from p + u(p)).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "src/core/dataset.h"
#include "src/core/dataset_tagged.h"
#include "src/core/mesh.h"
#include "src/motion/demons.h"
#include "src/motion/eidea_flow.h"
#include "src/motion/harp.h"
#include "src/motion/trajectories.h"

namespace orosim::motion {

struct TaggedMotionOptions {
  HarpOptions harp;
  DemonsOptions demons;
  FlowFitOptions flow = [] {    // the spline: divergence-free, width 16 mm, smoothing 0.01
    FlowFitOptions f;
    f.tolerance = 1e-3;         // mm: far below the data's accuracy
    f.maxIterations = 60;
    return f;
  }();
  bool linear = false;          // the linear divergence-free spline instead of the flow fit
  // HARP by HarpSlice::denseReferences (the forward sweep) instead of the chain back to TF1
  // per pixel, and the gate: a HARP sample whose displacement component differs from the
  // surface-only field's (the demons samples alone) by more than harpGate tag periods is
  // dropped (0: no gate). Interior RMS against the truth (docs/motion.md): mini phantom
  // 0.580 mm (chain), 0.506 (sweep), 1.57 / 1.54 (chain / sweep, gate 0.45: the surface-only
  // field is too coarse there and the gate drops good samples); preset a at 51 frames 2.83 mm
  // (chain), 1.94 (chain, gate 0.45), 1.85 (sweep, gate 0.45), the sweep without the gate
  // fails at TF 12. The defaults keep the chain without the gate.
  bool harpSweep = false;
  double harpGate = 0;
  int stride = 3;               // every stride-th HARP pixel in both directions
  int edgeErosion = 2;          // pixels
  int surfacePoints = 200;      // TF1 surface vertices (farthest-point spread) for demons samples
  double surfaceWeight = 1.0;   // relative to a HARP sample
};

// The 3D motion of one TF.
class TaggedFrameMotion {
 public:
  TaggedFrameMotion() = default;
  TaggedFrameMotion(std::shared_ptr<const IncompressibleFlowFit> flow, std::shared_ptr<const VectorSpline> linear);
  bool identity() const { return !flow_ && !linear_; }
  // Eulerian: X(x) and u(x) = x - X(x) at a current position x (mm).
  Vec3 reference(const Vec3& x) const;
  Mat3 referenceGradient(const Vec3& x) const;
  // Lagrangian: the position at this TF of the TF1 point p (NumericalError when Newton fails).
  Vec3 forward(const Vec3& p) const;
  // Divergence of the fitted (velocity) spline at x, 1/mm.
  double divergence(const Vec3& x) const;

 private:
  std::shared_ptr<const IncompressibleFlowFit> flow_;
  std::shared_ptr<const VectorSpline> linear_;
};

struct TaggedMotionReport {
  int slices = 0, taggedFrames = 0;
  std::vector<int> harpSamples, harpRejected, surfaceSamples, flowIterations;  // per TF (TF1: 0); harpRejected: gated out
  std::vector<double> demonsError;                                // final/initial intensity error per TF
  double seconds = 0;
};

struct TaggedMotion {
  std::vector<TaggedFrameMotion> frames;  // one per TF; frames[0] is the identity
  TaggedMotionReport report;
};

// InputError when the dataset has no tagged slices or no cine volumes (naming the manifest).
TaggedMotion taggedMotion(const core::SpeakerDataset& d, const TaggedMotionOptions& options = {});

// The HARP dense references of one slice at the tagged frames of the TFs (index = TF - 1;
// TF1's is empty), for inspection and tests.
std::vector<DenseReference> harpSliceMotion(const core::TaggedSeries& series, const core::TaggedSlice& slice,
                                            const HarpOptions& options = {}, bool sweep = false);

// Trajectories of the points (TF1, mm) under the motion, one row per TF.
Trajectories taggedTrajectories(const std::vector<ControlPoint>& points, const TaggedMotion& motion,
                                const std::vector<double>& tfTimes);

}  // namespace orosim::motion
