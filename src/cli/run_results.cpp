#include "src/cli/run_results.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <regex>
#include <sstream>

#include "acoustics/area_file.h"
#include "acoustics/time_domain.h"
#include "acoustics/tube.h"
#include "src/cli/versions.h"
#include "src/core/atomic_file.h"
#include "src/core/csv.h"
#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/io_vtk.h"
#include "src/core/json_text.h"
#include "src/core/mesh_section.h"
#include "src/core/text_input.h"
#include "src/run/report.h"

namespace orosim::cli {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

nlohmann::json readJson(const fs::path& p) {
  if (!fs::is_regular_file(p)) throw IoError(p.string() + ": missing (an earlier stage did not finish?)");
  return core::parseJsonText(core::readFileBytes(p.string()), p.string());
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw IoError(p.string() + ": missing");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Row of `t` whose time (column 0) is nearest `time`.
std::size_t nearestRow(const core::CsvTable& t, double time) {
  std::size_t best = 0;
  for (std::size_t r = 1; r < t.numRows(); ++r)
    if (std::abs(t.rows[r][0] - time) < std::abs(t.rows[best][0] - time)) best = r;
  return best;
}

// Columns 1.. of a time-varying table (column 0 time_s) interpolated linearly at `time`.
std::vector<double> rowAt(const core::CsvTable& t, double time) {
  const std::size_t n = t.numColumns();
  std::vector<double> out(n - 1);
  if (t.numRows() == 1 || time <= t.rows.front()[0]) return {t.rows.front().begin() + 1, t.rows.front().end()};
  if (time >= t.rows.back()[0]) return {t.rows.back().begin() + 1, t.rows.back().end()};
  std::size_t k = 1;
  while (t.rows[k][0] < time) ++k;
  const double w = (time - t.rows[k - 1][0]) / (t.rows[k][0] - t.rows[k - 1][0]);
  for (std::size_t c = 1; c < n; ++c) out[c - 1] = (1 - w) * t.rows[k - 1][c] + w * t.rows[k][c];
  return out;
}

// The 20 areas (mm^2, lips first) of an area-function CSV at `time`.
std::vector<double> areasAt(const core::CsvTable& t, double time, const std::string& what) {
  if (t.columns.empty() || t.columns[0] != "time_s") throw IoError(what + ": expected a time-varying area function (time_s first)");
  std::vector<double> a;
  const std::vector<double> row = rowAt(t, time);
  for (std::size_t c = 1; c < t.numColumns(); ++c)
    if (t.columns[c].rfind("area_", 0) == 0) a.push_back(row[c - 1]);
  if (t.metadata("order") == "glottis-first") std::reverse(a.begin(), a.end());
  return a;
}

json stats(const std::vector<double>& v) {
  if (v.empty()) return json{{"n", 0}, {"mean_mm", nullptr}, {"std_mm", nullptr}, {"max_mm", nullptr}};
  double s = 0, s2 = 0, mx = 0;
  for (double x : v) s += x, mx = std::max(mx, x);
  const double mean = s / v.size();
  for (double x : v) s2 += (x - mean) * (x - mean);
  const double sd = v.size() > 1 ? std::sqrt(s2 / (v.size() - 1)) : 0.0;
  return json{{"n", v.size()}, {"mean_mm", mean}, {"std_mm", sd}, {"max_mm", mx}};
}

// Polylines (mm, in the x-z plane) of a surface cut by the plane y = y0.
json sagittal(const core::TriMesh& s, double y0) {
  const auto seg = core::planeSectionSegments(s, core::Vec3(0, y0, 0), core::Vec3(0, 1, 0), core::Vec3(1, 0, 0), core::Vec3(0, 0, 1));
  json lines = json::array();
  for (const auto& line : core::joinSegments(seg, 1e-9)) {
    json l = json::array();
    for (const auto& p : line) l.push_back({p[0], p[1]});
    lines.push_back(l);
  }
  return lines;
}

struct PvdFrame {
  double time;
  std::string file;
};
std::vector<PvdFrame> readPvdFrames(const fs::path& p) {
  const std::string text = readText(p);
  std::vector<PvdFrame> out;
  const std::regex re(R"re(timestep="([^"]+)"[^>]*file="([^"]+)")re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
    out.push_back({std::stod((*it)[1].str()), (*it)[2].str()});
  return out;
}

}  // namespace

void writeFormantsPerFrame(const std::string& dir, const std::string& simulatedCsv, const std::string& measuredCsv,
                           const std::vector<double>& times, double areaFloorMm2) {
  const acoustics::TubeOptions to = acoustics::SpeechOptions::standard().tubeOptions();
  const acoustics::AreaInput sim = acoustics::readAreaFile(simulatedCsv, areaFloorMm2);
  std::unique_ptr<acoustics::AreaInput> meas;
  if (!measuredCsv.empty()) meas = std::make_unique<acoustics::AreaInput>(acoustics::readAreaFile(measuredCsv, areaFloorMm2));
  core::CsvTable t;
  t.comments = {"unit: Hz; formants (transfer-function peaks, losses, yielding walls, radiation) at each TF",
                "simulated: the model's skinned airway; measured: the dataset's segmented airway (0 = not found or no data)"};
  t.columns = {"tf", "time_s", "F1_sim_hz", "F2_sim_hz", "F3_sim_hz", "F1_meas_hz", "F2_meas_hz", "F3_meas_hz"};
  auto three = [&](const acoustics::AreaFunction& a, std::vector<double>& row) {
    const std::vector<acoustics::Formant> f = acoustics::formants(a, to);
    for (int i = 0; i < 3; ++i) row.push_back(i < static_cast<int>(f.size()) ? f[i].frequency : 0.0);
  };
  for (std::size_t k = 0; k < times.size(); ++k) {
    std::vector<double> row{double(k + 1), times[k]};
    three(acoustics::frameAt(sim, times[k]), row);
    if (meas) three(acoustics::frameAt(*meas, times[k]), row);
    else row.insert(row.end(), 3, 0.0);
    t.rows.push_back(row);
  }
  core::writeCsv((fs::path(dir) / "formants_per_tf.csv").string(), t);
}

nlohmann::ordered_json buildRunResults(const RunResultsInput& in) {
  const core::SpeakerDataset& d = *in.dataset;
  const fs::path S(in.stagesDir);
  json r;
  r["format"] = "orosim-results";
  r["version"] = 1;
  r["orosim_version"] = OROSIM_VERSION;
  r["versions"] = buildVersions();
  // Key frames sorted by TF.
  std::vector<std::pair<int, std::string>> keys;
  for (const auto& [ph, tf] : d.keyFrames) keys.emplace_back(tf, ph);
  std::sort(keys.begin(), keys.end());
  json kf = json::array();
  for (const auto& [tf, ph] : keys) kf.push_back({{"label", ph}, {"frame", tf}, {"time_s", d.times[tf - 1]}});
  r["speaker"] = {{"name", d.name}, {"dataset", d.dir}, {"utterance", d.utterance}, {"frames", d.numFrames()},
                  {"times_s", d.times}, {"key_frames", kf}};
  r["config"] = in.config;
  r["inputs"] = in.inputs;
  r["stages"] = in.stages;

  // Registration (the first seed's Table 2 and Figure 3).
  const nlohmann::json reg = readJson(S / "register" / "registration.json");
  json comps = json::array();
  for (const auto& c : reg.at("components"))
    comps.push_back({{"name", c.at("name")}, {"method", c.at("method")}, {"partial", c.at("partial")},
                     {"before_mean_mm", c.at("before").at("mean_mm")}, {"before_std_mm", c.at("before").at("std_mm")},
                     {"after_mean_mm", c.at("registered").at("mean_mm")}, {"after_std_mm", c.at("registered").at("std_mm")},
                     {"after_max_mm", c.at("registered").at("max_mm")}});
  json quality = json::array();
  for (const auto& [name, hs] : reg.at("element_quality").items()) {
    auto h = [](const nlohmann::json& x) {
      json edges = json::array();
      const double bin = x.at("bin").get<double>();
      for (std::size_t k = 0; k <= x.at("counts").size(); ++k) edges.push_back(k * bin);
      return json{{"mean", x.at("mean_shape")}, {"min", x.at("min_shape")}, {"inverted", x.at("inverted")},
                  {"under_floor", x.at("under_floor")}, {"elements", x.at("elements")}, {"edges", edges}, {"counts", x.at("counts")}};
    };
    quality.push_back({{"component", name}, {"measure", "element shape (tet mean ratio, hex Knupp shape; 1 = ideal)"},
                       {"template", h(hs.front())}, {"registered", h(hs.back())}});
  }
  r["registration"] = {{"components", comps}, {"quality", quality}, {"seconds", reg.at("seconds").at("total")}};

  // Tracking (the first seed's Tables 3 and 4, and the error over time).
  const nlohmann::json inv = readJson(S / "inverse" / "summary.json");
  const core::CsvTable te = core::readCsv((S / "inverse" / "tracking_error.csv").string());
  std::vector<double> tongueAll, jawAll, ot, otT, otJ;
  for (const auto& row : te.rows) {
    double st = 0, sj = 0;
    int nt = 0, nj = 0;
    for (std::size_t c = 1; c < te.numColumns(); ++c) {
      if (te.columns[c] == "rms") continue;
      const bool jaw = te.columns[c].rfind("marker:", 0) == 0;
      (jaw ? jawAll : tongueAll).push_back(row[c]);
      (jaw ? sj : st) += row[c] * row[c];
      ++(jaw ? nj : nt);
    }
    ot.push_back(row[0]);
    otT.push_back(nt ? std::sqrt(st / nt) : 0.0);
    otJ.push_back(nj ? std::sqrt(sj / nj) : 0.0);
  }
  const json ts = stats(tongueAll), js = stats(jawAll);
  json tkf = json::array();
  for (const auto& k : inv.at("key_frames")) {
    std::string label;
    for (const auto& [tf, ph] : keys)
      if (tf == k.at("frame").get<int>()) label = ph;
    tkf.push_back({{"label", label}, {"frame", k.at("frame")}, {"time_s", k.at("time_s")}, {"tongue", k.at("tongue")}, {"jaw", k.at("jaw")}});
  }
  r["tracking"] = {{"tongue_mean_mm", ts["mean_mm"]}, {"tongue_std_mm", ts["std_mm"]}, {"jaw_mean_mm", js["mean_mm"]},
                   {"jaw_std_mm", js["std_mm"]}, {"max_mm", inv.at("tracking_error_max_mm")}, {"targets", te.numColumns() - 2},
                   {"key_frames", tkf},
                   {"over_time", {{"time_s", ot}, {"tongue_rms_mm", otT}, {"jaw_rms_mm", jawAll.empty() ? json(nullptr) : json(otJ)}}}};

  // Activations (the first seed's Figure 5) and the active muscles per phoneme.
  const core::CsvTable ta = core::readCsv((S / "inverse" / "activations.csv").string());
  const std::vector<std::string> exciters(ta.columns.begin() + 1, ta.columns.end());
  json times = json::array(), values = json::array();
  for (const auto& row : ta.rows) {
    times.push_back(row[0]);
    values.push_back(std::vector<double>(row.begin() + 1, row.end()));
  }
  const double threshold = in.config.at("report").at("active_threshold").get<double>();
  json perPh = json::array();
  for (const auto& [tf, ph] : keys) {
    const std::vector<double>& row = ta.rows[nearestRow(ta, d.times[tf - 1])];
    const std::vector<double> a(row.begin() + 1, row.end());
    json active = json::array();
    for (std::size_t e = 0; e < a.size(); ++e)
      if (a[e] >= threshold) active.push_back(exciters[e]);
    perPh.push_back({{"label", ph}, {"frame", tf}, {"time_s", d.times[tf - 1]}, {"active", active}, {"values", a}});
  }
  r["activations"] = {{"exciters", exciters}, {"time_s", times}, {"values", values}, {"active_threshold", threshold}, {"per_phoneme", perPh}};

  // Area function and formants at the vowel TFs (the second seed's Figure 4 and Table).
  std::vector<std::string> vowels;
  for (const auto& v : in.config.at("report").at("vowels")) vowels.push_back(v.get<std::string>());
  std::vector<std::pair<int, std::string>> vowelKeys;
  for (const auto& k : keys)
    if (std::find(vowels.begin(), vowels.end(), k.second) != vowels.end()) vowelKeys.push_back(k);
  if (vowelKeys.empty()) vowelKeys = keys;  // no vowel named: every key frame
  const bool simArea = fs::exists(S / "inverse" / "area_function.csv");
  const core::CsvTable simA = simArea ? core::readCsv((S / "inverse" / "area_function.csv").string()) : core::CsvTable{};
  const bool measured = !d.airwayAreaFunction.empty();
  const core::CsvTable measA = measured ? core::readCsv(d.airwayAreaFunction) : core::CsvTable{};
  json av = json::array();
  for (const auto& [tf, ph] : vowelKeys) {
    const double t = d.times[tf - 1];
    av.push_back({{"label", ph}, {"frame", tf}, {"time_s", t},
                  {"simulated_mm2", simArea ? json(areasAt(simA, t, "inverse/area_function.csv")) : json(nullptr)},
                  {"measured_mm2", measured ? json(areasAt(measA, t, d.airwayAreaFunction)) : json(nullptr)}});
  }
  r["area_function"] = {{"planes", 20}, {"order", "lips-first"}, {"vowels", av}};
  const int nCompared = in.config.at("acoustics").at("formants_compared").get<int>();
  if (fs::exists(S / "acoustics" / "formants_per_tf.csv")) {
    const core::CsvTable tf = core::readCsv((S / "acoustics" / "formants_per_tf.csv").string());
    json pt = json::array(), ps = json::array(), pm = json::array();
    for (const auto& row : tf.rows) {
      pt.push_back(row[1]);
      ps.push_back({row[2], row[3], row[4]});
      pm.push_back({row[5], row[6], row[7]});
    }
    json fv = json::array();
    double errSum = 0;
    int errN = 0;
    for (const auto& [k, ph] : vowelKeys) {
      const auto& row = tf.rows.at(k - 1);
      json e = json::array();
      for (int i = 0; i < 3; ++i) {
        if (!measured || row[5 + i] <= 0 || row[2 + i] <= 0) {
          e.push_back(nullptr);
          continue;
        }
        const double pc = 100.0 * (row[2 + i] - row[5 + i]) / row[5 + i];
        e.push_back(pc);
        if (i < nCompared) errSum += std::abs(pc), ++errN;
      }
      fv.push_back({{"label", ph}, {"frame", k}, {"time_s", row[1]}, {"simulated_hz", {row[2], row[3], row[4]}},
                    {"measured_hz", measured ? json{row[5], row[6], row[7]} : json(nullptr)}, {"error_percent", measured ? e : json(nullptr)}});
    }
    r["formants"] = {{"per_frame", {{"time_s", pt}, {"simulated_hz", ps}, {"measured_hz", measured ? pm : json(nullptr)}}},
                     {"vowels", fv}, {"compared", nCompared},
                     {"mean_abs_error_percent", errN ? json(errSum / errN) : json(nullptr)}};
  }

  // Midsagittal view: the model tongue at each key TF over the TF1 surfaces.
  double y0 = 0;
  {
    const core::TriMesh tongue1 = core::readSurface(d.surfaces.at("tongue"));
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (const auto& v : tongue1.vertices) lo = std::min(lo, v[1]), hi = std::max(hi, v[1]);
    y0 = 0.5 * (lo + hi);
  }
  json tf1 = json::object();
  for (const auto& [name, path] : d.surfaces)
    if (name != "airway") tf1[name] = sagittal(core::readSurface(path), y0);
  const std::vector<PvdFrame> frames = readPvdFrames(S / "inverse" / "tongue.pvd");
  json mk = json::array();
  for (const auto& [tf, ph] : keys) {
    const double t = d.times[tf - 1];
    const PvdFrame* best = nullptr;
    for (const PvdFrame& f : frames)
      if (!best || std::abs(f.time - t) < std::abs(best->time - t)) best = &f;
    if (!best) continue;
    const core::VolumeMesh m = core::readVtu((S / "inverse" / best->file).string());
    mk.push_back({{"label", ph}, {"frame", tf}, {"time_s", best->time}, {"tongue", sagittal(m.boundarySurface(), y0)}});
  }
  r["midsagittal"] = {{"plane_y_mm", y0}, {"axes", {"x_mm", "z_mm"}}, {"key_frames", mk}, {"tf1_surfaces", tf1}};

  // Audio.
  const fs::path wav = S / "acoustics" / "speech.wav";
  if (fs::exists(wav)) {
    const std::string bytes = readText(wav);
    double seconds = 0, rate = 0;
    if (bytes.size() >= 44) {
      auto u32 = [&](std::size_t o) {
        return std::uint32_t(std::uint8_t(bytes[o])) | std::uint32_t(std::uint8_t(bytes[o + 1])) << 8 |
               std::uint32_t(std::uint8_t(bytes[o + 2])) << 16 | std::uint32_t(std::uint8_t(bytes[o + 3])) << 24;
      };
      rate = u32(24);
      const double byteRate = u32(28);
      if (byteRate > 0) seconds = (bytes.size() - 44) / byteRate;
    }
    r["audio"] = {{"file", "speech.wav"}, {"seconds", seconds}, {"sample_rate_hz", rate}};
  } else {
    r["audio"] = nullptr;
  }
  return r;
}

void writeRunOutputs(const std::string& outDir, const nlohmann::ordered_json& results, const RunResultsInput& in) {
  const fs::path out(outDir), S(in.stagesDir);
  core::writeFileAtomic((out / "results.json").string(), results.dump(1) + "\n");
  // CSV twins of the report's tables and series.
  auto copy = [&](const fs::path& from, const std::string& to) {
    if (fs::exists(from)) core::writeFileAtomic((out / to).string(), readText(from));
  };
  copy(S / "inverse" / "activations.csv", "activations.csv");
  copy(S / "inverse" / "tracking_error.csv", "tracking_error.csv");
  copy(S / "inverse" / "key_frames.csv", "tracking_key_frames.csv");
  copy(S / "inverse" / "area_function.csv", "area_function.csv");
  copy(S / "acoustics" / "formants_per_tf.csv", "formants_per_tf.csv");
  copy(S / "acoustics" / "speech.wav", "speech.wav");
  core::CsvTable reg;
  reg.comments = {"unit: mm; symmetric surface distance, TF1 segmentation vs model (the first seed's Table 2)",
                  "components in the order of results.json registration.components"};
  reg.columns = {"component", "before_mean_mm", "before_std_mm", "after_mean_mm", "after_std_mm", "after_max_mm"};
  int ci = 0;
  for (const auto& c : results.at("registration").at("components"))
    reg.rows.push_back({double(ci++), c.at("before_mean_mm").get<double>(), c.at("before_std_mm").get<double>(),
                        c.at("after_mean_mm").get<double>(), c.at("after_std_mm").get<double>(), c.at("after_max_mm").get<double>()});
  core::writeCsv((out / "registration_error.csv").string(), reg);
  // The ParaView series of the inverse, referenced in place.
  if (fs::exists(S / "inverse" / "tongue.pvd")) {
    std::vector<core::PvdEntry> e;
    for (const PvdFrame& f : readPvdFrames(S / "inverse" / "tongue.pvd"))
      e.push_back({f.time, (fs::path("stages") / "inverse" / f.file).generic_string(), 0});
    core::writePvd((out / "tongue.pvd").string(), e);
  }
  run::ReportAssets assets;
  if (fs::exists(S / "acoustics" / "speech.wav")) assets.wav = readText(S / "acoustics" / "speech.wav");
  run::writeReport(outDir, results, assets);
}

}  // namespace orosim::cli
