// Point-to-point jaw and hyoid muscles of the template, after Peck et al. 2000 as used in
// the ArtiSynth jaw model: maximum forces, the ratio of maximum to optimal length and the
// tendon ratio are Peck's; optimal lengths are rescaled to this geometry's rest lengths.
#pragma once
#include <string>
#include <vector>

#include "src/core/model_file.h"
#include "src/template/anatomy.h"

namespace orosim::tmpl {

struct PeckRow {
  const char* name;
  double maxForce;            // N, one side
  double lo, lmax;            // mm, Peck's optimal and maximum lengths
  double tendonRatio;
  const char* originBody;     // ground, mandible or hyoid
  Vec3 origin;                // left side, unscaled template mm
  const char* insertionBody;
  Vec3 insertion;
  bool defaultOn;             // AM/PM are off while the FE mylohyoid is present
  const char* exciter = nullptr;  // the exciter driving it (nullptr: its own name)
};

const std::vector<PeckRow>& peckTable();

// Left and right muscles (NAME_L, NAME_R) in SI, endpoints scaled with the anatomy.
std::vector<core::PointMuscleSpec> makeJawMuscles(const Anatomy& a);

}  // namespace orosim::tmpl
