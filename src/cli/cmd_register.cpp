// orosim register: morph the generic template into a speaker-specific model from the
// speaker's TF1 surfaces (registration/speaker_registration.h), writing the model directory
// (model.json + meshes) and the registration report atomically.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "registration/speaker_registration.h"
#include "src/cli/commands.h"
#include "src/cli/jobs.h"
#include "src/core/atomic_file.h"
#include "src/core/dataset.h"
#include "src/core/error.h"
#include "src/core/log.h"
#include "src/core/model_loader.h"

namespace orosim::cli {

Command addRegisterCommand(CLI::App& app) {
  auto o = std::make_shared<RegisterJob>();
  CLI::App* sub = app.add_subcommand("register", "Register the template to a speaker's TF1 surfaces: ICP + ASAP and CPD "
                                                  "correspondences, anatomy transfer, FE repair, functionality transfer");
  sub->add_option("--template", o->templ, "Template model directory (or its model.json)")->capture_default_str();
  sub->add_option("--speaker", o->speaker, "Speaker dataset directory (manifest.json, surfaces in mm)")->required();
  sub->add_option("--out", o->out, "Speaker model directory to write (model.json, meshes, registration report)")->required();
  sub->add_option("--surface-tolerance", o->tolerance, "How far FE repair may move surface nodes off the speaker's surface before they are snapped back, mm (0.3)");
  sub->add_flag("--no-orientation-search", o->noOrientationSearch,
                "Pre-align from the identity only (the speaker in the template's axes) instead of also trying the 24 "
                "axis-aligned rotations and the principal axes");
  return {sub, [o]() { return runRegister(*o); }};
}

int runRegister(const RegisterJob& job) {
  const RegisterJob* o = &job;
  namespace fs = std::filesystem;
  const std::string modelPath =
      fs::is_directory(o->templ) ? (fs::path(o->templ) / "model.json").string() : o->templ;
  if (!fs::exists(modelPath)) throw InputError(modelPath + ": no template model file (expected DIR/model.json)");
  const core::LoadedModel templ = core::loadModel(modelPath);
  // Refuses an --out that is not an earlier register output before any work.
  core::StagedDirectory staged(o->out, "registration.json", "register");
  const core::SpeakerDataset d = core::readDataset(o->speaker);
  core::validateDatasetData(d);
  registration::SpeakerRegistrationOptions opt;
  if (o->tolerance >= 0) opt.repair.surfaceTolerance = o->tolerance;
  opt.orientationSearch = !o->noOrientationSearch;
  registration::SpeakerRegistrationResult r =
      registration::registerSpeaker(templ, registration::readSpeakerSurfaces(d), opt);
  r.report.speaker = d.dir;
  if (!d.name.empty()) r.model.spec.name = d.name;
  r.model.spec.generator = "orosim register " OROSIM_VERSION "; template " + modelPath + "; speaker " + d.dir;
  registration::writeModelDirectory(r.model, staged.path());
  registration::writeRegistrationReport(r.report, staged.path());
  staged.commit();
  for (const registration::ComponentReport& c : r.report.components)
    core::logInfo() << "register: " << c.name << " (" << c.method << (c.partial ? ", partial" : "") << "): "
                    << c.before.mean << " mm before, " << c.after.mean << " +- " << c.after.std << " mm registered";
  for (const auto& [name, hs] : r.report.quality)
    core::logInfo() << "register: " << name << " element shape mean " << hs.front().mean << " (template) -> "
                    << hs.back().mean << ", min " << hs.back().min << ", inverted " << hs.back().inverted;
  core::logInfo() << "register: speaker model written to " << o->out << " in " << r.report.seconds.at("total") << " s";
  return 0;
}

}  // namespace orosim::cli
