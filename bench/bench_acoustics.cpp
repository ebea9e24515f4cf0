// Acoustics performance: 1 s of speech at 44.1 kHz (two-mass glottis, 48-section tract,
// yielding walls, lip radiation, band-limited decimation) against the 0.1 s target, and the
// transfer-function formants of one area function against the 1 ms target. The baselines
// measured in the same run: a bare leapfrog loop over the same grid (no glottis, walls,
// radiation or decimation), the floor any implementation of the scheme pays; and, for the
// formants, the direct 2 Hz scan of |H| with textbook chain matrices.
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "bench/bench_clock.h"
#include "acoustics/lpc.h"
#include "acoustics/time_domain.h"
#include "acoustics/tube.h"

using namespace orosim::acoustics;
using orosim::bench::Clock;
using orosim::bench::since;

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 1.0;
  // A smooth /a/-like tract, 48 sections of 3.65 mm (17.5 cm): narrow pharynx, wide mouth.
  AreaFunction a;
  const int n = 48;
  for (int i = 0; i < n; ++i) {
    const double x = (i + 0.5) / n;
    a.area.push_back(1e-4 * (0.8 + 5.5 / (1 + std::exp(-(x - 0.55) * 14))));
    a.length.push_back(0.175 / n);
  }
  SpeechOptions o;
  o.lossRate = 100;
  o.yieldingWalls = true;
  // Warm-up (page faults, filter design), then the run.
  synthesizeVoiced(a, GlottisParams{}, 0.05, o);
  auto t0 = Clock::now();
  const SpeechResult r = synthesizeVoiced(a, GlottisParams{}, seconds, o);
  const double synth = since(t0);
  const long steps = static_cast<long>(r.pressure.size()) * r.oversample;

  // Baseline: the bare scheme on the same cells and steps.
  std::vector<double> p(r.cells, 0.0), U(r.cells + 1, 0.0), cu(r.cells + 1, 0.3), cp(r.cells, 0.3);
  t0 = Clock::now();
  for (long s = 0; s < steps; ++s) {
    U[0] = std::sin(1e-3 * s);
    for (int j = 1; j < r.cells; ++j) U[j] += cu[j] * (p[j - 1] - p[j]);
    U[r.cells] = 0.5 * (U[r.cells] + p[r.cells - 1]);
    for (int i = 0; i < r.cells; ++i) p[i] += cp[i] * (U[i] - U[i + 1]);
  }
  const double base = since(t0);
  volatile double sink = p[r.cells / 2];
  (void)sink;

  // Formants of one area function (the CLI's options), and an LPC track of the audio.
  const TubeOptions to = o.tubeOptions();
  std::vector<Formant> F = formants(a, to);
  const int nf = 50;
  t0 = Clock::now();
  for (int i = 0; i < nf; ++i) F = formants(a, to);
  const double fmt = since(t0) / nf;
  // Reference in the same run: the direct way, |H| on a 2 Hz grid over 150-5000 Hz with
  // textbook chain matrices (complex cosh/sinh of the propagation constant, 2x2 products).
  auto textbook = [&](double f) {
    using cd = std::complex<double>;
    const double w = 2 * M_PI * f, rho = to.density, c = to.soundSpeed;
    cd K[2][2] = {{1, 0}, {0, 1}};
    for (std::size_t i = 0; i < a.area.size(); ++i) {
      const double A = a.area[i], l = a.length[i], S = 2 * std::sqrt(M_PI * A);
      const cd Z(rho * to.lossRate / A, w * rho / A);
      const cd Y = cd(0, w * A / (rho * c * c)) + S / cd(to.wallResistance, w * to.wallMass - to.wallStiffness / w);
      const cd g = std::sqrt(Z * Y), z0 = Z / g, ch = std::cosh(g * l), sh = std::sinh(g * l);
      const cd M[2][2] = {{ch, z0 * sh}, {sh / z0, ch}}, K0[2][2] = {{K[0][0], K[0][1]}, {K[1][0], K[1][1]}};
      for (int r = 0; r < 2; ++r)
        for (int q = 0; q < 2; ++q) K[r][q] = K0[r][0] * M[0][q] + K0[r][1] * M[1][q];
    }
    const double Al = a.area.back(), R = 128 * rho * c / (9 * M_PI * M_PI * Al), L = 8 * rho / (3 * M_PI * std::sqrt(M_PI * Al));
    const cd zr = R * cd(0, w * L) / (R + cd(0, w * L));
    return std::abs(1.0 / (K[1][0] * zr + K[1][1]));
  };
  t0 = Clock::now();
  double scanSink = 0;
  int scanPeaks = 0;
  double prev2 = 0, prev1 = 0;
  for (double f = 150; f <= 5000; f += 2) {
    const double m = textbook(f);
    if (prev1 > prev2 && prev1 > m) ++scanPeaks;
    prev2 = prev1;
    prev1 = m;
    scanSink += m;
  }
  const double scan = since(t0);
  volatile double sink2 = scanSink;
  (void)sink2;
  BurgOptions bo;
  bo.ceiling = formantCeiling(0.175);
  t0 = Clock::now();
  const std::vector<FormantFrame> track = formantsBurg(r.pressure, r.sampleRate, bo);
  const double lpc = since(t0);

  std::printf("tract: %d sections -> %d cells, internal rate %.0f Hz (x%d), %ld solver steps for %.2f s of audio\n", n, r.cells,
              r.internalRate, r.oversample, steps, seconds);
  std::printf("baseline: bare leapfrog loop over the grid %.1f ms (%.1f ns per cell-step)\n", 1e3 * base, 1e9 * base / (steps * r.cells));
  std::printf("synthesis (glottis, walls, radiation, decimation): %.1f ms = %.2f x baseline; target %.0f ms -> ratio %.2f\n",
              1e3 * synth, synth / base, 100 * seconds, synth / (0.1 * seconds));
  std::printf("transfer-function formants (%zu found, F1 %.0f F2 %.0f F3 %.0f Hz): %.3f ms; target 1 ms -> ratio %.2f\n", F.size(),
              F.size() > 0 ? F[0].frequency : 0, F.size() > 1 ? F[1].frequency : 0, F.size() > 2 ? F[2].frequency : 0, 1e3 * fmt, fmt / 1e-3);
  std::printf("reference: 2 Hz scan with textbook chain matrices (%d peaks, no refinement or bandwidths): %.3f ms -> formants() is "
              "%.1f x faster\n", scanPeaks, 1e3 * scan, scan / fmt);
  std::printf("LPC formant track of the audio (%zu frames): %.1f ms\n", track.size(), 1e3 * lpc);
  return 0;
}
