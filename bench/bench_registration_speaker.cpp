// The whole registration (what `orosim register` runs) on a default-size speaker, on one core
// (run it under taskset -c 0): the checked-in template registered to virtual speaker a's
// anatomy (the phantom's preset a parameters, generated here into /tmp and sampled as
// `orosim phantom` samples TF1: tongue with 0.2 mm segmentation noise, bones with 40 %
// cut away, 10 % outliers and 0.3 mm noise), the model and report written to a staged
// directory. Prints each stage's time, the ratio to one ICP + ASAP registration of the
// template tongue to the speaker's tongue measured in the same run, and the 60 s target.
//   orosim_bench_registration_speaker [DATASET]   (a dataset directory instead of preset a)
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <random>

#include "bench_clock.h"
#include "registration/speaker_registration.h"
#include "src/core/atomic_file.h"
#include "src/core/dataset.h"
#include "src/core/model_loader.h"
#include "src/phantom/phantom.h"
#include "src/phantom/sampling.h"
#include "src/template/generator.h"

using namespace orosim;
using core::Vec3;

namespace {

core::TriMesh mm(const core::TriMesh& m) {
  core::TriMesh x = m;
  x.scale(1000);
  return x;
}

std::vector<registration::SpeakerSurface> presetA() {
  const phantom::PhantomOptions p = phantom::phantomPreset("a");
  const tmpl::Template t = tmpl::generateTemplate(p.anatomy);
  std::mt19937 rng(p.seed);
  core::VolumeMesh tongue = t.tongue;
  tongue.scale(1000);
  std::vector<registration::SpeakerSurface> s;
  s.push_back({"tongue", "a/tongue", phantom::noisySurface(tongue.boundarySurface(), p.surfaceNoise, rng), false});
  s.push_back({"palate", "a/palate", mm(t.surfaces.at("palate")), false});
  s.push_back({"airway", "a/airway", mm(t.surfaces.at("airway")), false});
  s.push_back({"mandible", "a/mandible",
               phantom::partialSurface(mm(t.surfaces.at("mandible")), Vec3(-0.4, 0, 1), p.boneMissing, p.boneOutliers, p.boneNoise, rng),
               true});
  s.push_back({"hyoid", "a/hyoid",
               phantom::partialSurface(mm(t.surfaces.at("hyoid")), Vec3(-1, 0, 0.2), p.boneMissing, p.boneOutliers, p.boneNoise, rng),
               true});
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const core::LoadedModel templ = core::loadModel(std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json");
  auto t0 = bench::Clock::now();
  std::vector<registration::SpeakerSurface> speaker;
  std::string name = "phantom preset a (anatomy, sampled like TF1)";
  if (argc > 1) {
    const core::SpeakerDataset d = core::readDataset(argv[1]);
    core::validateDatasetData(d);
    speaker = registration::readSpeakerSurfaces(d);
    name = argv[1];
  } else {
    speaker = presetA();
  }
  const double tSpeaker = bench::since(t0);

  // Baseline: ICP + ASAP of the template tongue to the speaker's tongue.
  const registration::SpeakerSurface* tongue = nullptr;
  for (const auto& s : speaker)
    if (s.component == "tongue") tongue = &s;
  core::VolumeMesh tm = templ.components.at("tongue");
  tm.scale(1000);
  t0 = bench::Clock::now();
  const registration::IcpAsapResult icp = registration::registerIcpAsap(tm.boundarySurface(), tongue->mesh);
  const double tIcp = bench::since(t0);

  t0 = bench::Clock::now();
  const std::clock_t c0 = std::clock();
  const registration::SpeakerRegistrationResult r = registration::registerSpeaker(templ, speaker);
  const double tRegister = bench::since(t0);
  t0 = bench::Clock::now();
  const std::string out = (std::filesystem::temp_directory_path() / "orosim_bench_register_out").string();
  {
    core::StagedDirectory staged(out, "registration.json", "bench");
    registration::writeModelDirectory(r.model, staged.path());
    registration::writeRegistrationReport(r.report, staged.path());
    staged.commit();
  }
  const double tWrite = bench::since(t0);
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  std::filesystem::remove_all(out);

  std::printf("whole registration of the template to %s, one core\n", name.c_str());
  std::printf("  speaker surfaces prepared in %.2f s (not counted)\n", tSpeaker);
  for (const auto& [stage, s] : r.report.seconds) std::printf("  %-28s %7.2f s\n", stage.c_str(), s);
  std::printf("  writing model + report       %7.2f s\n", tWrite);
  const double total = tRegister + tWrite;
  std::printf("  total %.2f s = %.1f x one ICP + ASAP of the tongue (%.2f s, %zu iterations); target 60 s: %s\n", total,
              total / tIcp, tIcp, icp.history.size(), total < 60 ? "met" : "NOT met");
  std::printf("  process CPU time of registration + writing %.2f s (wall / CPU %.2f: the machine's load)\n", cpu, total / cpu);
  for (const auto& c : r.report.components)
    std::printf("  %-9s %-8s registered %.3f +- %.3f mm\n", c.name.c_str(), c.method.c_str(), c.after.mean, c.after.std);
  return 0;
}
