#include "src/run/report.h"

#include <algorithm>
#include <filesystem>

#include "src/core/atomic_file.h"
#include "src/core/error.h"
#include "src/run/html.h"
#include "src/run/report_figures.h"

namespace orosim::run {

namespace {

using html::cell;
using html::escape;
using html::meanStd;
using html::member;
using html::naCell;
using html::number;

std::string str(const Json& j, const std::string& fallback = "n/a") { return j.is_string() ? j.get<std::string>() : fallback; }
std::string idx(const std::string& prefix, std::size_t i, const std::string& rest = "") {
  return prefix + "." + std::to_string(i) + (rest.empty() ? "" : "." + rest);
}

std::string registrationSection(const Json& r) {
  std::string o = "<section id=\"registration\">\n<h2>Registration</h2>\n";
  const Json& comps = member(member(r, "registration"), "components");
  o += "<table id=\"registration-errors\">\n<caption>Registration error per component, mm (symmetric surface distance, mean "
       "&#177; std; partial targets: target to model)</caption>\n<thead><tr><th>component</th><th>method</th>"
       "<th>before</th><th>after</th><th>after, max</th></tr></thead>\n<tbody>\n";
  if (!comps.is_array() || comps.empty()) o += "<tr>" + naCell() + naCell() + naCell() + naCell() + naCell() + "</tr>\n";
  for (std::size_t i = 0; i < comps.size(); ++i) {
    const std::string p = idx("registration.components", i);
    const Json& c = comps[i];
    o += "<tr>" + cell(str(member(c, "name"))) +
         cell(str(member(c, "method")) + (member(c, "partial") == true ? " (partial)" : "")) +
         meanStd(r, p + ".before_mean_mm", p + ".before_std_mm", 2) + meanStd(r, p + ".after_mean_mm", p + ".after_std_mm", 2) +
         number(r, p + ".after_max_mm", 2) + "</tr>\n";
  }
  o += "</tbody></table>\n";
  const Json& quality = member(member(r, "registration"), "quality");
  o += "<h3>Element quality</h3>\n<table id=\"element-quality\">\n<caption>Element shape before (template) and after "
       "registration</caption>\n<thead><tr><th>component</th><th>measure</th><th>template mean</th><th>template min</th>"
       "<th>template inverted</th><th>registered mean</th><th>registered min</th><th>registered inverted</th></tr></thead>\n"
       "<tbody>\n";
  if (!quality.is_array() || quality.empty()) o += "<tr>" + naCell() + naCell() + naCell() + naCell() + naCell() + naCell() + naCell() + naCell() + "</tr>\n";
  for (std::size_t i = 0; i < quality.size(); ++i) {
    const std::string p = idx("registration.quality", i);
    o += "<tr>" + cell(str(member(quality[i], "component"))) + cell(str(member(quality[i], "measure"))) +
         number(r, p + ".template.mean", 3) + number(r, p + ".template.min", 3) + number(r, p + ".template.inverted", 0) +
         number(r, p + ".registered.mean", 3) + number(r, p + ".registered.min", 3) + number(r, p + ".registered.inverted", 0) +
         "</tr>\n";
  }
  o += "</tbody></table>\n";
  o += html::figure("fig-quality", qualityFigure(r), "Element shape histograms, template and registered (elements per bin)");
  return o + "</section>\n";
}

std::string trackingSection(const Json& r) {
  std::string o = "<section id=\"tracking\">\n<h2>Tracking error</h2>\n";
  o += "<table id=\"tracking-summary\">\n<caption>Over all TFs, mm (mean &#177; std over the targets)</caption>\n"
       "<thead><tr><th>tongue</th><th>jaw markers</th><th>max</th></tr></thead>\n<tbody><tr>" +
       meanStd(r, "tracking.tongue_mean_mm", "tracking.tongue_std_mm", 2) + meanStd(r, "tracking.jaw_mean_mm", "tracking.jaw_std_mm", 2) +
       number(r, "tracking.max_mm", 2) + "</tr></tbody></table>\n";
  o += "<table id=\"tracking-key-frames\">\n<caption>At the key TFs, mm (like the first seed's Tables 3 and 4)</caption>\n"
       "<thead><tr><th>key frame</th><th>TF</th><th>time (s)</th><th>tongue targets</th><th>tongue</th><th>tongue max</th>"
       "<th>jaw markers</th><th>jaw</th><th>jaw max</th></tr></thead>\n<tbody>\n";
  const Json& keys = member(member(r, "tracking"), "key_frames");
  if (!keys.is_array() || keys.empty()) o += "<tr>" + naCell() + naCell() + naCell() + naCell() + naCell() + naCell() + naCell() + naCell() + naCell() + "</tr>\n";
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string p = idx("tracking.key_frames", i);
    o += "<tr>" + cell(str(member(keys[i], "label"))) + number(r, p + ".frame", 0) + number(r, p + ".time_s", 3);
    for (const char* part : {"tongue", "jaw"})
      o += number(r, p + "." + part + ".n", 0) + meanStd(r, p + "." + part + ".mean_mm", p + "." + part + ".std_mm", 2) +
           number(r, p + "." + part + ".max_mm", 2);
    o += "</tr>\n";
  }
  o += "</tbody></table>\n";
  o += html::figure("fig-tracking", trackingFigure(r), "RMS tracking error over time; dashed lines: key frames");
  return o + "</section>\n";
}

std::string activationsSection(const Json& r) {
  std::string o = "<section id=\"activations\">\n<h2>Muscle activations</h2>\n";
  o += html::figure("fig-activations", activationsFigure(r),
                    "Activations over time per muscle group (like the first seed's Figure 5): anterior, middle, posterior "
                    "segments red, blue, green; right-side exciters dashed; dashed vertical lines: key frames");
  const std::vector<std::string> names = exciterNames(r);
  o += "<table id=\"active-muscles\">\n<caption>Active muscles per phoneme (activation &gt;= 0.05)</caption>\n"
       "<thead><tr><th>phoneme</th><th>TF</th><th>time (s)</th><th>active muscles (activation)</th></tr></thead>\n<tbody>\n";
  const Json& ph = member(member(r, "activations"), "per_phoneme");
  if (!ph.is_array() || ph.empty()) o += "<tr>" + naCell() + naCell() + naCell() + naCell() + "</tr>\n";
  for (std::size_t i = 0; i < ph.size(); ++i) {
    const std::string p = idx("activations.per_phoneme", i);
    o += "<tr>" + cell(str(member(ph[i], "label"))) + number(r, p + ".frame", 0) + number(r, p + ".time_s", 3) + "<td>" +
         html::activeMuscles(r, p, names) + "</td></tr>\n";
  }
  return o + "</tbody></table>\n</section>\n";
}

std::string acousticsSection(const Json& r, const ReportAssets& assets) {
  std::string o = "<section id=\"acoustics\">\n<h2>Formants and sound</h2>\n";
  o += "<table id=\"formants\">\n<caption>Formants at the vowel TFs, simulated vs measured (the segmented airway's area "
       "function), Hz; error in % of the measured</caption>\n<thead><tr><th rowspan=\"2\">vowel</th><th rowspan=\"2\">TF</th>";
  for (int k = 1; k <= 3; ++k) o += "<th colspan=\"3\">F" + std::to_string(k) + "</th>";
  o += "</tr><tr>";
  for (int k = 1; k <= 3; ++k) o += "<th>simulated</th><th>measured</th><th>error %</th>";
  o += "</tr></thead>\n<tbody>\n";
  const Json& vowels = member(member(r, "formants"), "vowels");
  for (std::size_t i = 0; i < vowels.size(); ++i) {
    const std::string p = idx("formants.vowels", i);
    o += "<tr>" + cell(str(member(vowels[i], "label"))) + number(r, p + ".frame", 0);
    for (int k = 0; k < 3; ++k) {
      const std::string n = std::to_string(k);
      o += number(r, p + ".simulated_hz." + n, 0) + number(r, p + ".measured_hz." + n, 0) + number(r, p + ".error_percent." + n, 1);
    }
    o += "</tr>\n";
  }
  if (!vowels.is_array() || vowels.empty()) o += "<tr>" + naCell() + naCell() + "<td colspan=\"9\" class=\"na\">n/a</td></tr>\n";
  o += "<tr><th colspan=\"10\">mean |error| over the vowels and F1..F3, %</th>" + number(r, "formants.mean_abs_error_percent", 1) +
       "</tr>\n</tbody></table>\n";
  o += html::figure("fig-area-function", areaFunctionFigure(r),
                    "Area function at the vowel TFs, simulated vs measured (like the second seed's Figure 4)");
  o += html::figure("fig-formants", formantTracksFigure(r), "Formants over time: simulated solid, measured dashed");
  o += "<h3>Synthesised speech</h3>\n";
  const Json& audio = member(r, "audio");
  if (assets.wav.empty()) {
    o += "<p id=\"audio\" class=\"na\">n/a (no sound)</p>\n";
  } else {
    o += "<p id=\"audio\"><audio controls preload=\"auto\" src=\"data:audio/wav;base64," + html::base64(assets.wav) +
         "\">your browser cannot play WAV</audio></p>\n";
  }
  o += "<table id=\"audio-info\"><tbody><tr><th>file</th>" + cell(str(member(audio, "file"))) + "<th>duration (s)</th>" +
       number(r, "audio.seconds", 2) + "<th>sample rate (Hz)</th>" + number(r, "audio.sample_rate_hz", 0) +
       "</tr></tbody></table>\n";
  return o + "</section>\n";
}

std::string reproduceSection(const Json& r) {
  std::string o = "<section id=\"reproduce\">\n<h2>Reproduce</h2>\n";
  const Json& speaker = member(r, "speaker");
  o += "<p>orosim " + escape(str(member(r, "orosim_version"))) + ", results format " + escape(str(member(r, "format"))) +
       " version " + escape(html::text(member(r, "version"))) + ". Run again with the config below saved as config.json:</p>\n" +
       "<pre id=\"command\">orosim run --speaker " + escape(str(member(speaker, "dataset"), "DATASET")) +
       " --config config.json --out DIR</pre>\n";
  o += "<table id=\"stages\">\n<caption>Stages</caption>\n<thead><tr><th>stage</th><th>key</th><th>seconds</th><th>cached</th>"
       "</tr></thead>\n<tbody>\n";
  const Json& stages = member(r, "stages");
  for (std::size_t i = 0; i < stages.size(); ++i)
    o += "<tr>" + cell(str(member(stages[i], "name"))) + cell(str(member(stages[i], "key"))) +
         number(r, idx("stages", i, "seconds"), 1) +
         cell(member(stages[i], "cached").is_boolean() ? (member(stages[i], "cached").get<bool>() ? "yes" : "no") : "n/a") +
         "</tr>\n";
  if (!stages.is_array() || stages.empty()) o += "<tr>" + naCell() + naCell() + naCell() + naCell() + "</tr>\n";
  o += "</tbody></table>\n";
  o += "<table id=\"inputs\">\n<caption>Input checksums (FNV-1a:size)</caption>\n<thead><tr><th>input</th><th>checksum</th>"
       "</tr></thead>\n<tbody>\n";
  const Json& inputs = member(r, "inputs");
  o += "<tr>" + cell("template") + cell(str(member(inputs, "template"))) + "</tr>\n";
  const Json& files = member(inputs, "files");
  if (files.is_object())
    for (auto it = files.begin(); it != files.end(); ++it) o += "<tr>" + cell(it.key()) + cell(html::text(it.value())) + "</tr>\n";
  o += "</tbody></table>\n";
  const std::string config = member(r, "config").dump(2);
  o += "<h3>Config</h3>\n<p><a download=\"config.json\" href=\"data:application/json;base64," + html::base64(config + "\n") +
       "\">config.json</a></p>\n<pre id=\"config\">" + escape(config) + "</pre>\n";
  return o + "</section>\n";
}

}  // namespace

std::string reportHtml(const Json& r, const ReportAssets& assets) {
  if (!r.is_object() || member(r, "format") != "orosim-results")
    throw InputError("report: the results are not an orosim-results object (\"format\": \"orosim-results\" expected)");
  const Json& speaker = member(r, "speaker");
  const std::string name = str(member(speaker, "name"), "unnamed speaker");
  std::string o = html::pageStart("orosim report: " + name);
  o += "<h1>orosim report: " + escape(name) + "</h1>\n";
  o += "<table id=\"speaker\"><tbody><tr><th>dataset</th>" + cell(str(member(speaker, "dataset"))) + "<th>utterance</th>" +
       cell(str(member(speaker, "utterance"))) + "<th>TFs</th>" + number(r, "speaker.frames", 0) + "<th>key frames</th><td>";
  const Json& keys = member(speaker, "key_frames");
  for (std::size_t i = 0; i < keys.size(); ++i)
    o += (i ? ", " : "") + escape(str(member(keys[i], "label"))) + " (TF" + number(r, idx("speaker.key_frames", i, "frame"), 0, "span") + ")";
  o += "</td></tr></tbody></table>\n";
  o += "<nav><a href=\"#registration\">registration</a><a href=\"#tracking\">tracking</a><a href=\"#activations\">activations</a>"
       "<a href=\"#acoustics\">formants and sound</a><a href=\"#midsagittal\">midsagittal view</a>" +
       std::string(assets.svgs.empty() ? "" : "<a href=\"#more\">more figures</a>") + "<a href=\"#reproduce\">reproduce</a></nav>\n";
  o += "<table id=\"summary\">\n<caption>Summary</caption>\n<tbody><tr><th>tongue tracking error, mm</th>" +
       meanStd(r, "tracking.tongue_mean_mm", "tracking.tongue_std_mm", 2) + "</tr>\n<tr><th>jaw tracking error, mm</th>" +
       meanStd(r, "tracking.jaw_mean_mm", "tracking.jaw_std_mm", 2) + "</tr>\n<tr><th>formant error (mean |error|), %</th>" +
       number(r, "formants.mean_abs_error_percent", 1) + "</tr></tbody></table>\n";
  o += registrationSection(r) + trackingSection(r) + activationsSection(r) + acousticsSection(r, assets);
  o += "<section id=\"midsagittal\">\n<h2>Midsagittal view</h2>\n" +
       html::figure("fig-midsagittal", midsagittalFigure(r),
                    "The model at the key TFs (colours) over the speaker's TF1 surfaces (grey, dashed), midsagittal plane, mm") +
       "</section>\n";
  if (!assets.svgs.empty()) {
    o += "<section id=\"more\">\n<h2>More figures</h2>\n";
    for (std::size_t i = 0; i < assets.svgs.size(); ++i)
      o += html::figure("fig-extra-" + std::to_string(i + 1), assets.svgs[i].second, assets.svgs[i].first);
    o += "</section>\n";
  }
  o += reproduceSection(r);
  return o + html::pageEnd();
}

void writeReport(const std::string& dir, const Json& results, const ReportAssets& assets) {
  const std::string page = reportHtml(results, assets);
  core::writeFileAtomic((std::filesystem::path(dir) / "report.html").string(), page);
}

}  // namespace orosim::run
