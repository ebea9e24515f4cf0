// The inverse controller recovers the activations behind a known forward simulation: the
// targets' trajectories come from the coupled model driven by known activations, and the
// controller, starting from rest, must make the same tissue points and the incisor follow
// them (tracking error) with activations close to the true ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "inverse/controller.h"
#include "src/core/model_loader.h"

using namespace orosim;

namespace {
const core::LoadedModel& templateModel() {
  static const core::LoadedModel L = core::loadModel(std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json");
  return L;
}

std::vector<double> truthAt(const model::CoupledModel& m, double t) {
  std::vector<double> a(m.exciters().size(), 0.0);
  a[m.exciters().index("GGP")] = 0.3 * std::min(1.0, t / 0.05);
  a[m.exciters().index("SL")] = 0.15 * std::min(1.0, t / 0.08);
  return a;
}

// Tissue targets at tongue nodes spread over the dorsum and the midline.
std::vector<int> targetNodes(const core::VolumeMesh& tongue) {
  std::vector<int> dorsum = tongue.nodeSets.at("dorsum");
  std::vector<int> out;
  for (std::size_t i = 0; i < dorsum.size(); i += std::max<std::size_t>(1, dorsum.size() / 12)) out.push_back(dorsum[i]);
  return out;
}
}  // namespace

void recoverKnownMotion(inverse::QpSolver solver) {
  const core::LoadedModel& L = templateModel();
  const double h = 0.01;
  const int steps = 12;
  const core::VolumeMesh& mesh = L.components.at("tongue");
  const std::vector<int> nodes = targetNodes(mesh);
  // Truth.
  model::CoupledModel truth(L);
  truth.initialize();
  inverse::Trajectories traj;
  auto sample = [&]() {
    std::vector<inverse::Vec3> row;
    for (int n : nodes) row.push_back(truth.solver().position(n));
    const SimTK::Vec3 p = truth.markerPosition("lower_incisor");
    row.emplace_back(p[0], p[1], p[2]);
    traj.times.push_back(truth.time());
    traj.positions.push_back(row);
  };
  sample();
  std::vector<std::vector<double>> aTrue;
  for (int i = 1; i <= steps; ++i) {
    aTrue.push_back(truthAt(truth, i * h));
    truth.step(h, aTrue.back());
    sample();
  }
  // Inverse from rest.
  model::CoupledModel m(L);
  m.initialize();
  std::vector<inverse::Target> targets;
  for (int n : nodes) {
    inverse::Target g;
    g.name = "node" + std::to_string(n);
    g.point = std::make_unique<fem::EmbeddedPoint>(fem::EmbeddedPoint::atReferencePosition(mesh, mesh.nodes[n]));
    targets.push_back(std::move(g));
  }
  inverse::Target inc;
  inc.name = "lower_incisor";
  inc.kind = inverse::Target::Kind::Marker;
  inc.marker = "lower_incisor";
  targets.push_back(std::move(inc));
  inverse::ControllerSettings cs;
  cs.solver = solver;
  inverse::InverseController c(m, std::move(targets), traj, cs);
  const int ggp = m.exciters().index("GGP"), sl = m.exciters().index("SL");
  double worst = 0, motion = 0;
  std::vector<double> last;
  for (int i = 0; i < steps; ++i) {
    const inverse::ControllerStep s = c.step(h);
    last = s.activations;
    worst = std::max(worst, s.trackingError);
    for (std::size_t k = 0; k < nodes.size(); ++k)
      motion = std::max(motion, (traj.positions[i + 1][k] - traj.positions[0][k]).norm());
    std::printf("t %.2f  GGP %.3f (true %.3f)  SL %.3f (true %.3f)  iterations %d  RMS error %.3f mm (max %.3f)\n", s.time,
                s.activations[ggp], aTrue[i][ggp], s.activations[sl], aTrue[i][sl], s.iterations, s.trackingError * 1e3,
                s.maxError * 1e3);
  }
  std::printf("largest target motion %.2f mm, worst RMS tracking error %.3f mm\n", motion * 1e3, worst * 1e3);
  EXPECT_GT(motion, 2e-3);
  EXPECT_LT(worst, 0.01 * motion);
  // The activations behind the motion: the two true exciters within 0.03, the rest near 0.
  EXPECT_NEAR(last[ggp], aTrue.back()[ggp], 0.03);
  EXPECT_NEAR(last[sl], aTrue.back()[sl], 0.03);
  for (std::size_t k = 0; k < last.size(); ++k)
    if (static_cast<int>(k) != ggp && static_cast<int>(k) != sl) {
      EXPECT_LT(last[k], 0.05) << m.exciters().exciters()[k].name;
    }
}

TEST(InverseController, RecoversTheActivationsOfAKnownMotionWithIpopt) { recoverKnownMotion(inverse::QpSolver::Ipopt); }

TEST(InverseController, RecoversTheActivationsOfAKnownMotionWithTheBoxQp) { recoverKnownMotion(inverse::QpSolver::BoxQp); }

