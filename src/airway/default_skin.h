// The default skinned airway of a template-like model: the airway surface follows the FE
// tongue ("tongue"), the mandible and hyoid frames ("mandible", "hyoid"), and stays fixed
// near the maxilla, hard palate and pharyngeal wall ("maxilla", "palate", "pharynx_wall"),
// with automatic inverse-square weights from rest distances to those surfaces.
#pragma once
#include <map>
#include <string>

#include "src/airway/skinning.h"

namespace orosim::airway {

struct AirwaySkinOptions {
  WeightOptions weights = defaultWeights();
  FrameBlending blending = FrameBlending::Linear;
  FeRotation feRotation = FeRotation::AtPoint;
  // Rest poses of the frame masters (body frames in the rest posture); identity when absent.
  std::map<std::string, Eigen::Isometry3d> restPoses;
  // The template's defaults: inverse square over the 2 nearest masters, none farther than
  // the nearest + 10 mm, weights under 0.1 % dropped, normal bias 4 (the tissue behind the
  // wall wins over a nearer surface beside it).
  static WeightOptions defaultWeights();
};

// Surface roles in `surfaces` (the template's file stems; absent ones are skipped, others
// ignored): frames "mandible", "hyoid"; fixed "maxilla", "palate", "pharynx_wall". The
// tongue FE mesh is the FE master "tongue" (skipped when it has no elements). Weights are
// computed; override them afterwards with SkinMesh::applyWeightOverrides.
SkinMesh makeAirwaySkin(const core::TriMesh& airway, const core::VolumeMesh& tongue,
                        const std::map<std::string, core::TriMesh>& surfaces, const AirwaySkinOptions& options = {});

}  // namespace orosim::airway
