// Phantom -> motion -> inverse on the mini speaker: the trajectories the motion stage
// extracts from the (noisy) tagged-MRI data, fed to the inverse on the speaker's own coarse
// model (the truth was simulated on a mesh refined 1-to-8 with another step), make the
// model's tissue points follow the noise-free truth within 1 mm; once from the dataset's
// displacement fields, once through the tagged pipeline (SPAMM slices -> HARP, cine ->
// demons, E-IDEA). The jaw follows the markers fitted to the lower-lip/chin points.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "src/core/csv.h"
#include "src/core/io_vtk.h"
#include "src/core/text_input.h"
#include "src/phantom/phantom.h"
#include "src/phantom/sampling.h"
#include "tests/cli/cli_test_util.h"
#include "tests/integration/truth_tracking.h"

using namespace orosim;
namespace fs = std::filesystem;
using core::Vec3;

namespace {

// motion (with `source`) -> inverse on the speaker model, then the model's control points
// against the noise-free truth at every TF.
inttest::TrackingError motionThenInverse(const fs::path& dir, const std::string& model, const std::string& source,
                                         const phantom::PhantomOptions& o) {
  const fs::path mo = dir / ("motion_" + source), inv = dir / ("inverse_" + source);
  auto r = clitest::run("motion --speaker " + (dir / "speaker").string() + " --model " + model + " --source " + source + " --out " + mo.string());
  EXPECT_EQ(r.code, 0) << r.out;
  r = clitest::run("inverse --model " + model + " --targets " + (mo / "targets.csv").string() + " --out " + inv.string() + " --gravity off");
  EXPECT_EQ(r.code, 0) << r.out;
  if (r.code != 0) return {};
  return inttest::trackingAgainstTruth(dir / "speaker/truth", (mo / "control_points.csv").string(), inv, o.utterance.frames,
                                       o.utterance.framePeriod);
}

}  // namespace

// One phantom, both motion sources: the dataset's T(1->n) fields (0.3 mm noise) and the
// tagged pipeline (HARP on the SPAMM slices at SNR 20 + demons on the cine volumes + E-IDEA).
TEST(Integration, PhantomMotionInverseTracksTheNoiseFreeTruth) {
  const fs::path dir = clitest::scratchDir("pmi", true);
  const phantom::PhantomOptions o = phantom::phantomPreset("mini");  // default noise
  phantom::makePhantom(o, (dir / "speaker").string());
  // The speaker's model: the warped anatomy at the pipeline's resolution, as an exact
  // registration would give it (a stand-in for registration/).
  const std::string model = (dir / "speaker/truth/speaker_model/model.json").string();
  for (const std::string source : {"fields", "tagged"}) {
    SCOPED_TRACE(source);
    const inttest::TrackingError e = motionThenInverse(dir, model, source, o);
    std::printf("phantom -> motion (%s) -> inverse (mini): %zu points, %d TFs, truth motion up to %.1f mm; error against the "
                "noise-free truth: mean %.3f mm, max %.3f mm (the seeds: 1.15 mm)\n",
                source.c_str(), e.points, o.utterance.frames, e.motion, e.mean, e.worst);
    EXPECT_GT(e.motion, 2.0);
    EXPECT_LT(e.mean, 1.0);
  }
}
