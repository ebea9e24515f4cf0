// From a speaker dataset (src/core/dataset.h) to the inverse controller's targets: control
// points chosen in the speaker's tongue model at TF1, their trajectories from the dataset's
// tagged-MRI fields T(1->n) (sphere-averaged inside the dataset's tissue mask), optional
// temporal regularisation between the key TFs. `orosim motion` runs this.
#pragma once
#include <vector>

#include "src/core/dataset.h"
#include "src/core/mesh.h"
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

}  // namespace orosim::motion
