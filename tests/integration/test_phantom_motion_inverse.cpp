// Phantom -> motion -> inverse on the mini speaker: the trajectories the motion stage
// extracts from the (noisy) tagged-MRI fields, fed to the inverse on the speaker's own
// coarse model (the truth was simulated on a mesh refined 1-to-8 with another step), make
// the model's tissue points follow the noise-free truth within 1 mm.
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

using namespace orosim;
namespace fs = std::filesystem;
using core::Vec3;

TEST(Integration, PhantomMotionInverseTracksTheNoiseFreeTruth) {
  const fs::path dir = clitest::scratchDir("pmi", true);
  const phantom::PhantomOptions o = phantom::phantomPreset("mini");  // default noise: 0.3 mm on the fields
  phantom::makePhantom(o, (dir / "speaker").string());
  // The speaker's model: its anatomy at the coarse resolution (a stand-in for registration).
  const nlohmann::json truth = nlohmann::json::parse(core::readFileBytes((dir / "speaker/truth/phantom.json").string()));
  std::ofstream(dir / "params.json") << truth["template_params"].dump();
  auto r = clitest::run("template --params " + (dir / "params.json").string() + " --out " + (dir / "model").string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = clitest::run("motion --speaker " + (dir / "speaker").string() + " --model " + (dir / "model/model.json").string() +
                   " --out " + (dir / "motion").string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = clitest::run("inverse --model " + (dir / "model/model.json").string() + " --targets " + (dir / "motion/targets.csv").string() +
                   " --out " + (dir / "inverse").string() + " --gravity off");
  ASSERT_EQ(r.code, 0) << r.out;

  // Control points as material points of the model (rest = TF1) and of the truth at TF1.
  const core::CsvTable cp = core::readCsv((dir / "motion/control_points.csv").string());
  const core::VolumeMesh model0 = core::readVtu((dir / "inverse/tongue_0.vtu").string());
  const core::VolumeMesh truth1 = core::readVtu((dir / "speaker/truth/tongue_01.vtu").string());
  const phantom::MeshLocator inModel(model0), inTruth(truth1);
  std::vector<core::MaterialPoint> pm, pt;
  for (const auto& row : cp.rows) {
    const Vec3 p(row[1], row[2], row[3]);
    const auto a = inModel.locate(p), b = inTruth.locate(p);
    if (!a || !b) continue;  // a point of the coarse model outside the refined truth's boundary
    pm.push_back(*a);
    pt.push_back(*b);
  }
  ASSERT_GE(pm.size(), 30u);
  const int stepsPerTf = static_cast<int>(std::lround(o.utterance.framePeriod / 0.01));
  double sum = 0, worst = 0, motion = 0;
  int n = 0;
  for (int tf = 2; tf <= o.utterance.frames; ++tf) {
    char name[64];
    std::snprintf(name, sizeof name, "speaker/truth/tongue_%02d.vtu", tf);
    const core::VolumeMesh truth = core::readVtu((dir / name).string());
    const core::VolumeMesh sim = core::readVtu((dir / ("inverse/tongue_" + std::to_string(stepsPerTf * (tf - 1)) + ".vtu")).string());
    for (std::size_t k = 0; k < pm.size(); ++k) {
      const Vec3 xt = phantom::materialPosition(truth1, truth.nodes, pt[k]);
      const Vec3 xs = phantom::materialPosition(model0, sim.nodes, pm[k]);
      const double e = (xs - xt).norm();
      sum += e;
      worst = std::max(worst, e);
      motion = std::max(motion, (xt - phantom::materialPosition(truth1, truth1.nodes, pt[k])).norm());
      ++n;
    }
  }
  std::printf("phantom -> motion -> inverse (mini): %zu points, %d TFs, truth motion up to %.1f mm; error against the noise-free "
              "truth: mean %.3f mm, max %.3f mm (the seeds: 1.15 mm)\n",
              pm.size(), o.utterance.frames, motion, sum / n, worst);
  EXPECT_GT(motion, 2.0);
  EXPECT_LT(sum / n, 1.0);
}
