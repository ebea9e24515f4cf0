// Control-point trajectories from the tagged-MRI fields, in the inverse controller's
// "Targets CSV" (docs/inverse.md): `# unit: mm`, a `time_s` column, `NAME_x, NAME_y,
// NAME_z` per target, the first row (TF1) the reference position; `marker:M` names a body
// marker of the model.
//
// Tissue point p (TF1, mm): position at TF n = p + u_{1->n}(p), u sampled by trilinear
// interpolation or averaged over a sphere (spatial_average.h). Jaw: each TF's rigid motion
// is the least-squares fit (rigid_fit.h) taking the jaw points at TF1 to their positions at
// TF n; a marker m moves to R_n m + t_n. Temporal regularisation (optional): only the key
// TFs are kept as measured and the others interpolated in time between them
// (src/core/temporal_interpolation.h).
#pragma once
#include <string>
#include <vector>

#include "src/core/csv.h"
#include "src/motion/control_points.h"
#include "src/motion/rigid_fit.h"
#include "src/motion/spatial_average.h"
#include "src/core/temporal_interpolation.h"

namespace orosim::motion {

// The interpolation between key TFs lives in core (the inverse controller uses it too).
using core::TemporalInterpolation;
using core::interpolateTrajectory;

struct Trajectories {
  std::vector<std::string> names;
  std::vector<double> times;                 // s, one per TF
  std::vector<std::vector<Vec3>> positions;  // [frame][target], mm
};

struct TrajectoryOptions {
  double averagingRadiusMm = kDefaultAveragingRadiusMm;  // 0: plain trilinear sample
  // 0-based TF indices (0 = TF1) kept as measured; they must include the first and the last
  // TF. Empty: every TF as measured.
  std::vector<int> keyFrames;
  TemporalInterpolation interpolation = TemporalInterpolation::Linear;
  // Optional tissue mask on the fields' grid (TF1 frame, nonzero = tissue): the averages use
  // voxels inside it only (spatial_average.h).
  const core::Image* roi = nullptr;
};

// fromTf1[i] = u_{1->i+2}; tfTimes (s, increasing) has one entry per TF, fromTf1.size() + 1.
// A point outside a field's grid is an InputError naming the point and the field.
Trajectories tissueTrajectories(const std::vector<ControlPoint>& points, const std::vector<DisplacementField>& fromTf1,
                                const std::vector<double>& tfTimes, const TrajectoryOptions& options = {});

// The jaw's rigid motion per TF (TF1: identity, residual 0) from the displaced jaw points
// (same sampling as tissueTrajectories). At least 3 points not on one line.
std::vector<RigidFit> jawPoses(const std::vector<ControlPoint>& jawPoints, const std::vector<DisplacementField>& fromTf1,
                               const TrajectoryOptions& options = {});

// Markers (rest positions at TF1, mm) moved by the poses; names "marker:" + name.
Trajectories markerTrajectories(const std::vector<ControlPoint>& markers, const std::vector<RigidFit>& poses,
                                const std::vector<double>& tfTimes, const TrajectoryOptions& options = {});

// Everything the inverse controller tracks, in one call: the tissue points' trajectories,
// then (when jawPoints is not empty) the markers moved by the jaw poses fitted to jawPoints.
Trajectories motionTargets(const std::vector<ControlPoint>& tissuePoints, const std::vector<ControlPoint>& jawPoints,
                           const std::vector<ControlPoint>& markers, const std::vector<DisplacementField>& fromTf1,
                           const std::vector<double>& tfTimes, const TrajectoryOptions& options = {});

// The targets of a then those of b (same times; InputError otherwise or for a repeated name).
Trajectories combineTrajectories(const Trajectories& a, const Trajectories& b);

// Replaces the non-key frames by interpolation in time between the key frames.
void applyKeyFrames(Trajectories& t, const std::vector<int>& keyFrames, TemporalInterpolation kind);

// The Targets CSV table; `comments` go after "unit: mm".
core::CsvTable trajectoryTable(const Trajectories& t, const std::vector<std::string>& comments = {});
void writeTrajectories(const std::string& path, const Trajectories& t, const std::vector<std::string>& comments = {});
// Reads a Targets CSV back (any unit the file declares: mm, m or um, converted to mm).
Trajectories readTrajectories(const std::string& path);
Trajectories parseTrajectories(const core::CsvTable& table, const std::string& name);

}  // namespace orosim::motion
