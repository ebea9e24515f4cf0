// The parts of a virtual speaker dataset sampled after the truth run (phantom.cpp calls
// this): the isotropic super-resolution cine volumes, the SPAMM-tagged slices (tagged.h) and
// the lower-lip/chin point trajectories moving with the truth's mandible.
#pragma once
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "src/core/atomic_file.h"
#include "src/core/dataset.h"
#include "src/core/mesh.h"
#include "src/phantom/phantom.h"

namespace orosim::phantom {

// frames: tongue nodes per TF (mm); tagged*: per tagged frame; mandible: the mandible's
// motion from its rest pose at each TF (mm); mandibleMm: the truth's mandible surface at
// rest (mm). Adds the files to `d`.
void writeSpeakerExtras(const PhantomOptions& o, const core::VolumeMesh& mesh, const std::vector<std::vector<core::Vec3>>& frames,
                        const std::vector<std::vector<core::Vec3>>& taggedFrames, const std::vector<double>& taggedTimes,
                        const std::vector<int>& tfTagged, const std::vector<Eigen::Isometry3d>& mandible,
                        const core::TriMesh& mandibleMm, core::StagedDirectory& out, core::SpeakerDataset& d, PhantomReport& rep);

}  // namespace orosim::phantom
