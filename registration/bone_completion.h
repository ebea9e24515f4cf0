// Completing a partially segmented bone (the second seed, sec. 2.2): the complete template
// surface is registered to the partial noisy point cloud by rigid, then affine, then
// non-rigid CPD (template = moving set, segmentation = data), and the whole template surface
// and its named landmarks are moved by the composed transformation
//   z -> z2 = B (s R z + t1) + t2,   z -> z2 + G(z2, Y2) W,
// where Y2 is the template after the linear stages. The template may be large: CPD runs on
// a farthest-point subsample of its vertices and every vertex is moved by the same field.
// Units: whatever the inputs share (mm for MRI data); nothing is converted.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "registration/cpd.h"
#include "src/core/mesh.h"

namespace orosim::registration {

struct BoneCompletionOptions {
  RigidOptions rigid;
  bool affine = true;
  AffineOptions affineStage;
  // Stiffer than CPD's default (lambda 3): 40 % of a partially imaged bone has no data and is
  // shaped by the field's extrapolation alone, which a flexible field bends towards the few
  // outliers near it (measured on the template mandible: missing-part surface error 1.5 mm
  // with lambda 3, 1.1 with 30).
  NonRigidOptions nonRigid = [] {
    NonRigidOptions n;
    n.lambda = 30;
    return n;
  }();
  int maxTemplatePoints = 2000;  // CPD centroids (farthest-point subsample of the vertices)
  int maxDataPoints = 4000;      // data points used (every k-th: keeps the outlier mix)
  // The affine and non-rigid stages start at this multiple of the previous stage's final
  // sigma2 (when their own sigma2 option is 0).
  double restartFactor = 1.0;
};

struct BoneCompletionResult {
  core::TriMesh surface;                        // the complete deformed template
  std::map<std::string, core::Vec3> landmarks;  // moved by the same transformation
  RigidResult rigid;
  std::optional<AffineResult> affine;
  NonRigidResult nonRigid;
  std::vector<int> templateSample;  // vertex ids used as CPD centroids
  // Moves any points (template frame) by the composed transformation.
  std::vector<core::Vec3> apply(const std::vector<core::Vec3>& pts) const;
};

// InputError if the template fails validation, a landmark is not finite, or the data have
// fewer than 4 points.
BoneCompletionResult completePartialBone(const core::TriMesh& templ, const std::map<std::string, core::Vec3>& landmarks,
                                         const std::vector<core::Vec3>& partial, const BoneCompletionOptions& o = {});

}  // namespace orosim::registration
