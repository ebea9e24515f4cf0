#include "src/cli/run_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>

#include "acoustics/area_file.h"
#include "acoustics/time_domain.h"
#include "acoustics/tube.h"
#include "inverse/controller.h"
#include "src/cli/jobs.h"
#include "src/cli/run_results.h"
#include "src/core/atomic_file.h"
#include "src/core/csv.h"
#include "src/core/dataset.h"
#include "src/core/digest.h"
#include "src/core/error.h"
#include "src/core/json_text.h"
#include "src/core/log.h"
#include "src/core/model_loader.h"
#include "src/core/text_input.h"

namespace orosim::cli {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

nlohmann::ordered_json defaultRunConfig() {
  const inverse::ControllerSettings cs;  // the inverse's own defaults
  std::ostringstream w;
  w << cs.trackingWeight << "," << cs.activationWeight << "," << cs.dampingWeight;
  json c;
  c["register"] = {{"surface_tolerance_mm", 0.3}, {"orientation_search", true}};
  c["motion"] = {{"source", "fields"},      {"points", 40},          {"left_half", false},   {"radius_mm", 2.0},
                 {"key_frames_only", false}, {"interpolation", "linear"}, {"jaw", true},     {"harp_stride", 3}, {"harp", "chain"}, {"harp_gate", 0.0}};
  c["inverse"] = {{"step_s", 0.01},           {"qp", "ipopt"},         {"weights", w.str()},
                  {"damping_form", "rate"},   {"max_iterations", cs.maxIterations}, {"tolerance", cs.tolerance},
                  {"contact", false},         {"gravity", "off"},      {"vtu_every", 1},
                  {"checkpoint_every", 10},   {"stop_after", 0},       {"interpolation", "cubic"}};
  c["acoustics"] = {{"subglottal_pressure_pa", 800.0}, {"tension", acoustics::GlottisParams{}.tension},
                    {"f0_hz", 0.0},                    {"area_floor_mm2", 1.0},
                    {"duration_s", 0.0},               {"formants_compared", 2}};
  c["report"] = {{"active_threshold", 0.05}, {"vowels", {"@", "i", "a", "e", "o", "u"}}};
  return c;
}

namespace {

// Overrides `base` with `over` key by key; every key of `over` must exist in `base` with a
// value of the same JSON type (numbers of any kind are one type).
void mergeChecked(json& base, const nlohmann::json& over, const std::string& path, const std::string& prefix) {
  if (!over.is_object()) throw InputError(path + ": " + (prefix.empty() ? "the config" : prefix) + ": expected a JSON object");
  for (const auto& [k, v] : over.items()) {
    const std::string where = prefix.empty() ? k : prefix + "." + k;
    if (!base.contains(k)) {
      std::string known;
      for (const auto& [bk, bv] : base.items()) known += (known.empty() ? "" : ", ") + bk;
      throw InputError(path + ": unknown config key '" + where + "' (known here: " + known + ")");
    }
    json& b = base[k];
    if (b.is_object()) {
      mergeChecked(b, v, path, where);
      continue;
    }
    const bool sameType = (b.is_number() && v.is_number()) || (b.is_boolean() && v.is_boolean()) ||
                          (b.is_string() && v.is_string()) || (b.is_array() && v.is_array());
    if (!sameType) throw InputError(path + ": config key '" + where + "': expected a value like " + b.dump() + ", got " + v.dump());
    b = v;
  }
}

// The digests of every regular file under `dir` (relative paths, sorted), one line each.
std::string treeDigest(const fs::path& dir, json* record = nullptr, const std::string& prefix = "") {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(fs::relative(e.path(), dir).generic_string());
  std::sort(files.begin(), files.end());
  std::string all;
  for (const std::string& f : files) {
    const std::string d = core::fileDigest((dir / f).string());
    all += f + " " + d + "\n";
    if (record) (*record)[prefix + f] = d;
  }
  return all;
}

// Thrown by a stage body that stopped on purpose (inverse.stop_after): the stage is not
// marked done, its checkpoint stays, and the run exits with status 3.
struct StageStopped {};

struct StageInfo {
  std::string name, key;
  double seconds = 0;
  bool cached = false;
};

// One stage: skipped when OUT/stages/NAME/stage.json records the same key; otherwise the old
// directory goes, `body` writes the stage (whole, or throws), and stage.json marks it done.
class Stages {
 public:
  explicit Stages(fs::path dir) : dir_(std::move(dir)) { fs::create_directories(dir_); }
  fs::path path(const std::string& name) const { return dir_ / name; }
  const std::string& key(const std::string& name) const { return keys_.at(name); }
  const std::vector<StageInfo>& infos() const { return infos_; }

  void run(const std::string& name, const std::string& keyText, const std::function<void(const fs::path&)>& body) {
    const std::string key = core::textDigest(keyText);
    keys_[name] = key;
    const fs::path d = path(name), marker = d / "stage.json";
    const auto t0 = std::chrono::steady_clock::now();
    StageInfo info{name, key, 0, false};
    ++count_;
    if (fs::exists(marker)) {
      try {
        std::ifstream in(marker);
        const nlohmann::json j = nlohmann::json::parse(in);
        if (j.value("key", "") == key) {
          info.cached = true;
          info.seconds = j.value("seconds", 0.0);
          core::logInfo() << "run: [" << count_ << "] " << name << ": up to date (cached, key " << key << ")";
          infos_.push_back(info);
          return;
        }
      } catch (const nlohmann::json::exception&) {
        // An unreadable marker: the stage is redone.
      }
    }
    core::logInfo() << "run: [" << count_ << "] " << name << " ...";
    if (fs::exists(marker)) fs::remove(marker);  // no longer valid while the stage is redone
    try {
      body(d);
    } catch (const StageStopped&) {
      core::logInfo() << "run: [" << count_ << "] " << name << ": stopped (stop_after); rerun to resume";
      return;
    }
    info.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json j{{"stage", name}, {"key", key}, {"seconds", info.seconds}, {"orosim_version", OROSIM_VERSION}};
    core::writeFileAtomic(marker.string(), j.dump(2) + "\n");
    core::logInfo() << "run: [" << count_ << "] " << name << ": done in " << std::fixed << std::setprecision(1) << info.seconds << " s";
    infos_.push_back(info);
  }

 private:
  fs::path dir_;
  std::map<std::string, std::string> keys_;
  std::vector<StageInfo> infos_;
  int count_ = 0;
};

void removeStale(const fs::path& d) {
  // Only our own stage directories are here; a stale one goes before the stage is redone.
  fs::remove_all(d);
}

// Values checked before any work: enumerations and ranges (each stage checks again).
void validateRunConfig(const json& c, const std::string& path) {
  const std::string where = path.empty() ? "config" : path;
  auto oneOf = [&](const char* sec, const char* key, std::initializer_list<const char*> allowed) {
    const std::string v = c.at(sec).at(key).get<std::string>();
    std::string list;
    for (const char* a : allowed) {
      if (v == a) return;
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    throw InputError(where + ": config key '" + sec + "." + key + "': '" + v + "' (expected one of " + list + ")");
  };
  auto positive = [&](const char* sec, const char* key, bool zeroOk) {
    const double v = c.at(sec).at(key).get<double>();
    if (!std::isfinite(v) || v < 0 || (!zeroOk && v == 0))
      throw InputError(where + ": config key '" + sec + "." + key + "': " + core::describeNumber(v) + " (expected a number " +
                       (zeroOk ? ">= 0" : "> 0") + ")");
  };
  oneOf("motion", "source", {"fields", "tagged"});
  oneOf("motion", "interpolation", {"linear", "cubic"});
  oneOf("motion", "harp", {"chain", "sweep"});
  oneOf("inverse", "qp", {"ipopt", "boxqp"});
  oneOf("inverse", "damping_form", {"rate", "artisynth"});
  oneOf("inverse", "interpolation", {"cubic", "linear"});
  oneOf("inverse", "gravity", {"upright", "supine", "off"});
  positive("register", "surface_tolerance_mm", true);
  positive("motion", "points", false);
  positive("motion", "radius_mm", true);
  positive("motion", "harp_stride", false);
  positive("motion", "harp_gate", true);
  positive("inverse", "step_s", false);
  positive("inverse", "max_iterations", false);
  positive("inverse", "tolerance", true);
  positive("inverse", "vtu_every", false);
  positive("inverse", "checkpoint_every", true);
  positive("inverse", "stop_after", true);
  positive("acoustics", "subglottal_pressure_pa", false);
  positive("acoustics", "tension", false);
  positive("acoustics", "f0_hz", true);
  positive("acoustics", "area_floor_mm2", false);
  positive("acoustics", "duration_s", true);
  positive("acoustics", "formants_compared", false);
  positive("report", "active_threshold", true);
  if (c["acoustics"]["formants_compared"].get<int>() > 3)
    throw InputError(where + ": config key 'acoustics.formants_compared': at most 3 (F1-F3 are computed)");
  for (const auto& v : c["report"]["vowels"])
    if (!v.is_string()) throw InputError(where + ": config key 'report.vowels': expected phoneme labels (strings), got " + v.dump());
}

}  // namespace

nlohmann::ordered_json readRunConfig(const std::string& path) {
  json c = defaultRunConfig();
  if (path.empty()) return c;
  if (!fs::is_regular_file(path)) throw InputError(path + ": cannot open the config file");
  const nlohmann::json j = core::parseJsonText(core::readFileBytes(path), path);
  mergeChecked(c, j, path, "");
  validateRunConfig(c, path);
  return c;
}

int runPipeline(const RunJob& job) {
  const auto tStart = std::chrono::steady_clock::now();
  const json cfg = readRunConfig(job.config);
  // 1. Check everything cheap before any heavy work (exit 2 on bad data).
  const fs::path templDir = fs::is_directory(job.templ) ? fs::path(job.templ) : fs::path(job.templ).parent_path();
  const fs::path templModel = templDir / "model.json";
  if (!fs::exists(templModel)) throw InputError(templModel.string() + ": no template model file (expected DIR/model.json)");
  const core::SpeakerDataset d = core::readDataset(job.speaker);
  core::validateDatasetData(d);
  if (d.keyFrames.empty()) core::logWarn() << d.manifest << ": no key_frames; the report's per-phoneme tables stay empty";
  const json& cm = cfg["motion"];
  if (cm["source"] == "tagged" && d.tagged.empty())
    throw InputError(d.manifest + ": motion.source is 'tagged' but the dataset has no tagged slices (tagged)");
  if (fs::exists(job.out) && !fs::is_directory(job.out)) throw InputError(job.out + ": exists and is not a directory");
  if (fs::exists(job.out) && !fs::is_empty(job.out) && !fs::exists(fs::path(job.out) / "run.json"))
    throw InputError(job.out + ": exists, is not empty and is not an orosim run directory (no run.json); refusing to write into it");
  fs::create_directories(job.out);
  const fs::path out(job.out);
  core::writeFileAtomic((out / "run.json").string(),
                        json{{"format", "orosim-run"}, {"speaker", d.dir}, {"template", templDir.string()}}.dump(2) + "\n");
  core::writeFileAtomic((out / "config.json").string(), cfg.dump(2) + "\n");

  // Input digests: the template directory and the dataset files each stage reads.
  json inputs;
  const std::string templDigest = core::textDigest(treeDigest(templDir));
  inputs["template"] = templDigest;
  json files;
  auto digestOf = [&](const std::vector<std::string>& paths) {
    std::string all;
    for (const std::string& p : paths) {
      if (p.empty()) continue;
      const std::string rel = fs::relative(p, d.dir).generic_string();
      const std::string dg = core::fileDigest(p);
      files[rel] = dg;
      all += rel + " " + dg + "\n";
    }
    return all;
  };
  const std::string manifestDigest = digestOf({d.manifest});
  std::vector<std::string> surfaceFiles;
  for (const auto& [n, p] : d.surfaces) surfaceFiles.push_back(p);
  const std::string surfacesDigest = digestOf(surfaceFiles);
  std::vector<std::string> motionFiles = d.motionFields;
  motionFiles.push_back(d.motionMask);
  motionFiles.push_back(d.jawPoints);
  if (cm["source"] == "tagged") {
    motionFiles.push_back(d.tagged);
    for (const auto& e : fs::recursive_directory_iterator(fs::path(d.tagged).parent_path()))
      if (e.is_regular_file() && e.path() != fs::path(d.tagged)) motionFiles.push_back(e.path().string());
    motionFiles.insert(motionFiles.end(), d.cineVolumes.begin(), d.cineVolumes.end());
    motionFiles.insert(motionFiles.end(), d.cineIsotropic.begin(), d.cineIsotropic.end());
  }
  const std::string motionDigest = digestOf(motionFiles);
  const std::string airwayDigest = digestOf({d.airwayAreaFunction});
  inputs["files"] = files;

  Stages st(out / "stages");
  // The stages' code: the version and the program's own digest, so a rebuilt orosim redoes
  // the stages rather than trusting results of other code under the same version.
  std::string version = OROSIM_VERSION;
  if (fs::exists("/proc/self/exe")) version += " " + core::fileDigest("/proc/self/exe");
  // 2. Registration.
  st.run("register", "register " + version + "\n" + cfg["register"].dump() + "\ntemplate " + templDigest + "\n" + manifestDigest +
                         surfacesDigest,
         [&](const fs::path& dir) {
           removeStale(dir);
           RegisterJob r;
           r.templ = templDir.string();
           r.speaker = d.dir;
           r.out = dir.string();
           r.tolerance = cfg["register"]["surface_tolerance_mm"].get<double>();
           r.noOrientationSearch = !cfg["register"]["orientation_search"].get<bool>();
           runRegister(r);
         });
  const fs::path speakerModel = st.path("register") / "model.json";
  // 3. Motion: control-point and jaw-marker trajectories.
  st.run("motion", "motion " + version + "\n" + cm.dump() + "\n" + st.key("register") + "\n" + manifestDigest + motionDigest,
         [&](const fs::path& dir) {
           removeStale(dir);
           MotionJob m;
           m.speaker = d.dir;
           m.model = speakerModel.string();
           m.out = dir.string();
           m.source = cm["source"].get<std::string>();
           m.points = cm["points"].get<int>();
           m.left = cm["left_half"].get<bool>();
           m.radius = cm["radius_mm"].get<double>();
           m.keyFrames = cm["key_frames_only"].get<bool>();
           m.interpolation = cm["interpolation"].get<std::string>();
           m.noJaw = !cm["jaw"].get<bool>();
           m.stride = cm["harp_stride"].get<int>();
           m.harp = cm["harp"].get<std::string>();
           m.harpGate = cm["harp_gate"].get<double>();
           runMotion(m);
         });
  // 4. Inverse simulation over all TFs (resumes an interrupted run of the same key).
  const json& ci = cfg["inverse"];
  std::string keyFrameSpec;
  for (const auto& [ph, tf] : d.keyFrames) keyFrameSpec += (keyFrameSpec.empty() ? "" : ",") + std::to_string(tf);
  json ciKey = ci;
  ciKey.erase("stop_after");  // stopping early (to test resuming) does not change the result
  ciKey.erase("checkpoint_every");
  bool stopped = false;
  st.run("inverse", "inverse " + version + "\n" + ciKey.dump() + "\n" + st.key("motion") + "\n" + st.key("register") + "\n" + keyFrameSpec,
         [&](const fs::path& dir) {
           const fs::path keyFile = dir.string() + ".key";
           const fs::path state = fs::path(dir.string() + ".checkpoint") / "state.bin";
           bool resume = false;
           if (fs::exists(state) && fs::exists(keyFile)) {
             std::ifstream k(keyFile);
             std::string old;
             std::getline(k, old);
             resume = old == st.key("inverse");
           }
           if (!resume) removeStale(dir);
           core::writeFileAtomic(keyFile.string(), st.key("inverse") + "\n");
           InverseJob iv;
           iv.model = speakerModel.string();
           iv.targets = (st.path("motion") / "targets.csv").string();
           iv.out = dir.string();
           iv.step = ci["step_s"].get<double>();
           iv.qp = ci["qp"].get<std::string>();
           iv.weights = ci["weights"].get<std::string>();
           iv.dampingForm = ci["damping_form"].get<std::string>();
           iv.interpolation = ci["interpolation"].get<std::string>();
           iv.maxIterations = ci["max_iterations"].get<int>();
           iv.tolerance = ci["tolerance"].get<double>();
           iv.contact = ci["contact"].get<bool>();
           iv.gravity = ci["gravity"].get<std::string>();
           iv.every = ci["vtu_every"].get<int>();
           iv.checkpointEvery = ci["checkpoint_every"].get<int>();
           iv.keyFrames = keyFrameSpec;
           iv.resume = resume;
           iv.stopAfter = ci["stop_after"].get<int>();
           if (resume) core::logInfo() << "run: inverse: resuming the interrupted run";
           if (runInverse(iv) == 3) {
             stopped = true;
             throw StageStopped();
           }
           fs::remove(keyFile);
         });
  if (stopped) return 3;
  // 5. Acoustics: speech from the simulated area function, formants per TF of the simulated
  // and the measured (segmented) area functions.
  const json& ca = cfg["acoustics"];
  st.run("acoustics", "acoustics " + version + "\n" + ca.dump() + "\n" + st.key("inverse") + "\n" + airwayDigest, [&](const fs::path& dir) {
    // runAcoustics writes into a directory it does not stage itself: DIR.partial, renamed when whole.
    core::StagedDirectory staged(dir.string(), "formants.csv", "run");
    const fs::path tmp(staged.path());
    {
      AcousticsJob a;
      a.run = st.path("inverse").string();
      a.out = tmp.string();
      a.truth = d.airwayAreaFunction;
      a.ps = ca["subglottal_pressure_pa"].get<double>();
      a.tension = ca["tension"].get<double>();
      a.f0 = ca["f0_hz"].get<double>();
      a.areaFloor = ca["area_floor_mm2"].get<double>();
      a.duration = ca["duration_s"].get<double>();
      runAcoustics(a);
      writeFormantsPerFrame(tmp.string(), (st.path("inverse") / "area_function.csv").string(), d.airwayAreaFunction, d.times,
                            a.areaFloor);
    }
    staged.commit();
  });
  // 6. Results and report (always rebuilt: cheap, and it records this run's stage table).
  RunResultsInput ri;
  ri.dataset = &d;
  ri.config = cfg;
  ri.inputs = inputs;
  ri.stagesDir = (out / "stages").string();
  for (const StageInfo& s : st.infos()) ri.stages.push_back({{"name", s.name}, {"key", s.key}, {"seconds", s.seconds}, {"cached", s.cached}});
  const json results = buildRunResults(ri);
  writeRunOutputs(out.string(), results, ri);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - tStart).count();
  core::logInfo() << "run: " << d.name << " done in " << std::fixed << std::setprecision(1) << total << " s: " << (out / "report.html").string()
                  << ", " << (out / "results.json").string();
  return 0;
}

}  // namespace orosim::cli
