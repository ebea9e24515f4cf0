// Checkpoint and resume: an inverse run interrupted after k steps, saved to a checkpoint
// file, and continued in a fresh model and controller from that file gives the same
// activations and positions as the run that never stopped (issue 5: bitwise or 1e-12).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "tests/inverse/closed_loop.h"

using namespace orosim;
using namespace closedloop;

namespace {

std::vector<double> ggpSl(const model::CoupledModel& m, double t) {
  std::vector<double> a(m.exciters().size(), 0.0);
  a[m.exciters().index("GGP")] = 0.3 * std::min(1.0, t / 0.05);
  a[m.exciters().index("SL")] = 0.15 * std::min(1.0, t / 0.08);
  a[m.exciters().index("AD")] = bump(t, 0.0, 0.08, 0.05);
  return a;
}

struct Result {
  std::vector<std::vector<double>> acts;
  std::vector<inverse::Vec3> finalPositions;
  Eigen::VectorXd finalX;
};

void resumeMatches(inverse::QpSolver solver) {
  const int steps = 8, stopAt = 4;
  const double h = 0.01;
  const std::vector<inverse::Vec3> pts = tonguePoints(templateModel().components.at("tongue"), 12);
  const Truth truth = simulateTruth(ggpSl, steps, h, pts, {"lower_incisor"});
  inverse::ControllerSettings cs;
  cs.solver = solver;
  const core::LoadedModel& L = templateModel();
  auto run = [&](int from, int to, const std::string* load, const std::string* save, Result& r) {
    model::CoupledModel m(L);
    m.initialize();
    inverse::InverseController c(m, makeTargets(L.components.at("tongue"), pts, {"lower_incisor"}), truth.traj, cs);
    if (load) {
      const inverse::Checkpoint ck = inverse::readCheckpoint(*load, "test");
      m.restore(ck.model);
      c.restoreState(ck.controller);
    }
    for (int i = from; i < to; ++i) r.acts.push_back(c.step(h).activations);
    if (save) {
      inverse::Checkpoint ck;
      ck.fingerprint = "test";
      ck.model = m.snapshot();
      ck.controller = c.state();
      inverse::writeCheckpoint(*save, ck);
    }
    r.finalPositions = c.targetPositions();
    r.finalX = m.solver().positions();
  };
  Result whole, parts;
  run(0, steps, nullptr, nullptr, whole);
  const std::string file = (std::filesystem::temp_directory_path() / ("orosim_resume_" + std::to_string(::getpid()) + ".bin")).string();
  run(0, stopAt, nullptr, &file, parts);
  run(stopAt, steps, &file, nullptr, parts);
  std::filesystem::remove(file);
  ASSERT_EQ(parts.acts.size(), whole.acts.size());
  double da = 0, dx = 0;
  for (std::size_t i = 0; i < whole.acts.size(); ++i)
    for (std::size_t k = 0; k < whole.acts[i].size(); ++k) da = std::max(da, std::abs(whole.acts[i][k] - parts.acts[i][k]));
  dx = (whole.finalX - parts.finalX).lpNorm<Eigen::Infinity>();
  double dp = 0;
  for (std::size_t k = 0; k < whole.finalPositions.size(); ++k)
    dp = std::max(dp, (whole.finalPositions[k] - parts.finalPositions[k]).norm());
  std::printf("resumed after %d of %d steps: max activation difference %.3g, max node position difference %.3g m, target %.3g m%s\n",
              stopAt, steps, da, dx, dp, da == 0 && dx == 0 ? " (bitwise identical)" : "");
  EXPECT_LE(da, 1e-12);
  EXPECT_LE(dx, 1e-12);
  EXPECT_LE(dp, 1e-12);
  // Something happened after the resume (not a trivially equal rest state).
  std::size_t ggp = 0;
  while (ggp < L.spec.exciters.size() && L.spec.exciters[ggp].name != "GGP") ++ggp;
  ASSERT_LT(ggp, L.spec.exciters.size());
  EXPECT_GT(whole.acts.back()[ggp], 0.1);
}

}  // namespace

TEST(InverseResume, ContinuesFromACheckpointFileToIdenticalResultsBoxQp) { resumeMatches(inverse::QpSolver::BoxQp); }

TEST(InverseResume, ContinuesFromACheckpointFileToIdenticalResultsIpopt) { resumeMatches(inverse::QpSolver::Ipopt); }
