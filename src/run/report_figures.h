// The report's figures, drawn from results.json (docs/run.md). Each returns a figure without
// panels when its part of the results is absent, which the page shows as n/a.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "inverse/report.h"
#include "src/core/svg_plot.h"

namespace orosim::run {

using Json = nlohmann::ordered_json;

// speaker.key_frames as the inverse module's key frames (label, time_s, frame).
std::vector<inverse::KeyFrame> keyFrames(const Json& results);
// activations.values (rows per time) as doubles; null entries NaN.
std::vector<std::vector<double>> activationRows(const Json& results);
std::vector<std::string> exciterNames(const Json& results);

// Activations over time, one panel per muscle group (the first seed's Figure 5).
core::svg::Figure activationsFigure(const Json& results);
// Tongue and jaw RMS tracking error over time, the key frames marked.
core::svg::Figure trackingFigure(const Json& results);
// Area function per plane (1 = lips), simulated vs measured, one panel per vowel TF (the
// second seed's Figure 4).
core::svg::Figure areaFunctionFigure(const Json& results);
// F1..F3 over time, simulated solid, measured dashed.
core::svg::Figure formantTracksFigure(const Json& results);
// Element quality histograms, template vs registered, one panel per component (the first
// seed's Figure 3).
core::svg::Figure qualityFigure(const Json& results);
// Midsagittal view: the model's polylines over the TF1 surfaces, one panel per key TF, equal
// aspect, mm (the first seed's Figure 4).
core::svg::Figure midsagittalFigure(const Json& results);

}  // namespace orosim::run
