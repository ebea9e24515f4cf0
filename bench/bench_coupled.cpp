// Coupled tongue + jaw + hyoid performance (issue target: 1 s of motion at h = 10 ms with all
// exciters at 0.1 in under 5 s wall on one core; moonshot real time): wall time, Newton
// iterations and factorisations per step, and the shares of FE assembly, factorisation and
// the rest (Simbody forces and their finite-difference linearisation, the Schur complement,
// back-solves), for full Newton and the default modified Newton side by side. Baseline
// measured in the same run: one CHOLMOD factorisation of the step matrix (the unit every
// full Newton iteration pays).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/bench_clock.h"
#include "src/core/model_loader.h"
#include "src/model/coupled_model.h"

using namespace orosim;
using orosim::bench::Clock;
using orosim::bench::since;

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 1.0;
  const std::string path = argc > 2 ? argv[2] : std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json";
  const double level = std::getenv("LEVEL") ? std::atof(std::getenv("LEVEL")) : 0.1;
  const core::LoadedModel L = core::loadModel(path);
  const double h = 0.01;
  const int steps = static_cast<int>(seconds / h + 0.5);
  // Full Newton (a factorisation every iteration) and the default modified Newton (the
  // factorisation kept within a step while each iteration reduces the residual 4x), same run.
  double wallFull = 0;
  for (const bool reuse : {false, true}) {
    model::CoupledOptions o;
    o.solver.reuseFactorization = reuse;
    model::CoupledModel m(L, o);
    m.initialize();
    const std::vector<double> a(m.exciters().size(), level);
    // Warm-up step (symbolic analysis), then the timed run.
    m.step(h, a);
    const double asm0 = m.tongue().assemblySeconds(), fac0 = m.solver().linearSolver().factorizationSeconds();
    const int nf0 = m.solver().linearSolver().factorizations();
    long its = 0, facs = 0, augs = 0;
    const auto t0 = Clock::now();
    for (int i = 0; i < steps; ++i) {
      const model::StepStats s = m.step(h, a);
      its += s.newtonIterations;
      facs += s.factorizations;
      augs += s.augmentedIterations;
    }
    const double wall = since(t0);
    if (!reuse) wallFull = wall;
    const double assembly = m.tongue().assemblySeconds() - asm0;
    const double factor = m.solver().linearSolver().factorizationSeconds() - fac0;
    const int nf = m.solver().linearSolver().factorizations() - nf0;
    const double oneFactor = nf > 0 ? factor / nf : 0;
    if (!reuse)
      std::printf("coupled model: %d FE nodes, %d body mobilities, %zu exciters at %.2f, h = %.3f s, %d steps\n",
                  m.tongue().numNodes(), m.state().getNU(), m.exciters().size(), level, h, steps);
    std::printf("%s:\n", reuse ? "modified Newton (default)" : "full Newton");
    std::printf("  baseline: one factorisation of the step matrix %.2f ms\n", oneFactor * 1e3);
    std::printf("  per step: %.2f Newton iterations, %.2f factorisations, %.2f multiplier updates, %.1f ms wall (= %.1f factorisations)\n",
                double(its) / steps, double(facs) / steps, double(augs) / steps, wall / steps * 1e3,
                oneFactor > 0 ? wall / steps / oneFactor : 0);
    std::printf("  shares: FE assembly %.0f %%, factorisation %.0f %%, rest (Simbody, FD linearisation, Schur, solves) %.0f %%\n",
                100 * assembly / wall, 100 * factor / wall, 100 * (wall - assembly - factor) / wall);
    std::printf("  %.2f s of motion in %.2f s wall: %.2f s per simulated s; target 5 s: ratio %.2f (moonshot real time: %.1f)\n",
                seconds, wall, wall / seconds, wall / seconds / 5.0, wall / seconds);
    if (reuse) std::printf("modified Newton / full Newton wall time: %.2f\n", wall / wallFull);
  }
  return 0;
}
