// Checks of the mini phantom's tagged-MRI side against its truth (called from
// test_phantom.cpp's one-phantom test): SPAMM slices -> HARP in-plane motion, isotropic
// cine -> volume and demons surface motion, HARP + demons -> E-IDEA 3D field, lower-lip/
// chin points -> jaw pose. The truth is the phantom's truth/ folder (refined mesh per TF,
// body poses), never the pipeline's own output.
#pragma once
#include <string>

namespace orosim::phantomtest {

void checkTaggedSlicesGiveTheTruthInPlaneMotion(const std::string& dir);
void checkIsotropicCineAndDemonsSurfaceMotion(const std::string& dir);
void checkTaggedPipelineFieldIsAccurateAndIncompressible(const std::string& dir);
void checkJawPointsGiveTheMandiblePose(const std::string& dir);

}  // namespace orosim::phantomtest
