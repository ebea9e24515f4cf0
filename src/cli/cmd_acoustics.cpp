// orosim acoustics: from an area function (static or over time) to formants, the transfer
// function, plots and synthesised speech. Formats: docs/acoustics.md.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "acoustics/area_file.h"
#include "acoustics/lpc.h"
#include "acoustics/time_domain.h"
#include "acoustics/tube.h"
#include "src/cli/commands.h"
#include "src/cli/jobs.h"
#include "src/core/atomic_file.h"
#include "src/core/csv.h"
#include "src/core/error.h"
#include "src/core/log.h"
#include "src/core/svg_plot.h"
#include "src/core/wav.h"

namespace orosim::cli {

namespace {

namespace ac = acoustics;
using ac::AreaInput;
using ac::frameAt;
using ac::readAreaFile;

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
  auto o = std::make_shared<AcousticsJob>();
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
  return {sub, [o]() { return runAcoustics(*o); }};
}

int runAcoustics(const AcousticsJob& job) {
  const AcousticsJob* o = &job;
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
  const ac::SpeechOptions so = ac::SpeechOptions::standard();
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
}

}  // namespace orosim::cli
