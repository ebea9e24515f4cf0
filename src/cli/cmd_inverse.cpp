// orosim inverse: the activations that make the model's tissue points and body markers
// follow measured trajectories (inverse/controller.h), with the tracking error per target
// and per frame. Formats: docs/inverse.md.
#include <array>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "inverse/checkpoint.h"
#include "inverse/controller.h"
#include "inverse/report.h"
#include "src/cli/commands.h"
#include "src/cli/jobs.h"
#include "src/core/atomic_file.h"
#include "src/core/csv.h"
#include "src/core/digest.h"
#include "src/core/error.h"
#include "src/core/io_vtk.h"
#include "src/core/log.h"
#include "src/core/model_loader.h"
#include "src/core/progress.h"
#include "src/core/text_input.h"
#include "src/model/model_airway.h"

namespace orosim::cli {

namespace {

struct TargetFile {
  std::vector<inverse::Target> targets;
  inverse::Trajectories trajectories;
};

// Columns time_s, then NAME_x, NAME_y, NAME_z per target (mm). NAME "marker:M" tracks the
// body marker M; any other NAME is a tongue material point whose first-row position is its
// reference (rest-model) position.
TargetFile readTargets(const std::string& path, const core::LoadedModel& L, const std::string& tongue) {
  const core::CsvTable t = core::readCsv(path);
  const std::string unit = t.metadata("unit");
  const double s = unit.empty() ? 1e-3 : core::unitToMetres(unit, path);
  const int tc = t.findColumn("time_s");
  if (tc < 0) throw InputError(path + ": no column 'time_s'");
  if (t.numRows() < 2) throw InputError(path + ": at least two rows (times) of target positions are needed");
  TargetFile out;
  std::vector<std::array<int, 3>> cols;
  for (std::size_t c = 0; c < t.numColumns(); ++c) {
    if (static_cast<int>(c) == tc) continue;
    const std::string& name = t.columns[c];
    if (name.size() < 3 || name.compare(name.size() - 2, 2, "_x") != 0) {
      if (name.size() >= 3 && (name.compare(name.size() - 2, 2, "_y") == 0 || name.compare(name.size() - 2, 2, "_z") == 0))
        continue;
      throw InputError(path + ": column '" + name + "': expected time_s or NAME_x, NAME_y, NAME_z per target");
    }
    const std::string base = name.substr(0, name.size() - 2);
    const int cy = t.findColumn(base + "_y"), cz = t.findColumn(base + "_z");
    if (cy < 0 || cz < 0) throw InputError(path + ": target '" + base + "' needs columns " + base + "_y and " + base + "_z");
    cols.push_back({static_cast<int>(c), cy, cz});
    inverse::Target g;
    g.name = base;
    if (base.rfind("marker:", 0) == 0) {
      g.kind = inverse::Target::Kind::Marker;
      g.marker = base.substr(7);
    } else {
      const core::Vec3 X(t.rows[0][c] * s, t.rows[0][cy] * s, t.rows[0][cz] * s);
      try {
        g.point = std::make_unique<fem::EmbeddedPoint>(
            fem::EmbeddedPoint::atReferencePosition(L.components.at(tongue), X, 1e-3));
      } catch (const InputError&) {
        throw InputError(path + ":" + std::to_string(t.rowLines.at(0)) + ": target '" + base +
                         "': its first position is not inside the model's tongue (reference positions are the first row)");
      }
    }
    out.targets.push_back(std::move(g));
  }
  if (out.targets.empty()) throw InputError(path + ": no target columns");
  for (std::size_t r = 0; r < t.numRows(); ++r) {
    const double time = t.rows[r][tc];
    if (!out.trajectories.times.empty() && !(time > out.trajectories.times.back()))
      throw InputError(path + ":" + std::to_string(t.rowLines.at(r)) + ": time does not increase");
    std::vector<inverse::Vec3> row;
    for (const auto& c : cols) row.emplace_back(t.rows[r][c[0]] * s, t.rows[r][c[1]] * s, t.rows[r][c[2]] * s);
    out.trajectories.times.push_back(time);
    out.trajectories.positions.push_back(row);
  }
  return out;
}


// "first-seed", "second-seed" or "WM,WA,WD".
std::array<double, 3> parseWeights(const std::string& spec) {
  if (spec == "first-seed") return {1.0, 0.05, 0.05};
  if (spec == "second-seed") return {1.0, 0.005, 0.005};
  std::array<double, 3> w{};
  std::istringstream in(spec);
  std::string tok;
  int k = 0;
  while (std::getline(in, tok, ',')) {
    std::size_t used = 0;
    double v = -1;
    try {
      v = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (k >= 3 || used != tok.size() || !(v >= 0) || !std::isfinite(v))
      throw InputError("inverse: --weights '" + spec + "': expected first-seed, second-seed or WM,WA,WD (three numbers >= 0)");
    w[k++] = v;
  }
  if (k != 3) throw InputError("inverse: --weights '" + spec + "': expected first-seed, second-seed or WM,WA,WD (three numbers >= 0)");
  return w;
}

// Rows of numbers kept in memory (and in the checkpoint) until the outputs are written.
struct Rows {
  std::size_t width = 0;
  std::vector<std::vector<double>> rows;
  std::vector<double> flat() const {
    std::vector<double> out{double(width)};
    for (const auto& r : rows) out.insert(out.end(), r.begin(), r.end());
    return out;
  }
  void load(const std::vector<double>& f, const std::string& what) {
    if (f.empty() || f[0] != double(width) || (f.size() - 1) % width != 0)
      throw InputError(what + ": a checkpoint block of the wrong width (was the model or the targets file changed?)");
    rows.clear();
    for (std::size_t i = 1; i < f.size(); i += width) rows.emplace_back(f.begin() + i, f.begin() + i + width);
  }
};

}  // namespace

Command addInverseCommand(CLI::App& app) {
  auto o = std::make_shared<InverseJob>();
  CLI::App* sub = app.add_subcommand("inverse", "Inverse simulation: exciter activations that make the model's tissue points "
                                                "and markers follow measured trajectories");
  sub->add_option("model,--model", o->model, "Model file (model.json)")->required()->check(CLI::ExistingFile);
  sub->add_option("--targets", o->targets, "CSV of target positions over time (docs/inverse.md)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", o->out, "Output directory")->required();
  sub->add_option("--step", o->step, "Time step, s")->check(CLI::PositiveNumber);
  sub->add_option("--duration", o->duration, "Simulated time, s (default: the targets' time span)")->check(CLI::NonNegativeNumber);
  sub->add_option("--qp", o->qp, "QP solver")->check(CLI::IsMember({"ipopt", "boxqp"}));
  sub->add_option("--weights", o->weights,
                  "wm,wa,wd at once, or first-seed (1, 0.05, 0.05) or second-seed (alpha = beta = 0.005: 1, 0.005, 0.005); "
                  "the single-weight options override it");
  sub->add_option("--tracking-weight", o->wm, "wm (default 1; normalised by ||W H||_F^2 / n, docs/inverse.md)");
  sub->add_option("--activation-weight", o->wa, "wa (default 1e-4)");
  sub->add_option("--damping-weight", o->wd, "wd (default 1e-9 s^2 with --damping-form rate)");
  sub->add_option("--damping-form", o->dampingForm,
                  "rate: wd/2 ||(a - a_prev)/h||^2 (wd in s^2); artisynth: wd/(2h) ||a - a_prev||^2 (wd in s, as ArtiSynth's "
                  "DampingTerm), i.e. rate with wd * h")
      ->check(CLI::IsMember({"rate", "artisynth"}));
  sub->add_option("--interpolation", o->interpolation,
                  "Targets between their samples: cubic (C1 Hermite, Bessel tangents) or linear (the chord)")
      ->check(CLI::IsMember({"cubic", "linear"}))
      ->capture_default_str();
  sub->add_option("--exciter-weight", o->exciterWeights,
                  "NAME=R: exciter NAME's activation weight is R * wa (repeatable; default R = 1)");
  sub->add_option("--key-frames", o->keyFrames, "Time frames (rows of the targets, 1 = first) for the error tables, e.g. 8,10,14,23");
  sub->add_option("--key-times", o->keyTimes, "Times (s, on the targets' clock) for the error tables, e.g. 0.1,0.25");
  sub->add_option("--max-iterations", o->maxIterations, "QP / forward-step iterations per step (default 4)")->check(CLI::PositiveNumber);
  sub->add_option("--tolerance", o->tolerance, "Activation change that ends a step's iterations (default 2e-3)");
  sub->add_flag("--contact", o->contact, "Tongue-palate contact inside the step (the controller plans against it)");
  sub->add_option("--every", o->every, "Write the tongue VTU series every N steps")->check(CLI::PositiveNumber);
  sub->add_option("--gravity", o->gravity, "upright (the model file's), supine (MRI: -x) or off")
      ->check(CLI::IsMember({"upright", "supine", "off"}));
  sub->add_option("--checkpoint-every", o->checkpointEvery, "Save the run's state to OUT.checkpoint every N steps (0: never)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--resume", o->resume, "Continue an interrupted run from OUT.checkpoint (same inputs and options)");
  sub->add_option("--stop-after", o->stopAfter,
                  "Stop after N steps of this invocation, leaving the checkpoint (to test resuming); exit status 3")
      ->check(CLI::NonNegativeNumber);
  return {sub, [o]() { return runInverse(*o); }};
}

int runInverse(const InverseJob& job) {
  const InverseJob* o = &job;
  namespace fs = std::filesystem;
  const core::LoadedModel L = core::loadModel(o->model);
  model::CoupledOptions opt;
  opt.gravity = model::gravityForPosture(o->gravity, L.spec.gravity);
  opt.contact = o->contact;
  model::CoupledModel m(L, opt);
  m.initialize();
  TargetFile tf = readTargets(o->targets, L, m.tongueName());
  const double span = tf.trajectories.times.back() - tf.trajectories.times.front();
  const double T = o->duration > 0 ? o->duration : span;
  const int steps = static_cast<int>(std::lround(T / o->step));
  if (steps < 1) throw InputError(o->targets + ": the targets span less than one step");
  inverse::ControllerSettings cs;
  cs.solver = o->qp == "boxqp" ? inverse::QpSolver::BoxQp : inverse::QpSolver::Ipopt;
  if (!o->weights.empty()) {
    const std::array<double, 3> w = parseWeights(o->weights);
    cs.trackingWeight = w[0];
    cs.activationWeight = w[1];
    cs.dampingWeight = w[2];
  }
  if (o->wm >= 0) cs.trackingWeight = o->wm;
  if (o->wa >= 0) cs.activationWeight = o->wa;
  if (o->wd >= 0) cs.dampingWeight = o->wd;
  const double wdGiven = cs.dampingWeight;
  if (o->dampingForm == "artisynth") cs.dampingWeight *= o->step;
  if (o->maxIterations > 0) cs.maxIterations = o->maxIterations;
  if (o->tolerance >= 0) cs.tolerance = o->tolerance;
  std::vector<std::string> exciterNames;
  for (const auto& e : m.exciters().exciters()) exciterNames.push_back(e.name);
  if (!o->exciterWeights.empty()) {
    cs.exciterWeights.assign(exciterNames.size(), 1.0);
    for (const std::string& spec : o->exciterWeights) {
      const auto eq = spec.find('=');
      const std::string name = spec.substr(0, eq);
      double v = -1;
      std::size_t used = 0;
      if (eq != std::string::npos) try {
          v = std::stod(spec.substr(eq + 1), &used);
        } catch (const std::exception&) {
          used = 0;
        }
      if (eq == std::string::npos || used == 0 || used != spec.size() - eq - 1 || !(v >= 0) || !std::isfinite(v))
        throw InputError("inverse: --exciter-weight '" + spec + "': expected NAME=R with R a number >= 0");
      const auto it = std::find(exciterNames.begin(), exciterNames.end(), name);
      if (it == exciterNames.end())
        throw InputError("inverse: --exciter-weight '" + spec + "': the model has no exciter '" + name + "'");
      cs.exciterWeights[it - exciterNames.begin()] = v;
    }
  }
  std::vector<std::string> names;
  std::vector<bool> isMarker;
  for (const auto& g : tf.targets) {
    names.push_back(g.name);
    isMarker.push_back(g.kind == inverse::Target::Kind::Marker);
  }
  // The controller's clock starts at the targets' first time.
  const double t0 = tf.trajectories.times.front();
  std::vector<double> frameTimes = tf.trajectories.times;
  for (double& t : tf.trajectories.times) t -= t0;
  std::vector<inverse::KeyFrame> keys = inverse::parseKeyFrames(o->keyFrames, frameTimes, "--key-frames");
  for (const inverse::KeyFrame& k : inverse::parseKeyTimes(o->keyTimes, "--key-times")) keys.push_back(k);
  for (const inverse::KeyFrame& k : keys)
    if (k.time - t0 > steps * o->step + 1e-9 || k.time < t0 - 1e-9)
      throw InputError(o->targets + ": key frame " + k.label + " (t = " + core::formatDouble(k.time) +
                       " s) is outside the simulated time " + core::formatDouble(t0) + " .. " +
                       core::formatDouble(t0 + steps * o->step) + " s");
  tf.trajectories.interpolation = inverse::parseTargetInterpolation(o->interpolation, "--interpolation");
  inverse::InverseController c(m, std::move(tf.targets), tf.trajectories, cs);

  // What the run depends on: a checkpoint is used only by a run with the same.
  std::ostringstream fp;
  fp << "model " << core::fileDigest(o->model) << " targets " << core::fileDigest(o->targets) << " step " << core::formatDouble(o->step)
     << " steps " << steps << " qp " << o->qp << " weights " << core::formatDouble(cs.trackingWeight) << ","
     << core::formatDouble(cs.activationWeight) << "," << core::formatDouble(cs.dampingWeight) << " iterations " << cs.maxIterations
     << " tolerance " << core::formatDouble(cs.tolerance) << " gravity " << o->gravity << " contact " << o->contact
     << " every " << o->every << " interpolation " << o->interpolation;
  for (double r : cs.exciterWeights) fp << " " << core::formatDouble(r);
  const std::string fingerprint = fp.str();
  const fs::path work = o->out + ".checkpoint";  // checkpoint and VTU frames of the run in progress
  const fs::path stateFile = work / "state.bin";
  if (!o->resume && fs::exists(work)) {
    if (!(fs::is_directory(work) && (fs::is_empty(work) || fs::exists(stateFile))))
      throw InputError("inverse: " + work.string() + " exists and is not an inverse checkpoint; refusing to replace it");
    fs::remove_all(work);  // a fresh run: the old checkpoint goes
  }
  if (o->resume && !fs::exists(stateFile))
    throw InputError("inverse: --resume: no checkpoint " + stateFile.string() + " (the run finished or never started)");
  fs::create_directories(work);

  Rows acts, errs, tracked, areas;
  acts.width = 1 + exciterNames.size();
  errs.width = 2 + names.size();
  tracked.width = 1 + 6 * names.size();
  // The skinned airway follows the tongue and the bodies: its area function every step.
  model::ModelAirway airwaySkin(L, m);
  areas.width = 1 + model::ModelAirway::kPlanes;
  std::vector<core::PvdEntry> series;
  std::vector<double> stats(8, 0.0);  // sum, sum2, worst, iterations, max QP relative KKT, linearisations, rejected, damping retries
  std::vector<double> recTimes;
  std::vector<std::vector<inverse::Vec3>> recPos;
  core::VolumeMesh frame = L.components.at(m.tongueName());
  auto writeFrame = [&](int i) {
    for (int n = 0; n < m.tongue().numNodes(); ++n) frame.nodes[n] = m.solver().position(n) * 1e3;
    const std::string name = "tongue_" + std::to_string(i) + ".vtu";
    core::writeVtu((work / name).string(), frame, "mm");
    series.push_back({m.time() + t0, name, 0});
  };
  auto record = [&]() {  // target and model positions at the current time (mm)
    const std::vector<inverse::Vec3> x = c.targetPositions();
    recTimes.push_back(m.time());
    recPos.push_back(x);
    std::vector<double> r{m.time() + t0};
    for (std::size_t k = 0; k < x.size(); ++k) {
      const inverse::Vec3 g = c.trajectories().position(k, m.time());
      for (int d = 0; d < 3; ++d) r.push_back(x[k][d] * 1e3);
      for (int d = 0; d < 3; ++d) r.push_back(g[d] * 1e3);
    }
    tracked.rows.push_back(r);
    if (airwaySkin.enabled()) {
      std::vector<double> ar{m.time() + t0};
      for (double v : airwaySkin.update(m)) ar.push_back(v);
      areas.rows.push_back(ar);
    }
  };
  int done = 0;
  if (o->resume) {
    const inverse::Checkpoint ck = inverse::readCheckpoint(stateFile.string(), fingerprint);
    m.restore(ck.model);
    c.restoreState(ck.controller);
    done = ck.controller.steps;
    acts.load(ck.blocks.at("activations"), stateFile.string());
    errs.load(ck.blocks.at("errors"), stateFile.string());
    tracked.load(ck.blocks.at("tracked"), stateFile.string());
    if (airwaySkin.enabled()) {
      if (!ck.blocks.count("areas"))
        throw InputError(stateFile.string() + ": the checkpoint has no airway areas (written by an older orosim); rerun without --resume");
      areas.load(ck.blocks.at("areas"), stateFile.string());
    }
    stats = ck.blocks.at("stats");
    stats.resize(8, 0.0);  // a checkpoint from before the rejected-step and damping-retry counts
    const std::vector<double>& st = ck.blocks.at("series_times");
    const std::vector<std::string>& sn = ck.texts.at("series_files");
    for (std::size_t k = 0; k < sn.size(); ++k) series.push_back({st.at(k), sn[k], 0});
    for (const auto& r : tracked.rows) {
      recTimes.push_back(r[0] - t0);
      std::vector<inverse::Vec3> x;
      for (std::size_t k = 0; k < names.size(); ++k)
        x.emplace_back(r[1 + 6 * k] * 1e-3, r[2 + 6 * k] * 1e-3, r[3 + 6 * k] * 1e-3);
      recPos.push_back(x);
    }
    recPos.back() = c.targetPositions();  // the exact (unrounded) current positions
    core::logInfo() << "inverse: resuming at step " << done << " of " << steps << " (t = " << m.time() + t0 << " s)";
  } else {
    writeFrame(0);
    record();
  }
  auto saveCheckpoint = [&]() {
    inverse::Checkpoint ck;
    ck.fingerprint = fingerprint;
    ck.model = m.snapshot();
    ck.controller = c.state();
    ck.blocks["activations"] = acts.flat();
    ck.blocks["errors"] = errs.flat();
    ck.blocks["tracked"] = tracked.flat();
    if (airwaySkin.enabled()) ck.blocks["areas"] = areas.flat();
    ck.blocks["stats"] = stats;
    std::vector<double> st;
    std::vector<std::string> sn;
    for (const auto& e : series) st.push_back(e.time), sn.push_back(e.file);
    ck.blocks["series_times"] = st;
    ck.texts["series_files"] = sn;
    inverse::writeCheckpoint(stateFile.string(), ck);
  };
  core::Progress bar("inverse", steps);
  bar.update(done);
  int thisRun = 0;
  for (int i = done + 1; i <= steps; ++i) {
    const inverse::ControllerStep s = c.step(o->step);
    stats[3] += s.iterations;
    stats[4] = std::max(stats[4], s.qpRelativeKkt);
    stats[5] += s.linearisations;
    stats[6] += s.rejected;
    stats[7] += s.dampingRetries;
    std::vector<double> a{s.time + t0};
    a.insert(a.end(), s.activations.begin(), s.activations.end());
    acts.rows.push_back(a);
    std::vector<double> e{s.time + t0};
    const std::vector<inverse::Vec3> x = c.targetPositions();
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double d = (x[k] - c.trajectories().position(k, s.time)).norm() * 1e3;
      e.push_back(d);
      stats[0] += d;
      stats[1] += d * d;
      stats[2] = std::max(stats[2], d);
    }
    e.push_back(s.trackingError * 1e3);
    errs.rows.push_back(e);
    record();
    if (i % o->every == 0 || i == steps) writeFrame(i);
    bar.update(i);
    ++thisRun;
    const bool stop = o->stopAfter > 0 && thisRun >= o->stopAfter && i < steps;
    if (i < steps && ((o->checkpointEvery > 0 && i % o->checkpointEvery == 0) || stop)) saveCheckpoint();
    if (stop) {
      core::logInfo() << "inverse: stopped after " << i << " of " << steps << " steps (--stop-after); "
                      << stateFile.string() << " holds the state, continue with --resume";
      return 3;
    }
  }
  bar.finish();
  core::StagedDirectory staged(o->out, "summary.json", "inverse");  // written as OUT.partial, renamed at the end
  const fs::path tmp(staged.path());
  for (const auto& e : series) fs::copy_file(work / e.file, tmp / e.file);
  core::CsvTable ta, te, tt, tk, tkt;
  ta.comments = {"activation of each exciter (0..1) applied over the step ending at time_s"};
  ta.columns = {"time_s"};
  ta.columns.insert(ta.columns.end(), exciterNames.begin(), exciterNames.end());
  ta.rows = acts.rows;
  te.comments = {"unit: mm (distance of each target to its trajectory after each step)"};
  te.columns = {"time_s"};
  te.columns.insert(te.columns.end(), names.begin(), names.end());
  te.columns.push_back("rms");
  te.rows = errs.rows;
  tt.comments = {"unit: mm", "NAME_x.. the model's tracked point, NAME_target_x.. its target at time_s"};
  tt.columns = {"time_s"};
  for (const auto& n : names)
    for (const char* suf : {"_x", "_y", "_z", "_target_x", "_target_y", "_target_z"}) tt.columns.push_back(n + suf);
  tt.rows = tracked.rows;
  const std::vector<inverse::KeyFrameError> kf =
      inverse::keyFrameErrors(keys, recTimes, recPos, c.trajectories(), isMarker);
  // Key times are on the targets' clock; keyFrameErrors works on the controller's.
  tk.comments = {"unit: mm", "tracking error at the key frames over the tongue targets, the jaw markers and all: mean, "
                             "std (n - 1) and max (the first seed's Tables 3 and 4)"};
  tk.columns = {"frame", "time_s", "tongue_n", "tongue_mean", "tongue_std", "tongue_max", "jaw_n", "jaw_mean",
                "jaw_std", "jaw_max", "all_n", "all_mean", "all_std", "all_max"};
  tkt.comments = {"unit: mm (distance of each target to its trajectory at each key frame)"};
  tkt.columns = {"frame", "time_s"};
  tkt.columns.insert(tkt.columns.end(), names.begin(), names.end());
  nlohmann::ordered_json jk = nlohmann::ordered_json::array();
  for (const inverse::KeyFrameError& k : kf) {
    auto st = [](const inverse::ErrorStats& s) {
      return std::vector<double>{double(s.count), s.mean * 1e3, s.std * 1e3, s.max * 1e3};
    };
    std::vector<double> r{double(k.key.frame), k.key.time};
    for (const auto* s : {&k.tongue, &k.jaw, &k.all})
      for (double v : st(*s)) r.push_back(v);
    tk.rows.push_back(r);
    std::vector<double> rt{double(k.key.frame), k.key.time};
    for (double e : k.perTarget) rt.push_back(e * 1e3);
    tkt.rows.push_back(rt);
    auto js = [](const inverse::ErrorStats& s) {
      return nlohmann::ordered_json{{"n", s.count}, {"mean_mm", s.mean * 1e3}, {"std_mm", s.std * 1e3}, {"max_mm", s.max * 1e3}};
    };
    jk.push_back({{"label", k.key.label}, {"frame", k.key.frame}, {"time_s", k.key.time}, {"tongue", js(k.tongue)},
                  {"jaw", js(k.jaw)}, {"all", js(k.all)}});
  }
  core::writeCsv((tmp / "activations.csv").string(), ta);
  core::writeCsv((tmp / "tracking_error.csv").string(), te);
  core::writeCsv((tmp / "tracked_positions.csv").string(), tt);
  if (airwaySkin.enabled()) {
    core::CsvTable taf = airwaySkin.table();
    taf.rows = areas.rows;
    core::writeCsv((tmp / "area_function.csv").string(), taf);
  }
  if (!keys.empty()) {
    core::writeCsv((tmp / "key_frames.csv").string(), tk);
    core::writeCsv((tmp / "key_frame_targets.csv").string(), tkt);
  }
  std::vector<double> plotTimes;
  std::vector<std::vector<double>> plotActs;
  for (const auto& r : acts.rows) {
    plotTimes.push_back(r[0]);
    plotActs.emplace_back(r.begin() + 1, r.end());
  }
  inverse::writeActivationPlot((tmp / "activations.svg").string(), plotTimes, plotActs, exciterNames, keys,
                               "Estimated activations: " + fs::path(o->targets).filename().string());
  core::writePvd((tmp / "tongue.pvd").string(), series);
  const double n = double(steps) * names.size();
  const double mean = stats[0] / n, sd = std::sqrt(std::max(0.0, stats[1] / n - mean * mean));
  nlohmann::ordered_json j{{"model", o->model},
                           {"targets", o->targets},
                           {"steps", steps},
                           {"step_s", o->step},
                           {"qp", o->qp},
                           {"interpolation", o->interpolation},
                           {"weights", {{"wm", cs.trackingWeight},
                                        {"wa", cs.activationWeight},
                                        {"wd_s2", cs.dampingWeight},
                                        {"wd_given", wdGiven},
                                        {"damping_form", o->dampingForm},
                                        {"exciter_weights", cs.exciterWeights}}},
                           {"iterations_per_step", stats[3] / steps},
                           {"linearisations_per_step", stats[5] / steps},
                           {"rejected_per_step", stats[6] / steps},
                           {"damping_retries_per_step", stats[7] / steps},
                           {"qp_max_relative_kkt", stats[4]},
                           {"tracking_error_mean_mm", mean},
                           {"tracking_error_std_mm", sd},
                           {"tracking_error_max_mm", stats[2]},
                           {"key_frames", jk}};
  core::writeFileAtomic((tmp / "summary.json").string(), j.dump(2) + "\n");
  staged.commit();
  fs::remove_all(work);
  core::logInfo() << "inverse: " << steps << " steps, tracking error " << mean << " +- " << sd << " mm (max " << stats[2]
                  << " mm); " << o->out;
  return 0;
}

}  // namespace orosim::cli
