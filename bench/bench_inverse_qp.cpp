// Inverse QP solvers: the projected Newton box-QP against Ipopt (the baseline, measured in
// the same run) on random tracking problems of the controller's size (n = 26 exciters,
// m = 3000 tracked components, bounds active). Also times forming the QP from H, b, W.
// Usage: orosim_bench_inverse_qp [problems=40] [n=26] [m=3000]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "bench/bench_clock.h"
#include "inverse/box_qp.h"
#include "inverse/ipopt_qp.h"
#include "inverse/qp.h"

using namespace orosim::inverse;
using orosim::bench::Clock;
using orosim::bench::since;

int main(int argc, char** argv) {
  const int problems = argc > 1 ? std::atoi(argv[1]) : 40;
  const int n = argc > 2 ? std::atoi(argv[2]) : 26;
  const int m = argc > 3 ? std::atoi(argv[3]) : 3000;
  std::mt19937 rng(20240601);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);

  TrackingQpParams prm;
  prm.wa = 0.01;
  prm.wd = 1e-6;
  prm.h = 0.005;
  prm.normalisation = TrackingNormalisation::ResponseNorm;

  std::vector<BoxQp> qps;
  std::vector<Eigen::VectorXd> prev;
  double formTime = 0;
  for (int k = 0; k < problems; ++k) {
    Eigen::MatrixXd H(m, n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < m; ++i) H(i, j) = 1e-3 * N(rng);
    Eigen::VectorXd aTrue(n), aPrev(n), w(m);
    for (int j = 0; j < n; ++j) aTrue[j] = -0.6 + 2.2 * U(rng);
    for (int j = 0; j < n; ++j) aPrev[j] = std::min(1.0, std::max(0.0, aTrue[j] + 0.05 * N(rng)));
    Eigen::VectorXd b = H * aTrue;
    for (int i = 0; i < m; ++i) b[i] += 2e-4 * N(rng), w[i] = 0.5 + U(rng);
    const auto t0 = Clock::now();
    qps.push_back(formTrackingQp(H, b, w, aPrev, prm));
    formTime += since(t0);
    prev.push_back(aPrev);
  }

  IpoptQpSolver ipopt;
  ProjectedNewtonQpSolver box;
  ipopt.solve(qps[0]);  // warm-up
  box.solve(qps[0]);
  std::vector<Eigen::VectorXd> ai(problems), ab(problems);
  long itIpopt = 0, itCold = 0, itWarm = 0, itIpoptWarm = 0;
  double kktIpopt = 0, kktBox = 0;
  auto t0 = Clock::now();
  for (int k = 0; k < problems; ++k) {
    const QpResult r = ipopt.solve(qps[k]);
    ai[k] = r.a;
    itIpopt += r.iterations;
    kktIpopt = std::max(kktIpopt, r.kktResidual);
  }
  const double tIpopt = since(t0) / problems;
  t0 = Clock::now();
  for (int k = 0; k < problems; ++k) itIpoptWarm += ipopt.solve(qps[k], prev[k]).iterations;
  const double tIpoptWarm = since(t0) / problems;
  // Ipopt's default path-following (no Mehrotra predictor-corrector): the default before.
  IpoptQpOptions plainOptions;
  plainOptions.mehrotra = false;
  IpoptQpSolver ipoptPlain(plainOptions);
  ipoptPlain.solve(qps[0]);
  long itPlain = 0;
  double diffPlain = 0;
  t0 = Clock::now();
  for (int k = 0; k < problems; ++k) {
    const QpResult r = ipoptPlain.solve(qps[k]);
    itPlain += r.iterations;
    diffPlain = std::max(diffPlain, (r.a - ai[k]).lpNorm<Eigen::Infinity>());
  }
  const double tPlain = since(t0) / problems;
  t0 = Clock::now();
  for (int k = 0; k < problems; ++k) {
    const QpResult r = box.solve(qps[k]);
    ab[k] = r.a;
    itCold += r.iterations;
    kktBox = std::max(kktBox, r.kktResidual);
  }
  const double tCold = since(t0) / problems;
  t0 = Clock::now();
  for (int k = 0; k < problems; ++k) itWarm += box.solve(qps[k], prev[k]).iterations;
  const double tWarm = since(t0) / problems;

  double diff = 0;
  int active = 0;
  for (int k = 0; k < problems; ++k) {
    diff = std::max(diff, (ai[k] - ab[k]).cwiseAbs().maxCoeff());
    for (int j = 0; j < n; ++j) active += (ab[k][j] == 0.0 || ab[k][j] == 1.0);
  }
  std::printf("inverse QP: %d problems, n = %d, m = %d, %.1f of %d bounds active on average\n",
              problems, n, m, double(active) / problems, n);
  std::printf("  form QP (A = W H, A'A)     %9.1f us\n", 1e6 * formTime / problems);
  std::printf("  Ipopt (baseline), cold     %9.1f us  %5.1f iterations\n", 1e6 * tIpopt,
              double(itIpopt) / problems);
  std::printf("  Ipopt, start a_prev        %9.1f us  %5.1f iterations  ratio %.2f\n",
              1e6 * tIpoptWarm, double(itIpoptWarm) / problems, tIpoptWarm / tIpopt);
  std::printf("  Ipopt without Mehrotra     %9.1f us  %5.1f iterations  (Mehrotra / this: %.2f; answers differ by %.1e)\n",
              1e6 * tPlain, double(itPlain) / problems, tIpopt / tPlain, diffPlain);
  std::printf("  box-QP, cold (from 0)      %9.1f us  %5.1f iterations  ratio %.4f (%.0fx faster)\n",
              1e6 * tCold, double(itCold) / problems, tCold / tIpopt, tIpopt / tCold);
  std::printf("  box-QP, warm (from a_prev) %9.1f us  %5.1f iterations  ratio %.4f (%.0fx faster)\n",
              1e6 * tWarm, double(itWarm) / problems, tWarm / tIpopt, tIpopt / tWarm);
  std::printf("  max |a_ipopt - a_box| %.2e, max KKT residual: Ipopt %.2e, box-QP %.2e\n", diff,
              kktIpopt, kktBox);
  return 0;
}
