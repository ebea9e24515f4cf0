// FE performance on the template tongue (Mooney-Rivlin, hard incompressibility, every bundle
// at activation 0.2, attachments held, h = 10 ms, backward Euler): assembly time, Newton
// iterations and factorisations per step, and wall time for 1 s of simulated motion against
// the 4 s target. The baseline measured in the same run is one full CHOLMOD factorisation of
// the tongue's step matrix.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>

#include <Eigen/CholmodSupport>

#include "bench/bench_clock.h"
#include "fem/component_builder.h"
#include "fem/fe_solver.h"
#include "fem/linear_solver.h"
#include "src/core/log.h"
#include "src/template/generator.h"

using namespace orosim;
using namespace orosim::fem;
using orosim::bench::Clock;
using orosim::bench::since;

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 1.0;
  const bool reuse = argc > 2 && std::string(argv[2]) == "reuse";
  if (std::getenv("OROSIM_DEBUG")) core::setLogLevel(core::LogLevel::Debug);  // every Newton iteration
  const tmpl::Template t = tmpl::generateTemplate(tmpl::TemplateParams{});
  core::FeComponentSpec spec = t.model.components.at(0);
  if (const char* k = std::getenv("STIFFENING")) spec.muscleMaterial.params["stiffening"] = std::atof(k);
  std::unique_ptr<FeModel> model = buildComponent(spec, t.tongue, Vec3(0, 0, -9.81), "template");
  SolverSettings ss;
  ss.reuseFactorization = reuse;
  FeSolver solver(*model, ss);
  solver.fixNodes(attachedNodes(t.model, "tongue", t.tongue));
  model->setActivations(std::vector<double>(model->bundles().size(), 0.2));
  std::printf("template tongue: %d nodes, %zu elements, %zu free DOF, %zu bundles\n", model->numNodes(),
              t.tongue.numCells(), solver.freeDofs().size(), model->bundles().size());

  // Baselines: assembly of force + tangent, and one full factorisation of the step matrix.
  Vector f;
  SparseMatrix K = model->pattern();
  const Vector x0 = model->restPositions();
  auto t0 = Clock::now();
  const int na = 20;
  for (int i = 0; i < na; ++i) model->assemble(x0, &f, &K);
  const double assembly = since(t0) / na;
  t0 = Clock::now();
  for (int i = 0; i < na; ++i) model->assemble(x0, &f, nullptr);
  const double forceOnly = since(t0) / na;
  SparseMatrix A = K + model->massMatrix() * 1e4;
  std::vector<Eigen::Triplet<double>> trip;
  std::vector<int> idx(model->numDofs(), -1);
  for (std::size_t i = 0; i < solver.freeDofs().size(); ++i) idx[solver.freeDofs()[i]] = static_cast<int>(i);
  for (int c = 0; c < A.outerSize(); ++c)
    for (SparseMatrix::InnerIterator it(A, c); it; ++it)
      if (idx[it.row()] >= 0 && idx[it.col()] >= 0) trip.emplace_back(idx[it.row()], idx[it.col()], it.value());
  SparseMatrix Aff(static_cast<int>(solver.freeDofs().size()), static_cast<int>(solver.freeDofs().size()));
  Aff.setFromTriplets(trip.begin(), trip.end());
  LinearSolver lin;
  lin.factorize(Aff);
  t0 = Clock::now();
  const int nf = 20;
  for (int i = 0; i < nf; ++i) lin.factorize(Aff);
  const double factor = since(t0) / nf;
  std::printf("baseline: assembly (force + tangent) %.2f ms, force only %.2f ms, factorisation %.2f ms (nnz %ld)\n",
              1e3 * assembly, 1e3 * forceOnly, 1e3 * factor, static_cast<long>(Aff.nonZeros()));
  {
    // The alternatives for this size, numeric factorisation only (pattern analysed once), and
    // back-solves: one right-hand side, and 27 (the exciters of the inverse's H) at once or
    // one by one.
    Eigen::CholmodSimplicialLLT<SparseMatrix, Eigen::Lower> simp;
    simp.analyzePattern(Aff);
    t0 = Clock::now();
    for (int i = 0; i < nf; ++i) simp.factorize(Aff);
    const double simplicial = since(t0) / nf;
    const Eigen::MatrixXd B = Eigen::MatrixXd::Random(Aff.rows(), 27);
    t0 = Clock::now();
    Eigen::MatrixXd X = lin.solve(B);
    const double block = since(t0);
    t0 = Clock::now();
    for (int c = 0; c < B.cols(); ++c) X.col(c) = lin.solve(Eigen::VectorXd(B.col(c)));
    const double single = since(t0);
    std::printf("          simplicial CHOLMOD factorisation %.2f ms (%.2f x supernodal); solve with 27 right-hand sides %.2f ms "
                "at once, %.2f ms one by one\n",
                1e3 * simplicial, simplicial / factor, 1e3 * block, 1e3 * single);
  }

  // The run.
  const double h = 0.01;
  const int steps = static_cast<int>(seconds / h + 0.5);
  int newton = 0, facts = 0, aug = 0, retries = 0;
  const long assembliesBefore = model->assemblyCount();
  const double assemblyBefore = model->assemblySeconds();
  t0 = Clock::now();
  const std::clock_t c0 = std::clock();  // process CPU time: steadier than wall on a shared machine
  for (int i = 0; i < steps; ++i) {
    const SolveStats st = solver.step(h);
    newton += st.newtonIterations;
    facts += st.factorizations;
    aug += st.augmentedIterations;
    retries += st.retries;
  }
  const double wall = since(t0);
  const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  const double target = 4.0 * seconds;
  std::printf("%d steps of %.0f ms%s: %.2f Newton iterations, %.2f factorisations, %.2f multiplier updates per step, %d retries\n",
              steps, 1e3 * h, reuse ? " (factor reuse)" : "", double(newton) / steps, double(facts) / steps,
              double(aug) / steps, retries);
  std::printf("wall %.2f s for %.2f s of motion: %.2f x the 4 s-per-second target (%.1f factorisation-equivalents per step)\n",
              wall, seconds, wall / target, wall / steps / factor);
  const double tf = solver.linearSolver().factorizationSeconds(), ta = model->assemblySeconds() - assemblyBefore;
  std::printf("cpu %.2f s for %.2f s of motion: %.2f x the target\n", cpu, seconds, cpu / target);
  std::printf("time split: factorisations %.0f %% (%.1f ms each), %ld assemblies %.0f %% (%.1f per step), other %.0f %%\n",
              100 * tf / wall, 1e3 * tf / std::max(facts, 1), model->assemblyCount() - assembliesBefore, 100 * ta / wall,
              double(model->assemblyCount() - assembliesBefore) / steps, 100 * (1 - (tf + ta) / wall));
  return 0;
}
