// From a speaker dataset (src/core/dataset.h) to the inverse controller's targets: control
// points chosen in the speaker's tongue model at TF1, their trajectories from the dataset's
// tagged-MRI fields T(1->n) (sphere-averaged inside the dataset's tissue mask), optional
// temporal regularisation between the key TFs. `orosim motion` runs this.
#pragma once
#include <vector>

#include "src/core/dataset.h"
#include "src/core/mesh.h"
#include "src/motion/tagged_motion.h"
#include "src/motion/trajectories.h"

namespace orosim::motion {

struct DatasetMotionOptions {
  TongueControlPointOptions points;  // 40 points by default; side Left for the seeds' 21-point half
  double averagingRadiusMm = kDefaultAveragingRadiusMm;
  bool keyFramesOnly = false;  // keep only the key TFs (plus the first and last) as measured
  TemporalInterpolation interpolation = TemporalInterpolation::Linear;
};

struct DatasetMotion {
  std::vector<ControlPoint> points;  // TF1 positions, mm
  Trajectories trajectories;         // mm, one row per TF (TF1 = the points)
};

// tongueMm: the speaker's tongue model at TF1, in mm (the registered model's mesh).
DatasetMotion datasetMotion(const core::SpeakerDataset& d, const core::VolumeMesh& tongueMm, const DatasetMotionOptions& o = {});

// The same control points, their trajectories from the tagged pipeline (tagged_motion.h:
// HARP + demons + E-IDEA) instead of the dataset's fields; o.averagingRadiusMm is not used
// (the fitted field is smooth), key frames are.
DatasetMotion datasetTaggedMotion(const core::SpeakerDataset& d, const core::VolumeMesh& tongueMm, const DatasetMotionOptions& o,
                                  const TaggedMotionOptions& tagged, TaggedMotionReport* report = nullptr);

// Jaw: per TF the rigid fit (Kabsch) of the dataset's lower-lip/chin points at TF1 to their
// tracked positions, and the trajectories of the given body markers (rest = TF1, mm) under
// it, named marker:NAME (the inverse's targets). Key frames as in `o`.
struct JawMotion {
  int points = 0;
  std::vector<RigidFit> poses;  // one per TF
  Trajectories markers;
};
JawMotion datasetJawMotion(const core::SpeakerDataset& d, const std::vector<ControlPoint>& markers, const DatasetMotionOptions& o);

}  // namespace orosim::motion
