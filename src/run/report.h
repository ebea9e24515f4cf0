// The main job's report (docs/run.md): one self-contained HTML page built from results.json
// (tables, inline SVG figures, the sound as a data URI, the config and checksums to reproduce
// the run), and the page of `orosim compare` that sets two runs side by side. Every number a
// table shows carries data-key (its path in the JSON), data-value (full precision) and
// data-decimals (the rounding shown); absent optional parts show as n/a.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace orosim::run {

struct ReportAssets {
  std::string wav;  // the bytes of speech.wav; empty: no player (n/a)
  // Further figures: (caption, SVG document), shown in a section of their own.
  std::vector<std::pair<std::string, std::string>> svgs;
};

// The page. Throws InputError when results is not an orosim-results object.
std::string reportHtml(const nlohmann::ordered_json& results, const ReportAssets& assets);
// DIR/report.html, written atomically.
void writeReport(const std::string& dir, const nlohmann::ordered_json& results, const ReportAssets& assets);

// What the compare page's data-keys resolve in: {"format": "orosim-compare", "version": 1,
// "a": A, "b": B, "correlation": [{"exciter", "r", "mean_a", "mean_b", "samples"}]}. r is the
// Pearson correlation of the two runs' activation time courses of one exciter, B interpolated
// linearly at A's times inside both runs' time range; null when an exciter is in one run
// only, fewer than 3 common samples exist, or a course is constant.
nlohmann::ordered_json compareJson(const nlohmann::ordered_json& a, const nlohmann::ordered_json& b);
// The two runs side by side: registration, tracking and formant errors, activations per muscle
// group on shared axes (A solid, B dashed), the active muscles per phoneme of both, and the
// per-exciter correlations.
std::string compareHtml(const nlohmann::ordered_json& a, const nlohmann::ordered_json& b);

}  // namespace orosim::run
