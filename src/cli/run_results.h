// The numbers of a finished `orosim run` gathered from its stage directories into
// results.json (schema: docs/run.md), and the outputs written from them: results.json, the
// CSV twins, speech.wav, the ParaView series and report.html.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "src/core/dataset.h"

namespace orosim::cli {

struct RunResultsInput {
  const core::SpeakerDataset* dataset = nullptr;
  nlohmann::ordered_json config;   // the effective config
  nlohmann::ordered_json inputs;   // digests of the inputs
  std::vector<nlohmann::ordered_json> stages;  // {name, key, seconds, cached} in order
  std::string stagesDir;           // OUT/stages
};

nlohmann::ordered_json buildRunResults(const RunResultsInput& in);

// OUT/results.json, OUT/*.csv, OUT/speech.wav, OUT/tongue.pvd and OUT/report.html, each
// written atomically.
void writeRunOutputs(const std::string& outDir, const nlohmann::ordered_json& results, const RunResultsInput& in);

// DIR/formants_per_tf.csv: F1-F3 (Hz) of the simulated area function (time-varying CSV) and,
// when given, of the measured one at each TF time, from the transfer-function peaks with
// the physics of acoustics::SpeechOptions::standard().
void writeFormantsPerFrame(const std::string& dir, const std::string& simulatedCsv, const std::string& measuredCsv,
                           const std::vector<double>& times, double areaFloorMm2);

}  // namespace orosim::cli
