// orosim phantom: a virtual speaker with a known truth, written as a speaker dataset
// (docs/dataset.md) with the truth in DIR/truth/.
#include <memory>

#include "src/cli/commands.h"
#include "src/core/log.h"
#include "src/phantom/phantom.h"
#include "src/template/params.h"

namespace orosim::cli {

Command addPhantomCommand(CLI::App& app) {
  struct Opts {
    std::string out, preset = "mini", params, gravity = "off";
    int seed = -1, truthRefine = -1;
    bool contact = false, noCine = false, compact = false;
    double asymmetry = 0, stiffness = 1, motionNoise = -1, surfaceNoise = -1;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("phantom", "Make a virtual speaker dataset with a known truth: simulate /@-gis/ on a "
                                                "refined speaker model and sample it like MRI (surfaces, motion fields, cine)");
  sub->add_option("--out", o->out, "Dataset directory (written atomically; the truth goes to DIR/truth/)")->required();
  sub->add_option("--preset", o->preset, "a, b (two speakers, 26 TFs) or mini (coarse, 9 TFs, seconds)")->capture_default_str();
  sub->add_option("--params", o->params, "JSON template parameters for the speaker's anatomy (replace the preset's)")
      ->check(CLI::ExistingFile);
  sub->add_option("--seed", o->seed, "Noise seed (default: the preset's)");
  sub->add_option("--truth-refine", o->truthRefine, "1-to-8 refinements of the truth mesh (default 1)");
  sub->add_flag("--contact", o->contact, "Effect: tongue-palate contact in the truth");
  sub->add_option("--gravity", o->gravity, "Effect: gravity in the truth: off, upright (the template's) or supine")->capture_default_str();
  sub->add_option("--asymmetry", o->asymmetry, "Effect: left exciters x (1 + s), right x (1 - s)");
  sub->add_option("--stiffness-scale", o->stiffness, "Effect: passive tissue moduli x this");
  sub->add_option("--motion-noise", o->motionNoise, "Gaussian noise on the displacement fields, mm (default 0.3)");
  sub->add_option("--surface-noise", o->surfaceNoise, "Segmentation noise on the tongue surface, mm (default 0.2)");
  sub->add_flag("--no-cine", o->noCine, "Skip the cine volumes");
  sub->add_flag("--compact", o->compact, "A dataset small enough to bundle: no per-TF airway surfaces, no truth meshes "
                                         "(the truth's tables stay)");
  // Speaker warp, tagged slices (src/phantom/warp.h, tagged.h).
  auto warp = std::make_shared<double>(-1);
  auto noTagged = std::make_shared<bool>(false);
  auto subframes = std::make_shared<int>(0);
  auto taggedNoise = std::make_shared<double>(-1);
  sub->add_option("--warp", *warp, "Largest displacement of the smooth random anatomy warp, mm (default 2.5; 0: none)");
  sub->add_flag("--no-tagged", *noTagged, "Skip the SPAMM-tagged slices");
  sub->add_option("--tagged-subframes", *subframes, "Tagged frames per TF interval (default: the preset's; must divide the truth steps per TF)");
  sub->add_option("--tagged-noise", *taggedNoise, "Rician noise of the tagged slices relative to tissue (default 0.05)");
  // Airway-side effect (airway_truth.h): lips, velum or any of the 20 planes narrowed in the truth airway.
  auto narrowing = std::make_shared<std::string>();
  auto lips = std::make_shared<double>(1), velum = std::make_shared<double>(1);
  sub->add_option("--airway-narrowing", *narrowing, "Effect: truth airway area x SCALE at PLANE (1 = lips .. 20): PLANE:SCALE,...");
  sub->add_option("--lip-narrowing", *lips, "Effect: truth airway area x S at the lips (plane 1)");
  sub->add_option("--velum-narrowing", *velum, "Effect: truth airway area x S at the velum (plane 12, the second seed's)");
  return {sub, [o, narrowing, lips, velum, warp, noTagged, subframes, taggedNoise]() {
            phantom::PhantomOptions p = phantom::phantomPreset(o->preset);
            if (!o->params.empty()) {
              const std::string name = p.anatomy.name;
              p.anatomy = tmpl::readTemplateParams(o->params);
              p.anatomy.name = name;
            }
            if (o->seed >= 0) p.seed = static_cast<unsigned>(o->seed);
            if (o->truthRefine >= 0) p.truthRefine = o->truthRefine;
            p.effects.contact = o->contact;
            p.effects.gravity = o->gravity;
            p.effects.asymmetry = o->asymmetry;
            p.effects.stiffnessScale = o->stiffness;
            if (!narrowing->empty()) p.effects.airwayNarrowing = phantom::parseAirwayNarrowing(*narrowing);
            if (*lips != 1) p.effects.airwayNarrowing.push_back({phantom::kLipsPlane, *lips});
            if (*velum != 1) p.effects.airwayNarrowing.push_back({phantom::kVelumPlane, *velum});
            if (o->motionNoise >= 0) p.motionNoise = o->motionNoise;
            if (o->surfaceNoise >= 0) p.surfaceNoise = o->surfaceNoise;
            p.cine = !o->noCine;
            p.compact = o->compact;
            if (*warp >= 0) p.warp.amplitude = *warp;
            p.tagged.enabled = !*noTagged;
            if (*subframes > 0) p.tagged.subframes = *subframes;
            if (*taggedNoise >= 0) p.tagged.noiseSigma = *taggedNoise;
            const phantom::PhantomReport r = phantom::makePhantom(p, o->out);
            core::logInfo() << "phantom " << p.name << " written to " << o->out << ": " << p.utterance.frames << " TFs, "
                            << r.steps << " truth steps on " << r.truthElements << " elements, max displacement "
                            << r.maxDisplacement << " mm, " << r.wallSeconds << " s";
            return 0;
          }};
}

}  // namespace orosim::cli
