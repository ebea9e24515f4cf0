// Inverse simulation performance (issue target: 1 s at h = 10 ms with 40 tongue targets and
// the ~26 default exciters in under 15 s on one core; moonshot 5 s): wall time split into
// forward steps, linearisation and QP, forward steps and factorisations per controlled
// step, with Ipopt and the box-QP side by side. Targets come from a forward run (GGP and SL
// ramped in). Baselines in the same run: one plain forward step of the coupled model
// (modified Newton, the default) and one with full Newton (the default before), so that
// runs on a loaded machine compare as ratios; and the box-QP controller once more on
// full-Newton steps, with the largest activation difference between the two.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "bench/bench_clock.h"
#include "inverse/controller.h"
#include "src/core/model_loader.h"

using namespace orosim;
using orosim::bench::Clock;
using orosim::bench::since;

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 0.2;
  const double h = 0.01;
  const int steps = static_cast<int>(seconds / h + 0.5);
  if (argc > 2 || steps < 1) {
    std::fprintf(stderr, "usage: %s [SIMULATED_SECONDS]  (default 0.2; at least one 10 ms step)\n", argv[0]);
    return 2;
  }
  const core::LoadedModel L = core::loadModel(std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json");
  const core::VolumeMesh& mesh = L.components.at("tongue");
  std::vector<int> nodes;
  for (int n = 0; n < static_cast<int>(mesh.nodes.size()) && nodes.size() < 40; n += static_cast<int>(mesh.nodes.size()) / 40)
    nodes.push_back(n);
  model::CoupledModel truth(L);
  truth.initialize();
  inverse::Trajectories traj;
  auto sample = [&]() {
    std::vector<inverse::Vec3> row;
    for (int n : nodes) row.push_back(truth.solver().position(n));
    traj.times.push_back(truth.time());
    traj.positions.push_back(row);
  };
  sample();
  const int ggp = truth.exciters().index("GGP"), sl = truth.exciters().index("SL");
  auto truthActivations = [&](int i) {
    std::vector<double> a(truth.exciters().size(), 0.0);
    a[ggp] = 0.3 * std::min(1.0, i * h / 0.05);
    a[sl] = 0.15 * std::min(1.0, i * h / 0.08);
    return a;
  };
  double forwardBaseline = 0;
  for (int i = 1; i <= steps; ++i) {
    const auto t = Clock::now();
    truth.step(h, truthActivations(i));
    forwardBaseline += since(t);
    sample();
  }
  forwardBaseline /= steps;
  // The same forward run with full Newton (a factorisation every iteration; the coupled
  // model's default before modified Newton): the unit of the numbers before this work.
  double fullNewtonBaseline = 0;
  {
    model::CoupledOptions o;
    o.solver.reuseFactorization = false;
    model::CoupledModel full(L, o);
    full.initialize();
    for (int i = 1; i <= steps; ++i) {
      const auto t = Clock::now();
      full.step(h, truthActivations(i));
      fullNewtonBaseline += since(t);
    }
    fullNewtonBaseline /= steps;
  }
  std::printf("inverse bench: %zu tongue targets, %zu exciters, h = %.2f s, %d steps; baseline forward step %.1f ms "
              "(full Newton: %.1f ms)\n",
              nodes.size(), truth.exciters().size(), h, steps, forwardBaseline * 1e3, fullNewtonBaseline * 1e3);
  // The box-QP once more on full-Newton forward steps: how far modified Newton (the default)
  // moves the controller's answers (both converge to the solver's tolerances).
  struct Run {
    const char* name;
    inverse::QpSolver solver;
    bool fullNewton;
  };
  std::vector<std::vector<double>> acts[2];  // box-QP: modified, full Newton
  double meanErrs[2] = {0, 0};
  for (const Run& run : {Run{"Ipopt", inverse::QpSolver::Ipopt, false}, Run{"box-QP", inverse::QpSolver::BoxQp, false},
                         Run{"box-QP, full Newton", inverse::QpSolver::BoxQp, true}}) {
    const inverse::QpSolver solver = run.solver;
    model::CoupledOptions o;
    if (run.fullNewton) o.solver.reuseFactorization = false;
    model::CoupledModel m(L, o);
    m.initialize();
    std::vector<inverse::Target> targets;
    for (int n : nodes) {
      inverse::Target g;
      g.name = std::to_string(n);
      g.point = std::make_unique<fem::EmbeddedPoint>(fem::EmbeddedPoint::atReferencePosition(mesh, mesh.nodes[n]));
      targets.push_back(std::move(g));
    }
    inverse::ControllerSettings cs;
    cs.solver = solver;
    inverse::InverseController c(m, std::move(targets), traj, cs);
    double fwd = 0, lin = 0, qp = 0, worst = 0, meanErr = 0;
    int its = 0, facs = 0, lins = 0, solves = 0;
    const std::clock_t c0 = std::clock();
    const auto t0 = Clock::now();
    for (int i = 0; i < steps; ++i) {
      const inverse::ControllerStep s = c.step(h);
      fwd += s.forwardSeconds;
      lin += s.linearisationSeconds;
      qp += s.qpSeconds;
      its += s.iterations;
      facs += s.factorizations;
      lins += s.linearisations;
      solves += s.qpSolves;
      worst = std::max(worst, s.trackingError);
      meanErr += s.trackingError / steps;
      if (solver == inverse::QpSolver::BoxQp) acts[run.fullNewton].push_back(s.activations);
    }
    if (solver == inverse::QpSolver::BoxQp) meanErrs[run.fullNewton] = meanErr;
    const double wall = since(t0);
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    const int qps = solves > 0 ? solves : 1;
    std::printf("%-6s: %.2f s wall (%.2f s CPU) for %.2f s (%.1f s per simulated s; target 15 s: ratio %.2f); per step %.2f "
                "forward steps (= %.2f baseline, %.2f full-Newton baseline), %.1f factorisations; forward %.0f %%, "
                "linearisation %.0f %%, QP %.2f %% (%.3f ms per solve); RMS tracking error mean %.4f mm, worst %.3f mm\n",
                run.name, wall, cpu, seconds, wall / seconds, wall / seconds / 15.0, double(its) / steps,
                wall / steps / forwardBaseline, wall / steps / fullNewtonBaseline, double(facs) / steps, 100 * fwd / wall,
                100 * lin / wall, 100 * qp / wall, qp / qps * 1e3, meanErr * 1e3, worst * 1e3);
    std::printf("        per step: forward %.0f ms (%.2f steps, %.0f ms each), linearisation %.0f ms (%.2f H evaluations, %.0f ms "
                "each), QP %.2f ms (%.2f solves), other %.0f ms; factorisations %.1f\n",
                fwd / steps * 1e3, double(its) / steps, fwd / std::max(1, its) * 1e3, lin / steps * 1e3, double(lins) / steps,
                lin / std::max(1, lins) * 1e3, qp / steps * 1e3, double(solves) / steps, (wall - fwd - lin - qp) / steps * 1e3,
                double(facs) / steps);
  }
  double da = 0;
  for (std::size_t i = 0; i < acts[0].size() && i < acts[1].size(); ++i)
    for (std::size_t k = 0; k < acts[0][i].size(); ++k) da = std::max(da, std::abs(acts[0][i][k] - acts[1][i][k]));
  std::printf("box-QP, modified vs full Newton: max activation difference %.2g over %d steps (controller tolerance %.0e), "
              "mean RMS tracking error %.4f vs %.4f mm\n",
              da, steps, inverse::ControllerSettings{}.tolerance, meanErrs[0] * 1e3, meanErrs[1] * 1e3);
  return 0;
}
