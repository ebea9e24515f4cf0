// `orosim run` end to end on the mini phantom: every stage runs, results.json has every
// field of docs/run.md, the tongue follows the phantom's noise-free truth within 1.5 mm and
// the vowel formants are within 10 % of the formants of the truth's own area function (the
// truth/ folder the pipeline never reads). Then the cache (a rerun redoes nothing; a changed
// acoustics option redoes only acoustics), an interrupted inverse resumed to the same
// activations, and bad datasets stopped before any work with exit status 2.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "acoustics/area_file.h"
#include "acoustics/time_domain.h"
#include "acoustics/tube.h"
#include "src/core/io_surface.h"
#include "src/phantom/phantom.h"
#include "tests/cli/cli_test_util.h"
#include "tests/integration/truth_tracking.h"

using namespace orosim;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

json readJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::map<std::string, bool> cachedStages(const json& results) {
  std::map<std::string, bool> m;
  for (const auto& s : results.at("stages")) m[s.at("name").get<std::string>()] = s.at("cached").get<bool>();
  return m;
}

// The mini phantom (no cine, no tagged slices: the run's default motion source is the
// fields), made by the CTest fixture pipeline_mini_phantom, or here when run by hand.
const fs::path& miniSpeaker() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / "orosim_pipeline_mini";
    if (!fs::exists(d / "manifest.json")) {
      const auto r = clitest::run("phantom --preset mini --no-cine --no-tagged --out " + d.string());
      EXPECT_EQ(r.code, 0) << r.out;
    }
    return d;
  }();
  return dir;
}

// The template at the mini's coarse resolution (tests/pipeline/coarse_template.json), made by
// the fixture pipeline_coarse_template, or here when run by hand.
std::string templateDir() {
  static const std::string dir = [] {
    const fs::path d = fs::temp_directory_path() / "orosim_pipeline_template";
    if (!fs::exists(d / "model.json")) {
      const auto r = clitest::run("template --params " + std::string(OROSIM_SOURCE_DIR) + "/tests/pipeline/coarse_template.json --out " +
                                  d.string());
      EXPECT_EQ(r.code, 0) << r.out;
    }
    return d.string();
  }();
  return dir;
}

}  // namespace

TEST(RunPipeline, MiniPhantomEndToEnd) {
  const fs::path speaker = miniSpeaker();
  const fs::path out = clitest::scratchDir("run_mini_out", false);
  const phantom::PhantomOptions o = phantom::phantomPreset("mini");
  auto r = clitest::run("run --speaker " + speaker.string() + " --template " + templateDir() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  int number = 0;
  for (const char* stage : {"register", "motion", "inverse", "acoustics"}) {
    EXPECT_TRUE(fs::exists(out / "stages" / stage / "stage.json")) << stage;
    // Progress: one line per stage with its elapsed time.
    const std::string line = "run: [" + std::to_string(++number) + "] " + stage + ": done in ";
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  }
  for (const char* f : {"results.json", "config.json", "activations.csv", "tracking_error.csv", "area_function.csv",
                        "formants_per_tf.csv", "registration_error.csv", "speech.wav", "tongue.pvd"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const json res = readJson(out / "results.json");
  // Every field of the schema (docs/run.md).
  for (const char* k : {"format", "version", "orosim_version", "versions", "speaker", "config", "inputs", "stages", "registration", "tracking",
                        "activations", "area_function", "formants", "midsagittal", "audio"})
    EXPECT_TRUE(res.contains(k)) << k;
  EXPECT_EQ(res["speaker"]["frames"], o.utterance.frames);
  EXPECT_EQ(res["speaker"]["key_frames"].size(), 4u);
  EXPECT_GE(res["registration"]["components"].size(), 5u);
  for (const auto& c : res["registration"]["components"]) EXPECT_LT(c["after_mean_mm"].get<double>(), 1.0) << c["name"];
  EXPECT_EQ(res["tracking"]["key_frames"].size(), 4u);
  EXPECT_EQ(res["activations"]["exciters"].size(), 27u);
  EXPECT_EQ(res["activations"]["per_phoneme"].size(), 4u);
  EXPECT_EQ(res["area_function"]["vowels"].size(), 2u);  // @ and i
  for (const auto& v : res["area_function"]["vowels"]) {
    EXPECT_EQ(v["simulated_mm2"].size(), 20u);
    EXPECT_EQ(v["measured_mm2"].size(), 20u);
  }
  EXPECT_EQ(res["formants"]["per_frame"]["time_s"].size(), static_cast<std::size_t>(o.utterance.frames));
  EXPECT_FALSE(res["formants"]["mean_abs_error_percent"].is_null());
  EXPECT_EQ(res["midsagittal"]["key_frames"].size(), 4u);
  for (const auto& k : res["midsagittal"]["key_frames"]) EXPECT_GE(k["tongue"].size(), 1u);
  EXPECT_GT(res["audio"]["seconds"].get<double>(), 0.1);
  for (const auto& s : res["stages"]) EXPECT_FALSE(s["cached"].get<bool>()) << s["name"];

  // Tongue tracking against the noise-free truth.
  const inttest::TrackingError e = inttest::trackingAgainstTruth(speaker / "truth", (out / "stages/motion/control_points.csv").string(),
                                                                 out / "stages/inverse", o.utterance.frames, o.utterance.framePeriod);
  // Formants of the simulated area function against those of the truth's area function.
  const acoustics::TubeOptions to = acoustics::SpeechOptions::standard().tubeOptions();
  const acoustics::AreaInput truthArea = acoustics::readAreaFile((speaker / "truth/area_function.csv").string());
  const acoustics::AreaInput simArea = acoustics::readAreaFile((out / "area_function.csv").string());
  double worst = 0, sum = 0;
  int n = 0;
  for (const auto& v : res["formants"]["vowels"]) {
    const double t = v["time_s"].get<double>();
    const auto ft = acoustics::formants(acoustics::frameAt(truthArea, t), to);
    const auto fs_ = acoustics::formants(acoustics::frameAt(simArea, t), to);
    for (int i = 0; i < 2; ++i) {
      const double pc = 100 * std::abs(fs_.at(i).frequency - ft.at(i).frequency) / ft.at(i).frequency;
      std::printf("  vowel %s F%d: simulated %.0f Hz, truth %.0f Hz, measured (segmented) %.0f Hz: %.1f %%\n",
                  v["label"].get<std::string>().c_str(), i + 1, fs_[i].frequency, ft[i].frequency,
                  v["measured_hz"][i].get<double>(), pc);
      worst = std::max(worst, pc);
      sum += pc;
      ++n;
    }
  }
  std::printf("orosim run (mini): tongue vs noise-free truth mean %.3f mm (max %.3f mm) over %zu points; vs measured targets "
              "%.3f mm; vowel F1/F2 vs truth mean %.1f %% (max %.1f %%), vs measured %.1f %% (the seeds: 1.15 mm, 6 %%)\n",
              e.mean, e.worst, e.points, res["tracking"]["tongue_mean_mm"].get<double>(), sum / n, worst,
              res["formants"]["mean_abs_error_percent"].get<double>());
  EXPECT_LT(e.mean, 1.5);
  EXPECT_LT(sum / n, 10.0);
  EXPECT_LT(res["formants"]["mean_abs_error_percent"].get<double>(), 10.0);

  // A rerun redoes nothing; the same results.
  const std::string acts = readText(out / "activations.csv");
  r = clitest::run("run --speaker " + speaker.string() + " --template " + templateDir() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const auto& [name, cached] : cachedStages(readJson(out / "results.json"))) EXPECT_TRUE(cached) << name;
  EXPECT_EQ(readText(out / "activations.csv"), acts);
  // Changing only an acoustics option redoes only acoustics.
  const fs::path cfg = out.parent_path() / "run_mini_acoustics.json";
  std::ofstream(cfg) << R"({"acoustics": {"subglottal_pressure_pa": 600}})";
  r = clitest::run("run --speaker " + speaker.string() + " --template " + templateDir() + " --out " + out.string() + " --config " +
                   cfg.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto c = cachedStages(readJson(out / "results.json"));
  EXPECT_TRUE(c.at("register"));
  EXPECT_TRUE(c.at("motion"));
  EXPECT_TRUE(c.at("inverse"));
  EXPECT_FALSE(c.at("acoustics"));
  EXPECT_EQ(readJson(out / "config.json")["acoustics"]["subglottal_pressure_pa"], 600);
}

// An inverse stopped part way (as a crash or Ctrl-C would) leaves the completed stages and its
// checkpoint; the rerun resumes and ends with the activations of an uninterrupted run.
TEST(RunPipeline, InterruptedInverseResumes) {
  const fs::path speaker = miniSpeaker();
  const fs::path whole = clitest::scratchDir("run_mini_whole", false), cut = clitest::scratchDir("run_mini_cut", false);
  const fs::path cfg = clitest::scratchDir("run_mini_cfg", true) / "stop.json";
  std::ofstream(cfg) << R"({"inverse": {"stop_after": 7, "checkpoint_every": 5}})";
  const std::string base = "run --speaker " + speaker.string() + " --template " + templateDir();
  auto r = clitest::run(base + " --out " + cut.string() + " --config " + cfg.string());
  ASSERT_EQ(r.code, 3) << r.out;
  EXPECT_TRUE(fs::exists(cut / "stages/register/stage.json"));
  EXPECT_TRUE(fs::exists(cut / "stages/motion/stage.json"));
  EXPECT_FALSE(fs::exists(cut / "stages/inverse"));  // no half-written stage
  EXPECT_TRUE(fs::exists(cut / "stages/inverse.checkpoint/state.bin"));
  EXPECT_FALSE(fs::exists(cut / "results.json"));
  r = clitest::run(base + " --out " + cut.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("resuming"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(cut / "stages/inverse.checkpoint"));
  r = clitest::run(base + " --out " + whole.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(readText(cut / "activations.csv"), readText(whole / "activations.csv"));
  // orosim compare: the two runs side by side; identical activations correlate with r = 1.
  r = clitest::run("compare " + cut.string() + " " + whole.string() + " --out " + (cut.parent_path() / "run_mini_compare.html").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json cmp = readJson(cut.parent_path() / "run_mini_compare.json");
  int varying = 0;
  for (const auto& c : cmp.at("correlation"))
    if (!c.at("r").is_null()) {
      EXPECT_NEAR(c.at("r").get<double>(), 1.0, 1e-9) << c.at("exciter");
      ++varying;
    }
  EXPECT_GE(varying, 10);
  EXPECT_TRUE(fs::exists(cut.parent_path() / "run_mini_compare.html"));
  r = clitest::run("compare " + cut.string() + " " + (cut.parent_path() / "no_such_run").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("no results.json"), std::string::npos) << r.out;
}

// Bad datasets stop before any heavy work: one clear message, exit status 2, nothing run.
TEST(RunPipeline, BadDatasetsStopWithStatus2) {
  const fs::path speaker = miniSpeaker();
  const fs::path tmp = clitest::scratchDir("run_bad", true);
  auto broken = [&](const std::string& name, const std::function<void(json&)>& edit) {
    const fs::path d = tmp / name;
    fs::copy(speaker, d, fs::copy_options::recursive);
    json m = readJson(d / "manifest.json");
    edit(m);
    std::ofstream(d / "manifest.json") << m.dump(2);
    return d;
  };
  struct Case {
    fs::path dir;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {broken("missing_surface", [](json& m) { m["surfaces"].erase("palate"); }), "palate"},
      {broken("tf_count", [](json& m) { m["motion"]["fields"].erase(m["motion"]["fields"].size() - 1); }), "field"},
      {broken("units", [](json& m) { m["unit"] = "m"; }), "unit"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.dir.filename().string());
    const fs::path out = tmp / ("out_" + c.dir.filename().string());
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = clitest::run("run --speaker " + c.dir.string() + " --template " + templateDir() + " --out " + out.string());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("manifest.json"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out / "stages")) << "work was started";
    std::printf("  %s: exit %d in %.1f s: %s", c.dir.filename().string().c_str(), r.code, s, r.out.c_str());
  }
  // A tongue surface in metres where mm are expected (1000x too small): named with its size.
  const fs::path small = tmp / "metres";
  fs::copy(speaker, small, fs::copy_options::recursive);
  core::TriMesh tongue = core::readSurface((small / "surfaces/tongue.ply").string());
  for (auto& v : tongue.vertices) v *= 1e-3;
  core::writeSurface((small / "surfaces/tongue.ply").string(), tongue);
  const auto r = clitest::run("run --speaker " + small.string() + " --template " + templateDir() + " --out " + (tmp / "out_metres").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("tongue.ply"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("millimetres"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(tmp / "out_metres" / "stages"));
}

// The config: --print-config gives the defaults (and a file merged onto them); an unknown
// key, a value of the wrong type or an unknown option value is an error naming the file and
// the key, before any work.
TEST(RunPipeline, ConfigIsCheckedBeforeWork) {
  const fs::path tmp = clitest::scratchDir("run_cfg", true);
  auto r = clitest::run("run --print-config");
  ASSERT_EQ(r.code, 0) << r.out;
  const json defaults = json::parse(r.out);
  for (const char* k : {"register", "motion", "inverse", "acoustics", "report"}) EXPECT_TRUE(defaults.contains(k)) << k;
  EXPECT_EQ(defaults["inverse"]["step_s"], 0.01);
  std::ofstream(tmp / "ok.json") << R"({"inverse": {"step_s": 0.005, "qp": "boxqp"}})";
  r = clitest::run("run --print-config --config " + (tmp / "ok.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json merged = json::parse(r.out);
  EXPECT_EQ(merged["inverse"]["step_s"], 0.005);
  EXPECT_EQ(merged["inverse"]["qp"], "boxqp");
  EXPECT_EQ(merged["motion"], defaults["motion"]);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {R"({"inverse": {"stepp": 1}})", "unknown config key 'inverse.stepp'"},
      {R"({"inverse": {"step_s": "fast"}})", "'inverse.step_s': expected a value like 0.01"},
      {R"({"inverse": {"gravity": "sideways"}})", "'inverse.gravity': 'sideways' (expected one of upright, supine, off)"},
      {R"({"inverse": {"interpolation": "spline"}})", "'inverse.interpolation': 'spline' (expected one of cubic, linear)"},
      {R"({"acoustics": {"subglottal_pressure_pa": -5}})", "'acoustics.subglottal_pressure_pa'"},
      {R"({"inverse": )", "not valid JSON"},
  };
  int k = 0;
  for (const auto& [text, expect] : bad) {
    const fs::path f = tmp / ("bad" + std::to_string(k++) + ".json");
    std::ofstream(f) << text;
    const fs::path out = tmp / ("out" + std::to_string(k));
    r = clitest::run("run --config " + f.string() + " --speaker " + miniSpeaker().string() + " --template " + templateDir() +
                     " --out " + out.string());
    EXPECT_EQ(r.code, 2) << text << "\n" << r.out;
    EXPECT_NE(r.out.find(expect), std::string::npos) << text << "\n" << r.out;
    EXPECT_NE(r.out.find(f.string()), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out)) << "work was started";
  }
}
