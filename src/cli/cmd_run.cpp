// orosim run: the main job (docs/run.md): register the template to the speaker, process the
// motion, inverse-simulate the utterance, the acoustics, and the report.
#include <iostream>
#include <memory>

#include "src/cli/commands.h"
#include "src/cli/run_pipeline.h"
#include "src/core/error.h"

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

}  // namespace orosim::cli
