// Acoustics performance: 1 s of speech at 44.1 kHz (two-mass glottis, 48-section tract,
// yielding walls, lip radiation, band-limited decimation) against the 0.1 s target, and the
// transfer-function formants of one area function against the 1 ms target. The baseline
// measured in the same run is a bare leapfrog loop over the same grid (no glottis, walls,
// radiation or decimation): the floor any implementation of the scheme pays.
#include <chrono>
#include <cmath>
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
  std::printf("LPC formant track of the audio (%zu frames): %.1f ms\n", track.size(), 1e3 * lpc);
  return 0;
}
