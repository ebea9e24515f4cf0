#include "src/motion/dataset_motion.h"

#include <algorithm>

#include "src/core/error.h"
#include "src/core/dataset_jaw.h"
#include "src/core/nifti.h"

namespace orosim::motion {

namespace {
std::vector<int> keyFramesOf(const core::SpeakerDataset& d) {
  std::vector<int> k = {0, d.numFrames() - 1};
  for (const auto& [ph, tf] : d.keyFrames) k.push_back(tf - 1);
  std::sort(k.begin(), k.end());
  k.erase(std::unique(k.begin(), k.end()), k.end());
  return k;
}
}  // namespace

DatasetMotion datasetTaggedMotion(const core::SpeakerDataset& d, const core::VolumeMesh& tongueMm, const DatasetMotionOptions& o,
                                  const TaggedMotionOptions& tagged, TaggedMotionReport* report) {
  if (d.numFrames() < 2) throw InputError(d.manifest + ": at least 2 TFs are needed for motion");
  DatasetMotion out;
  out.points = selectTongueControlPoints(tongueMm, o.points, d.name + " tongue model");
  const TaggedMotion m = taggedMotion(d, tagged);
  out.trajectories = taggedTrajectories(out.points, m, d.times);
  if (o.keyFramesOnly) applyKeyFrames(out.trajectories, keyFramesOf(d), o.interpolation);
  if (report) *report = m.report;
  return out;
}

JawMotion datasetJawMotion(const core::SpeakerDataset& d, const std::vector<ControlPoint>& markers, const DatasetMotionOptions& o) {
  if (d.jawPoints.empty()) throw InputError(d.manifest + ": 'jaw_points': the dataset has no lower-lip/chin points");
  const core::JawPoints jp = core::readJawPoints(d.jawPoints, d.numFrames());
  JawMotion j;
  j.points = static_cast<int>(jp.names.size());
  for (int n = 0; n < d.numFrames(); ++n)
    j.poses.push_back(n == 0 ? RigidFit{} : fitRigid(jp.positions[0], jp.positions[n], d.jawPoints + " TF " + std::to_string(n + 1)));
  TrajectoryOptions to;
  if (o.keyFramesOnly) to.keyFrames = keyFramesOf(d);
  to.interpolation = o.interpolation;
  j.markers = markerTrajectories(markers, j.poses, d.times, to);
  return j;
}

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
  if (o.keyFramesOnly) to.keyFrames = keyFramesOf(d);
  DatasetMotion out;
  out.points = selectTongueControlPoints(tongueMm, o.points, d.name + " tongue model");
  out.trajectories = tissueTrajectories(out.points, fromTf1, d.times, to);
  return out;
}

}  // namespace orosim::motion
