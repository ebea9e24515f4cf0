// orosim run: the main job (docs/run.md): register the template to the speaker, process the
// motion, inverse-simulate the utterance, the acoustics, and the report.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "src/cli/commands.h"
#include "src/cli/run_pipeline.h"
#include "src/core/atomic_file.h"
#include "src/core/error.h"
#include "src/core/json_text.h"
#include "src/core/log.h"
#include "src/core/text_input.h"
#include "src/run/report.h"

namespace orosim::cli {

Command addRunCommand(CLI::App& app) {
  auto o = std::make_shared<RunJob>();
  auto print = std::make_shared<bool>(false);
  CLI::App* sub = app.add_subcommand("run", "The main job: a speaker dataset to registration, motion, muscle activations, "
                                            "formants, speech.wav and report.html (stages cached; an interrupted run resumes)");
  sub->add_option("--speaker", o->speaker, "Speaker dataset directory (docs/dataset.md)");
  sub->add_option("--template", o->templ, "Template model directory")->capture_default_str();
  sub->add_option("--out", o->out, "Run directory (stages/, results.json, report.html, speech.wav, CSVs)");
  sub->add_option("--config", o->config, "Config file (JSON; any subset of --print-config's keys)")->check(CLI::ExistingFile);
  sub->add_flag("--print-config", *print, "Print the effective config (defaults, or --config merged onto them) and exit");
  return {sub, [o, print]() {
            if (*print) {
              std::cout << readRunConfig(o->config).dump(2) << "\n";
              return 0;
            }
            if (o->speaker.empty() || o->out.empty()) throw InputError("run: --speaker and --out are required (or --print-config)");
            return runPipeline(*o);
          }};
}

namespace {

nlohmann::ordered_json readResults(const std::string& runDir) {
  const std::filesystem::path p = std::filesystem::is_directory(runDir) ? std::filesystem::path(runDir) / "results.json"
                                                                        : std::filesystem::path(runDir);
  if (!std::filesystem::is_regular_file(p))
    throw InputError(p.string() + ": no results.json (is " + runDir + " a finished orosim run directory?)");
  return core::parseJsonText<nlohmann::ordered_json>(core::readFileBytes(p.string()), p.string());
}

}  // namespace

Command addCompareCommand(CLI::App& app) {
  struct Opts {
    std::string a, b, out;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("compare", "Two runs side by side (e.g. two speakers' motor equivalence): registration, "
                                                "tracking, formants, activations per muscle group and their correlation");
  sub->add_option("run_a", o->a, "First run directory (or its results.json)")->required();
  sub->add_option("run_b", o->b, "Second run directory (or its results.json)")->required();
  sub->add_option("--out", o->out, "The compare page to write (default RUN_A/compare.html); compare.json beside it");
  return {sub, [o]() {
            const nlohmann::ordered_json a = readResults(o->a), b = readResults(o->b);
            const std::string html = run::compareHtml(a, b);
            std::filesystem::path out = o->out.empty() ? std::filesystem::path(o->a) / "compare.html" : std::filesystem::path(o->out);
            if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
            core::writeFileAtomic(out.string(), html);
            std::filesystem::path js = out;
            js.replace_extension(".json");
            core::writeFileAtomic(js.string(), run::compareJson(a, b).dump(1) + "\n");
            core::logInfo() << "compare: " << a["speaker"].value("name", "?") << " vs " << b["speaker"].value("name", "?") << " -> "
                            << out.string() << ", " << js.string();
            return 0;
          }};
}

}  // namespace orosim::cli
