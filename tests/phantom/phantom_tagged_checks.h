// Checks of the mini phantom's tagged-MRI side against its truth (called from
// test_phantom.cpp's one-phantom test): SPAMM slices -> HARP in-plane motion, isotropic
// cine -> volume and demons surface motion, HARP + demons -> E-IDEA 3D field, lower-lip/
// chin points -> jaw pose. The truth is the phantom's truth/ folder (refined mesh per TF,
// body poses), never the pipeline's own output.
#pragma once
#include <string>
#include <vector>

#include "src/motion/tagged_motion.h"

namespace orosim::phantomtest {

void checkTaggedSlicesGiveTheTruthInPlaneMotion(const std::string& dir);
// Per-TF HARP sample errors against the truth (printed; for the full-phantom check).
void reportHarpPerTf(const std::string& dir, bool sweep, const std::vector<int>& tfs);
void checkIsotropicCineAndDemonsSurfaceMotion(const std::string& dir);
void checkTaggedPipelineFieldIsAccurateAndIncompressible(const std::string& dir, const motion::TaggedMotionOptions& o = {});
void checkJawPointsGiveTheMandiblePose(const std::string& dir);

}  // namespace orosim::phantomtest
