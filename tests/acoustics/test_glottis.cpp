// Two-mass glottis (Ishizaka & Flanagan 1972) coupled to the time-domain tract: it
// self-oscillates at a speech-like f0 that is stable over time, stops when the lungs stop,
// stays finite over 2 s, and its f0 rises with the tension parameter Q.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "acoustics/glottis.h"
#include "acoustics/time_domain.h"
#include "src/core/error.h"
#include "tests/acoustics/acoustics_test_util.h"

using namespace orosim;
using namespace orosim::acoustics;
using orosim::acoustics::test_util::autocorrelationF0;
using orosim::acoustics::test_util::rms;
using orosim::acoustics::test_util::uniformTube;

namespace {
SpeechOptions lossy() {
  SpeechOptions o;
  o.lossRate = 100;
  o.yieldingWalls = true;
  return o;
}
}  // namespace

TEST(Glottis, DefaultTensionOscillatesAtAStableSpeechF0AndStaysFiniteFor2s) {
  const SpeechResult r = synthesizeVoiced(uniformTube(3e-4, 0.175, 35), GlottisParams{}, 2.0, lossy());
  ASSERT_EQ(r.glottalFlow.size(), 88200u);
  double peak = 0;
  for (std::size_t i = 0; i < r.pressure.size(); ++i) {
    ASSERT_TRUE(std::isfinite(r.pressure[i]) && std::isfinite(r.glottalFlow[i])) << "sample " << i;
    peak = std::max(peak, std::abs(r.glottalFlow[i]));
  }
  EXPECT_LT(peak, 2e-3);  // below 2 l/s: a physiological flow, no blow-up
  const double fs = r.sampleRate;
  const double f0a = autocorrelationF0(r.glottalFlow, fs, std::size_t(1.0 * fs), std::size_t(1.5 * fs));
  const double f0b = autocorrelationF0(r.glottalFlow, fs, std::size_t(1.5 * fs), std::size_t(2.0 * fs));
  EXPECT_GT(f0b, 80.0);
  EXPECT_LT(f0b, 150.0);
  EXPECT_NEAR(f0a / f0b, 1.0, 0.01);  // the oscillation has settled
  // The flow pulses: the glottis closes (or nearly) each cycle and opens to tenths of l/s.
  double fmin = 1e9, fmax = -1e9;
  for (std::size_t i = std::size_t(1.5 * fs); i < r.glottalFlow.size(); ++i) {
    fmin = std::min(fmin, r.glottalFlow[i]);
    fmax = std::max(fmax, r.glottalFlow[i]);
  }
  EXPECT_GT(fmax, 1e-4);
  EXPECT_LT(fmin, 0.3 * fmax);
  if (std::getenv("OROSIM_PRINT"))
    std::printf("glottis default Q=%.2f: f0 %.2f / %.2f Hz, flow %.3g..%.3g m^3/s, internal rate %.0f Hz, %d cells\n", GlottisParams{}.tension, f0a, f0b, fmin,
                fmax, r.internalRate, r.cells);
}

TEST(Glottis, OscillationStopsWhenTheSubglottalPressureIsRemoved) {
  // 800 Pa for 0.3 s, then released to 0 over 10 ms.
  auto ps = [](double t) {
    if (t < 0.01) return 400 * (1 - std::cos(M_PI * t / 0.01));
    if (t < 0.3) return 800.0;
    if (t < 0.31) return 400 * (1 + std::cos(M_PI * (t - 0.3) / 0.01));
    return 0.0;
  };
  const SpeechResult r = synthesizeVoiced(uniformTube(3e-4, 0.175, 35), GlottisParams{}, 0.6, lossy(), ps);
  const double fs = r.sampleRate;
  const double voiced = rms(r.glottalFlow, std::size_t(0.2 * fs), std::size_t(0.3 * fs));
  const double after = rms(r.glottalFlow, std::size_t(0.55 * fs), std::size_t(0.6 * fs));
  double meanAfter = 0;
  for (std::size_t i = std::size_t(0.55 * fs); i < r.glottalFlow.size(); ++i) meanAfter += r.glottalFlow[i];
  meanAfter /= double(r.glottalFlow.size() - std::size_t(0.55 * fs));
  EXPECT_GT(voiced, 3e-5);
  EXPECT_LT(after, 1e-3 * voiced);
  EXPECT_LT(std::abs(meanAfter), 1e-3 * voiced);  // no flow without a pressure drop
}

TEST(Glottis, F0RisesWithTension) {
  double prev = 0;
  for (double Q : {0.6, 0.75, 1.0, 1.3, 1.6, 2.0}) {
    GlottisParams g;
    g.tension = Q;
    const SpeechResult r = synthesizeVoiced(uniformTube(3e-4, 0.175, 35), g, 0.5, lossy());
    const double f0 = autocorrelationF0(r.glottalFlow, r.sampleRate, std::size_t(0.3 * r.sampleRate), r.glottalFlow.size(),
                                        50, 800);
    EXPECT_GT(f0, prev * 1.05) << "Q = " << Q;
    prev = f0;
    if (std::getenv("OROSIM_PRINT")) std::printf("glottis Q=%.2f: f0 %.1f Hz\n", Q, f0);
  }
}

TEST(Glottis, BadParametersAreInputErrors) {
  GlottisParams g;
  g.tension = 0;
  EXPECT_THROW(TwoMassGlottis{g}, InputError);
  g = {};
  g.m1 = -1;
  EXPECT_THROW(TwoMassGlottis{g}, InputError);
}
