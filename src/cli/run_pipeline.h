// `orosim run`: the main job, from a speaker dataset to activations, formants, sound and a
// report (docs/run.md). Stages under OUT/stages/, each cached by a content key and written
// whole or not at all; results.json holds every number of the report.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace orosim::cli {

struct RunJob {
  std::string speaker, templ = "data/template", out, config;
};

// The default config (every option the stages use), as `orosim run --print-config` prints it.
nlohmann::ordered_json defaultRunConfig();
// The defaults overridden by `path` (JSON, any subset of the defaults' keys). InputError
// naming the file and the key for an unknown key or a value of the wrong type.
nlohmann::ordered_json readRunConfig(const std::string& path);

int runPipeline(const RunJob& job);

}  // namespace orosim::cli
