#include "src/motion/dataset_motion.h"

#include <algorithm>

#include "src/core/error.h"
#include "src/core/nifti.h"

namespace orosim::motion {

DatasetMotion datasetMotion(const core::SpeakerDataset& d, const core::VolumeMesh& tongueMm, const DatasetMotionOptions& o) {
  if (d.numFrames() < 2) throw InputError(d.manifest + ": at least 2 TFs are needed for motion");
  std::vector<DisplacementField> fromTf1;
  for (int n = 2; n <= d.numFrames(); ++n) fromTf1.push_back(DisplacementField::read(d.motionFields[n - 1]));
  core::Image mask;
  TrajectoryOptions to;
  to.averagingRadiusMm = o.averagingRadiusMm;
  to.interpolation = o.interpolation;
  if (!d.motionMask.empty()) {
    mask = core::readNifti(d.motionMask);
    to.roi = &mask;
  }
  if (o.keyFramesOnly) {
    to.keyFrames = {0, d.numFrames() - 1};
    for (const auto& [ph, tf] : d.keyFrames) to.keyFrames.push_back(tf - 1);
    std::sort(to.keyFrames.begin(), to.keyFrames.end());
    to.keyFrames.erase(std::unique(to.keyFrames.begin(), to.keyFrames.end()), to.keyFrames.end());
  }
  DatasetMotion out;
  out.points = selectTongueControlPoints(tongueMm, o.points, d.name + " tongue model");
  out.trajectories = tissueTrajectories(out.points, fromTf1, d.times, to);
  return out;
}

}  // namespace orosim::motion
