// orosim acoustics: from an area function (static or over time) to formants, the transfer
// function, plots and synthesised speech. Formats: docs/acoustics.md.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "acoustics/lpc.h"
#include "acoustics/time_domain.h"
#include "acoustics/tube.h"
#include "src/cli/commands.h"
#include "src/core/atomic_file.h"
#include "src/core/csv.h"
#include "src/core/error.h"
#include "src/core/log.h"
#include "src/core/svg_plot.h"
#include "src/core/wav.h"

namespace orosim::cli {

namespace {

namespace ac = acoustics;

// An area-function file read into glottis-first SI frames.
struct AreaInput {
  std::vector<double> times;            // one per frame (static: {0})
  std::vector<ac::AreaFunction> frames;  // glottis first, m^2 and m
  bool timeVarying = false;
};

// Line numbers of the header and data rows (the CSV reader skips blank and '#' lines).
std::vector<long> rowLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<long> lines;
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#') continue;
    lines.push_back(n);
  }
  return lines;
}

double positiveValue(const std::string& path, long line, const std::string& column, double v) {
  if (!(v > 0) || !std::isfinite(v))
    throw InputError(path, line, "column '" + column + "': " + std::to_string(v) + " (expected a positive value)");
  return v;
}

// An area (mm^2): finite and >= 0; 0 is a closed section (the airway's planes report exactly
// 0 there), raised to `floor` like every area below it, so the tube stays defined.
double areaValue(const std::string& path, long line, const std::string& column, double v, double floor, int& floored) {
  if (!(v >= 0) || !std::isfinite(v))
    throw InputError(path, line, "column '" + column + "': " + std::to_string(v) + " (expected an area >= 0; 0 is a closed section)");
  if (v < floor) {
    ++floored;
    return floor;
  }
  return v;
}

AreaInput readAreaFile(const std::string& path, double floorMm2 = 1.0) {
  int floored = 0;
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file");
  const core::CsvTable t = core::readCsv(path);
  const std::vector<long> lines = rowLines(path);
  const long header = lines.empty() ? 0 : lines.front();
  auto rowLine = [&](std::size_t r) { return r + 1 < lines.size() ? lines[r + 1] : 0L; };
  const std::string order = t.metadata("order");
  if (order != "lips-first" && order != "glottis-first")
    throw InputError(path, 0, "expected a comment '# order: lips-first' or '# order: glottis-first' (got '" + order + "')");
  const bool lipsFirst = order == "lips-first";
  if (t.numRows() == 0) throw InputError(path, header, "no data rows");
  double fixedLength = 0;  // mm, from the header
  const std::string fl = t.metadata("section_length_mm");
  if (!fl.empty()) {
    try {
      std::size_t used;
      fixedLength = std::stod(fl, &used);
      if (used != fl.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InputError(path, 0, "'# section_length_mm: " + fl + "': expected a number");
    }
    positiveValue(path, 0, "section_length_mm", fixedLength);
  }
  AreaInput in;
  in.timeVarying = t.findColumn("time_s") >= 0;
  if (in.timeVarying) {
    // time_s, area_1_mm2 .. area_N_mm2 (section 1 first in the stated order), optional section_length_mm.
    int lengthCol = -1;
    std::vector<int> areaCols;
    for (std::size_t c = 0; c < t.numColumns(); ++c) {
      const std::string& name = t.columns[c];
      if (name == "time_s") continue;
      if (name == "section_length_mm") {
        lengthCol = static_cast<int>(c);
        continue;
      }
      if (name != "area_" + std::to_string(areaCols.size() + 1) + "_mm2")
        throw InputError(path, header, "column '" + name + "': expected time_s, area_" + std::to_string(areaCols.size() + 1) +
                                           "_mm2 (areas numbered from 1 in order) or section_length_mm");
      areaCols.push_back(static_cast<int>(c));
    }
    if (areaCols.empty()) throw InputError(path, header, "no area columns (expected area_1_mm2, area_2_mm2, ...)");
    if (lengthCol < 0 && fixedLength <= 0)
      throw InputError(path, header, "no section length: expected a column section_length_mm or a comment '# section_length_mm: L'");
    const int tc = t.column("time_s");
    for (std::size_t r = 0; r < t.numRows(); ++r) {
      const long line = rowLine(r);
      const double time = t.rows[r][tc];
      if (!std::isfinite(time) || time < 0 || (r > 0 && !(time > in.times.back())))
        throw InputError(path, line, "time_s " + std::to_string(time) + " (expected times >= 0 increasing from row to row)");
      const double len = lengthCol >= 0 ? positiveValue(path, line, "section_length_mm", t.rows[r][lengthCol]) : fixedLength;
      ac::AreaFunction a;
      for (int c : areaCols) {
        a.area.push_back(areaValue(path, line, t.columns[c], t.rows[r][c], floorMm2, floored) * 1e-6);
        a.length.push_back(len * 1e-3);
      }
      if (lipsFirst) std::reverse(a.area.begin(), a.area.end());
      in.times.push_back(time);
      in.frames.push_back(a);
    }
  } else {
    // One row per section: [section], [position_mm], area_mm2, [length_mm].
    for (const std::string& name : t.columns)
      if (name != "section" && name != "position_mm" && name != "area_mm2" && name != "length_mm")
        throw InputError(path, header, "column '" + name + "': expected section, position_mm, area_mm2, length_mm (a time-varying "
                                                          "file has time_s first)");
    const int ac_ = t.column("area_mm2", path);
    const int lc = t.findColumn("length_mm");
    if (lc < 0 && fixedLength <= 0)
      throw InputError(path, header, "no section length: expected a column length_mm or a comment '# section_length_mm: L'");
    ac::AreaFunction a;
    for (std::size_t r = 0; r < t.numRows(); ++r) {
      const long line = rowLine(r);
      a.area.push_back(areaValue(path, line, "area_mm2", t.rows[r][ac_], floorMm2, floored) * 1e-6);
      a.length.push_back((lc >= 0 ? positiveValue(path, line, "length_mm", t.rows[r][lc]) : fixedLength) * 1e-3);
    }
    if (lipsFirst) {
      std::reverse(a.area.begin(), a.area.end());
      std::reverse(a.length.begin(), a.length.end());
    }
    in.times = {0.0};
    in.frames = {a};
  }
  if (floored > 0)
    core::logInfo() << path << ": " << floored << " section area(s) below " << floorMm2 << " mm^2 (closed or nearly) raised to it";
  return in;
}

ac::AreaFunction frameAt(const AreaInput& in, double t) {
  if (in.frames.size() == 1) return in.frames.front();
  return ac::TractShape(in.times, in.frames).at(t);
}

// The acoustics plots: one panel, the legend inside, x over a given range.
std::string svgPlot(const std::string& title, const std::string& xlabel, const std::string& ylabel,
                    std::vector<core::svg::Series> series, double xlo, double xhi) {
  core::svg::Figure f;
  f.title = title;
  f.plotWidth = 620;
  f.plotHeight = 340;
  f.marginLeft = 80;
  f.marginTop = 10;
  f.marginBottom = 60;
  f.xmlDeclaration = true;
  core::svg::Panel p;
  p.x.label = xlabel;
  p.x.lo = xlo;
  p.x.hi = xhi;
  p.x.tickCount = 8;
  p.y.label = ylabel;
  for (core::svg::Series& s : series) s.width = 1.8;
  p.series = std::move(series);
  f.panels.push_back(std::move(p));
  return core::svg::render(f);
}

}  // namespace

Command addAcousticsCommand(CLI::App& app) {
  struct Opts {
    std::string area, run, out, truth;
    double duration = 0, tension = ac::GlottisParams{}.tension, ps = 800, f0 = 0, areaFloor = 1.0;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("acoustics", "Formants, transfer function, plots and synthesised speech (two-mass glottis, "
                                                  "time-domain tract) of an area function, static or over time");
  auto* areaOpt = sub->add_option("--area", o->area, "Area-function CSV (static or time-varying, docs/acoustics.md)");
  auto* runOpt = sub->add_option("--run", o->run, "Run directory holding area_function.csv (and optionally area_function_truth.csv)");
  areaOpt->excludes(runOpt);
  sub->add_option("--out", o->out, "Output directory")->required();
  sub->add_option("--truth", o->truth, "Ground-truth area function for the area plot (same format)");
  sub->add_option("--duration", o->duration, "Synthesised duration, s (default: 0.5 s, or the last frame time)")->check(CLI::PositiveNumber);
  auto* tensionOpt = sub->add_option("--tension", o->tension, "Two-mass glottis tension Q")->check(CLI::PositiveNumber);
  sub->add_option("--subglottal-pressure", o->ps, "Subglottal pressure, Pa")->check(CLI::PositiveNumber);
  auto* f0Opt = sub->add_option("--f0", o->f0, "Use a Rosenberg glottal flow at this f0 (Hz) instead of the two-mass glottis")
                    ->check(CLI::PositiveNumber);
  f0Opt->excludes(tensionOpt);
  sub->add_option("--area-floor", o->areaFloor, "Smallest section area, mm^2: closed (0) or smaller sections are raised to it")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  return {sub, [o]() {
            if (o->area.empty() == o->run.empty()) throw InputError("acoustics: give exactly one of --area FILE or --run DIR");
            const std::string areaPath = o->area.empty() ? (std::filesystem::path(o->run) / "area_function.csv").string() : o->area;
            std::string truthPath = o->truth;
            if (truthPath.empty() && !o->run.empty() && std::filesystem::exists(std::filesystem::path(o->run) / "area_function_truth.csv"))
              truthPath = (std::filesystem::path(o->run) / "area_function_truth.csv").string();
            const AreaInput in = readAreaFile(areaPath, o->areaFloor);
            std::unique_ptr<AreaInput> truth;
            if (!truthPath.empty()) {
              truth = std::make_unique<AreaInput>(readAreaFile(truthPath, o->areaFloor));
              if (truth->frames.front().area.size() != in.frames.front().area.size())
                throw InputError(truthPath, 0, std::to_string(truth->frames.front().area.size()) + " sections (expected " +
                                                   std::to_string(in.frames.front().area.size()) + " as in " + areaPath + ")");
            }
            const double duration = o->duration > 0 ? o->duration : (in.timeVarying && in.times.back() > 0 ? in.times.back() : 0.5);
            const ac::TractShape shape = in.timeVarying ? ac::TractShape(in.times, in.frames) : ac::TractShape(in.frames.front());
            // Physics shared by the time and frequency domains (docs/acoustics.md).
            ac::SpeechOptions so;
            so.lossRate = 100;
            so.yieldingWalls = true;
            so.radiation = true;
            const ac::TubeOptions to = so.tubeOptions();
            ac::SpeechResult speech;
            if (o->f0 > 0) {
              const double f0 = o->f0;
              speech = ac::synthesizeFromFlow(shape, [f0](double t) { return ac::rosenbergFlow(t, f0); }, duration, so);
            } else {
              ac::GlottisParams g;
              g.tension = o->tension;
              g.subglottalPressure = o->ps;
              speech = ac::synthesizeVoiced(shape, g, duration, so);
            }
            double meanLength = 0;
            for (const auto& f : in.frames) meanLength += f.totalLength() / in.frames.size();
            ac::BurgOptions bo;
            bo.ceiling = ac::formantCeiling(meanLength, so.soundSpeed);
            const std::vector<ac::FormantFrame> lpc = ac::formantsBurg(speech.pressure, speech.sampleRate, bo);

            // formants.csv: per LPC frame, the transfer-function formants of the shape at that time.
            core::CsvTable ft;
            ft.comments = {"unit: Hz (time in s); 0 = formant not found",
                           "F*_tf: peaks of the chain-matrix transfer function of the area function at that time (losses, walls, radiation)",
                           "F*_lpc: Burg LPC of speech.wav (Praat's To Formant (burg) procedure, ceiling " + std::to_string(bo.ceiling) + " Hz)"};
            ft.columns = {"time_s", "F1_tf_hz", "F2_tf_hz", "F3_tf_hz", "F4_tf_hz", "F1_lpc_hz", "F2_lpc_hz", "F3_lpc_hz", "F4_lpc_hz"};
            std::vector<ac::Formant> staticTf;
            if (!in.timeVarying) staticTf = ac::formants(in.frames.front(), to);
            for (const ac::FormantFrame& fr : lpc) {
              const std::vector<ac::Formant> tf = in.timeVarying ? ac::formants(shape.at(fr.time), to) : staticTf;
              std::vector<double> row = {fr.time};
              for (int i = 0; i < 4; ++i) row.push_back(i < static_cast<int>(tf.size()) ? tf[i].frequency : 0.0);
              for (int i = 0; i < 4; ++i) row.push_back(i < static_cast<int>(fr.formants.size()) ? fr.formants[i].frequency : 0.0);
              ft.rows.push_back(row);
            }
            // Transfer function at mid time (the static shape).
            const double tMid = 0.5 * duration;
            const ac::AreaFunction mid = frameAt(in, tMid);
            core::CsvTable tt;
            tt.comments = {"U_lips / U_glottis of the area function at t = " + std::to_string(in.timeVarying ? tMid : 0.0) + " s",
                           "unit: Hz, dB, rad"};
            tt.columns = {"f_hz", "magnitude_db", "phase_rad"};
            core::svg::Series tfSeries{"|U_lips / U_glottis|", "#1f5fbf", {}, {}};
            for (double f = 20; f <= 5000; f += 10) {
              const std::complex<double> h = ac::transferFunction(mid, f, to);
              const double db = 20 * std::log10(std::abs(h));
              tt.rows.push_back({f, db, std::arg(h)});
              tfSeries.x.push_back(f);
              tfSeries.y.push_back(db);
            }
            const std::string tfSvg = svgPlot("Transfer function" + std::string(in.timeVarying ? " at t = " + std::to_string(tMid) + " s" : ""),
                                              "frequency (Hz)", "magnitude (dB)", {tfSeries}, 0, 5000);
            // Area plot: planes numbered from the lips (plane 1), as the airway module's planes.
            auto planes = [](const ac::AreaFunction& a, const std::string& label, const std::string& colour) {
              core::svg::Series s{label, colour, {}, {}, core::svg::Style::Line, true};
              const std::size_t n = a.area.size();
              for (std::size_t k = 0; k < n; ++k) {
                s.x.push_back(static_cast<double>(k + 1));
                s.y.push_back(a.area[n - 1 - k] * 1e6);
              }
              return s;
            };
            std::vector<core::svg::Series> areaSeries = {planes(mid, "simulated", "#d62728")};
            if (truth) areaSeries.push_back(planes(frameAt(*truth, tMid), "ground truth", "#222222"));
            const std::string areaSvg = svgPlot("Area function" + std::string(in.timeVarying ? " at t = " + std::to_string(tMid) + " s" : ""),
                                                "plane (1 = lips)", "area (mm^2)", areaSeries, 1,
                                                std::max(2.0, static_cast<double>(mid.area.size())));
            core::Audio audio;
            audio.sampleRate = static_cast<int>(speech.sampleRate);
            double peak = 0;
            for (double v : speech.pressure) peak = std::max(peak, std::abs(v));
            for (double v : speech.pressure) audio.samples.push_back(static_cast<float>(peak > 0 ? 0.9 * v / peak : 0.0));
            // Everything is computed; now write (each file atomically).
            std::filesystem::create_directories(o->out);
            const std::filesystem::path out(o->out);
            core::writeCsv((out / "formants.csv").string(), ft);
            core::writeCsv((out / "transfer_function.csv").string(), tt);
            core::writeFileAtomic((out / "transfer_function.svg").string(), tfSvg);
            core::writeFileAtomic((out / "area_function.svg").string(), areaSvg);
            core::writeWav((out / "speech.wav").string(), audio);
            core::logInfo() << "acoustics: " << in.frames.size() << " frame(s) of " << mid.area.size() << " sections, " << duration
                            << " s of speech (" << speech.cells << " cells, internal rate " << speech.internalRate << " Hz) -> " << o->out;
            return 0;
          }};
}

}  // namespace orosim::cli
