// Non-rigid CPD on 5000 x 5000 points on one core (the template mandible's vertices, mm:
// centroids a farthest-point sample, data another sample under a smooth warp with 10 %
// outliers), against two baselines measured in the same run: one dense E-step (every one of
// the 25 M Gaussian terms) and rigid CPD on the same points. Target: non-rigid under 5 s.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "bench/bench_clock.h"
#include "registration/cpd.h"
#include "src/core/io_surface.h"

using namespace orosim;
using namespace orosim::registration;
using orosim::bench::Clock;
using orosim::bench::since;

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 5000;
  const PointSet V = toPointSet(core::readSurface(std::string(OROSIM_SOURCE_DIR) + "/data/template/mandible.obj").vertices);
  const PointSet Y = selectRows(V, farthestPointSample(V, n));
  // Data: the odd-numbered points of a farthest-point sample twice as large (another sampling
  // of the same surface), a smooth warp (a few mm), 10 % outliers in the bounding box.
  const std::vector<int> fps = farthestPointSample(V, 2 * n);
  std::vector<int> odd;
  for (std::size_t i = 1; i < fps.size() && odd.size() < static_cast<std::size_t>(0.9 * n); i += 2) odd.push_back(fps[i]);
  PointSet X = selectRows(V, odd);
  const Eigen::RowVector3d c = X.colwise().mean();
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const Eigen::RowVector3d p = X.row(i) - c;
    X.row(i) += Eigen::RowVector3d(3 * std::sin(p.y() / 30), 2 * std::cos(p.x() / 25), 2.5 * std::sin(p.z() / 20));
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  const Eigen::RowVector3d lo = X.colwise().minCoeff(), hi = X.colwise().maxCoeff();
  const Eigen::Index inl = X.rows(), outl = n - inl;
  X.conservativeResize(n, 3);
  for (Eigen::Index i = inl; i < inl + outl; ++i)
    for (int d = 0; d < 3; ++d) X(i, d) = lo[d] + u(rng) * (hi[d] - lo[d]);
  std::printf("points: %ld data (%ld outliers) x %ld centroids\n", static_cast<long>(X.rows()), static_cast<long>(outl),
              static_cast<long>(Y.rows()));

  // Baseline 1: one dense E-step at the initial variance, in normalised units.
  const Normalisation nz = Normalisation::of(Y);
  const PointSet Xn = nz.apply(X), Yn = nz.apply(Y);
  auto t0 = Clock::now();
  const EStep e = cpdEStep(Xn, Yn, 1.0, 0.1, 0.0);
  const double tE = since(t0);
  std::printf("baseline dense E-step (%.0f M Gaussian terms): %.3f s (%.2f ns a term), Np %.1f\n", e.pairs / 1e6, tE,
              tE / e.pairs * 1e9, e.Np);

  t0 = Clock::now();
  const RigidResult rr = cpdRigid(X, Y);
  const double tR = since(t0);
  std::printf("baseline rigid CPD: %.3f s, %d iterations (%s), sigma %.3f mm\n", tR, rr.stats.iterations,
              rr.stats.stop.c_str(), std::sqrt(rr.stats.sigma2));

  NonRigidOptions o;
  t0 = Clock::now();
  const NonRigidResult nr = cpdNonRigid(X, Y, o);
  const double tN = since(t0);
  std::printf("non-rigid CPD (beta %.1f, lambda %.1f, w %.2f): %.3f s, %d iterations (%s), rank %d (trace residual "
              "%.1e), sigma %.3f mm\n",
              o.beta, o.lambda, o.w, tN, nr.stats.iterations, nr.stats.stop.c_str(), nr.rank, nr.lowRankTraceResidual,
              std::sqrt(nr.stats.sigma2));
  std::printf("non-rigid / dense E-step = %.1f, non-rigid / rigid = %.2f, non-rigid / 5 s target = %.2f\n", tN / tE,
              tN / tR, tN / 5.0);
  return 0;
}
