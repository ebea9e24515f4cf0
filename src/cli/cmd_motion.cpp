// orosim motion: control-point trajectories from a speaker dataset's tagged-MRI fields, as
// the inverse controller's targets CSV.
#include <memory>
#include <nlohmann/json.hpp>

#include "src/cli/commands.h"
#include "src/cli/jobs.h"
#include "src/core/atomic_file.h"
#include "src/core/csv.h"
#include "src/core/dataset.h"
#include "src/core/error.h"
#include "src/core/log.h"
#include "src/core/model_loader.h"
#include "src/motion/dataset_motion.h"
#include "src/motion/tagged_motion.h"

namespace orosim::cli {

Command addMotionCommand(CLI::App& app) {
  auto o = std::make_shared<MotionJob>();
  CLI::App* sub = app.add_subcommand("motion", "Tongue control-point trajectories from a speaker dataset's tagged-MRI "
                                               "displacement fields, as targets for `orosim inverse`");
  sub->add_option("--speaker", o->speaker, "Speaker dataset directory (docs/dataset.md)")->required();
  sub->add_option("--model", o->model, "The speaker's model (its tongue at TF1 holds the control points)")->required();
  sub->add_option("--out", o->out, "Output directory: targets.csv, control_points.csv, summary.json")->required();
  sub->add_option("--points", o->points, "Number of tongue control points")->capture_default_str();
  sub->add_flag("--left-half", o->left, "Points on the left half only (the seeds' 21-point set)");
  sub->add_option("--radius", o->radius, "Spatial averaging radius, mm (0: trilinear sample)")->capture_default_str();
  sub->add_flag("--key-frames", o->keyFrames, "Keep only the key TFs as measured, interpolate the rest");
  sub->add_option("--interpolation", o->interpolation, "linear or cubic (with --key-frames)")->capture_default_str();
  sub->add_option("--source", o->source, "fields (the dataset's T(1->n) fields) or tagged (HARP on the tagged slices + demons "
                                         "on cine + E-IDEA)")->capture_default_str();
  sub->add_option("--harp-stride", o->stride, "tagged: every N-th HARP pixel per direction into E-IDEA")->capture_default_str();
  sub->add_option("--harp", o->harp, "tagged: HARP tracker, chain (each pixel back to TF1 frame by frame) or sweep (forward in time, each step predicted from the last two frames)")->capture_default_str();
  sub->add_option("--harp-gate", o->harpGate, "tagged: drop HARP samples this many tag periods from the surface-only (demons) field; 0: keep all")->capture_default_str();
  sub->add_flag("--linear-eidea", o->linearFit, "tagged: the linear divergence-free spline instead of the incompressible flow fit");
  sub->add_flag("--no-jaw", o->noJaw, "No jaw marker targets even when the dataset has lower-lip/chin points");
  sub->add_option("--jaw-body", o->jawBody, "The model's body whose markers follow the fitted jaw motion")->capture_default_str();
  return {sub, [o]() { return runMotion(*o); }};
}

int runMotion(const MotionJob& job) {
  const MotionJob* o = &job;
  const core::SpeakerDataset d = core::readDataset(o->speaker);
  core::validateDatasetData(d);
  const core::LoadedModel L = core::loadModel(o->model);
  if (L.spec.components.empty()) throw InputError(o->model + ": the model has no FE tongue");
  core::VolumeMesh tongue = L.components.at(L.spec.components.front().name);
  tongue.scale(1e3);
  motion::DatasetMotionOptions mo;
  mo.points.count = o->points;
  if (o->left) mo.points.side = motion::TongueSide::Left;
  mo.averagingRadiusMm = o->radius;
  mo.keyFramesOnly = o->keyFrames;
  if (o->interpolation == "cubic") mo.interpolation = core::TemporalInterpolation::NotAKnotCubic;
  else if (o->interpolation != "linear") throw InputError("motion: --interpolation '" + o->interpolation + "' (expected linear or cubic)");
  motion::DatasetMotion m;
  motion::TaggedMotionReport tr;
  if (o->source == "fields") {
    m = motion::datasetMotion(d, tongue, mo);
  } else if (o->source == "tagged") {
    motion::TaggedMotionOptions to;
    to.stride = o->stride;
    to.linear = o->linearFit;
    if (o->harp != "sweep" && o->harp != "chain") throw InputError("motion: --harp '" + o->harp + "' (expected sweep or chain)");
    if (!(o->harpGate >= 0)) throw InputError("motion: --harp-gate must be >= 0 (tag periods)");
    to.harpSweep = o->harp == "sweep";
    to.harpGate = o->harpGate;
    m = motion::datasetTaggedMotion(d, tongue, mo, to, &tr);
  } else {
    throw InputError("motion: --source '" + o->source + "' (expected fields or tagged)");
  }
  // Jaw: the rigid motion fitted to the lower-lip/chin points moves the model's markers.
  motion::JawMotion jaw;
  if (!o->noJaw && !d.jawPoints.empty()) {
    const core::BodySpec* body = L.spec.body(o->jawBody);
    if (!body) throw InputError(o->model + ": no body '" + o->jawBody + "' for the jaw markers (--jaw-body)");
    std::vector<motion::ControlPoint> markers;
    for (const core::MarkerSpec& mk : body->markers) markers.push_back({mk.name, mk.position * 1e3, -1});
    jaw = motion::datasetJawMotion(d, markers, mo);
    m.trajectories = motion::combineTrajectories(m.trajectories, jaw.markers);
  }
  core::StagedDirectory out(o->out, "summary.json", "motion");
  motion::writeTrajectories(out.file("targets.csv"), m.trajectories, {"tongue control points from " + d.manifest});
  core::CsvTable cp;
  cp.comments = {"control points at TF1", "unit: mm"};
  cp.columns = {"index", "x", "y", "z", "element"};
  for (std::size_t k = 0; k < m.points.size(); ++k)
    cp.rows.push_back({double(k), m.points[k].position[0], m.points[k].position[1], m.points[k].position[2], double(m.points[k].element)});
  core::writeCsv(out.file("control_points.csv"), cp);
  nlohmann::json s;
  s["speaker"] = d.name;
  s["frames"] = d.numFrames();
  s["points"] = m.points.size();
  s["averaging_radius_mm"] = o->radius;
  s["key_frames_only"] = o->keyFrames;
  s["source"] = o->source;
  if (o->source == "tagged") {
    s["tagged"] = {{"slices", tr.slices}, {"tagged_frames", tr.taggedFrames}, {"harp_samples", tr.harpSamples},
                   {"surface_samples", tr.surfaceSamples}, {"flow_iterations", tr.flowIterations},
                   {"demons_error_ratio", tr.demonsError}, {"seconds", tr.seconds}};
  }
  if (!jaw.markers.names.empty()) {
    std::vector<double> rms;
    for (const auto& f : jaw.poses) rms.push_back(f.rmsResidual);
    s["jaw"] = {{"points", jaw.points}, {"markers", jaw.markers.names}, {"fit_rms_mm", rms}};
  }
  core::writeFileAtomic(out.file("summary.json"), s.dump(2) + "\n");
  out.commit();
  core::logInfo() << "motion: " << m.points.size() << " control points over " << d.numFrames() << " TFs written to " << o->out;
  return 0;
}

}  // namespace orosim::cli
