// Virtual speakers with a known truth (`orosim phantom`). A speaker's anatomy comes from the
// template generator's parameters; the truth is simulated on a mesh refined 1-to-8 from it
// (no inverse crime) with its own time step, driven by a ground-truth activation pattern
// for the utterance (utterance.h), optionally with effects the base model lacks (contact,
// asymmetric activation, gravity posture, another passive stiffness). It is then sampled
// like an MRI study into a speaker dataset (src/core/dataset.h): TF1 surfaces with
// segmentation noise, bones cropped to partial point sets with outliers, tagged-MRI
// displacement fields T(1->n) with noise, and cine volumes. The truth (activations, meshes
// per TF, body poses, effects) goes to DIR/truth/, which the pipeline never reads.
#pragma once
#include <string>

#include "src/core/mesh.h"
#include "src/phantom/airway_truth.h"
#include "src/phantom/tagged.h"
#include "src/phantom/utterance.h"
#include "src/phantom/warp.h"
#include "src/template/params.h"

namespace orosim::phantom {

struct Effects {
  bool contact = false;           // tongue-palate contact in the truth
  std::string gravity = "off";  // off (as the base pipeline), upright (the template's) or supine
  double asymmetry = 0;           // left exciters x (1 + s), right x (1 - s)
  double stiffnessScale = 1;      // passive tissue moduli x this
  std::vector<AirwayNarrowing> airwayNarrowing;  // lips/velum/any plane narrowing the truth airway (airway_truth.h)
};

struct PhantomOptions {
  std::string name = "speaker";
  tmpl::TemplateParams anatomy;  // the speaker's (resolution included)
  int truthRefine = 1;           // 1-to-8 refinements of the truth mesh over the speaker's
  double truthStep = 0.005;      // s (the pipeline's default is 10 ms)
  double settleTime = 0.2;       // s at rest under gravity before TF 1 (skipped without gravity)
  Utterance utterance = agisUtterance();
  Effects effects;
  unsigned seed = 1;
  double motionSpacing = 1.875;  // mm, isotropic (the seeds' super-resolution volumes)
  double motionMargin = 3.75;    // mm around the TF1 tongue
  double motionNoise = 0.3;      // mm, Gaussian per component
  bool cine = true;
  // A dataset small enough to bundle (data/speakers/): no per-TF airway surfaces (their
  // area functions stay), and of the truth only its tables (phantom.json, activations,
  // bodies, the truth area functions) without the per-TF meshes and models.
  bool compact = false;
  core::Vec3 cineSpacing = core::Vec3(1.875, 6.0, 1.875);  // mm: sagittal slices, 6 mm apart
  double cineNoise = 8;          // Rician sigma (tissue 200, background 60)
  double surfaceNoise = 0.2;     // mm along the normal
  double boneMissing = 0.4;      // fraction of each bone surface not segmented
  double boneOutliers = 0.1;     // outliers, as a fraction of the kept points
  double boneNoise = 0.3;        // mm
  WarpOptions warp;              // smooth random warp of the anatomy (seeded by `seed`; amplitude 0: none)
  TaggedOptions tagged;          // SPAMM-tagged slices (tagged.h)
  bool cineIsotropic = true;     // also the isotropic super-resolution cine volumes
  double cineIsotropicSpacing = 1.875;  // mm
  int jawPointCount = 20;        // lower-lip/chin points moving with the mandible (0: none)
  double jawNoise = 0.3;         // mm, Gaussian per coordinate on their tracked positions
};

// Presets: "a" and "b" (two speakers of different anatomy, full resolution, 26 TFs) and
// "mini" (a coarse tongue and 9 TFs: a phantom in seconds, for tests).
PhantomOptions phantomPreset(const std::string& name);

struct PhantomReport {
  int steps = 0;
  int truthNodes = 0, truthElements = 0;
  double maxDisplacement = 0;  // mm, largest tongue node displacement from TF 1 over the TFs
  double warpMaxDisplacement = 0, warpMaxGradient = 0;  // mm, and ||grad w||
  TaggedReport tagged;
  double wallSeconds = 0;
};

// Writes the dataset to `dir` (atomically: DIR.partial renamed at the end; an existing DIR
// is replaced only when it is an earlier phantom). InputError for bad options.
PhantomReport makePhantom(const PhantomOptions& o, const std::string& dir);

}  // namespace orosim::phantom
