// Time-domain tube: its impulse response has the frequency-domain resonances, and a voiced
// source through it stays bounded and writes to WAV.
#include <gtest/gtest.h>

#include "tests/acoustics/acoustics_test_util.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "acoustics/time_domain.h"
#include "acoustics/tube.h"
#include "src/core/wav.h"

using namespace orosim;
using namespace orosim::acoustics;

namespace {
// Resonances: maxima that dominate +-60 Hz around them and lie within 30 dB of the
// strongest one (the truncation ripple lies far below).
using orosim::acoustics::test_util::peaks;

}  // namespace

TEST(TimeDomainTube, PulseResponseResonatesAtTheFrequencyDomainFormants) {
  // A two-tube /a/-like tract driven by a Gaussian flow pulse (band-limited, so that the
  // solver's high modes are not excited and aliased into the output); the response
  // spectrum divided by the pulse's is |H|, compared with the chain matrices with the same
  // losses and load.
  AreaFunction a;
  a.area = {1e-4, 1e-4, 5e-4, 5e-4};
  a.length = {0.045, 0.045, 0.04, 0.04};
  const double sigma = 1e-4, t0 = 6 * sigma;
  auto pulse = [&](double t) { return 1e-6 * std::exp(-0.5 * std::pow((t - t0) / sigma, 2)); };
  std::vector<double> f;
  for (double x = 150; x <= 4000; x += 2) f.push_back(x);
  for (bool radiation : {false, true}) {
    TimeDomainOptions o;
    o.radiation = radiation;
    o.viscousDamping = 200.0;  // the response decays within the window
    const TimeDomainResult r = simulateTube(a, pulse, 0.15, o);
    std::vector<double> m = magnitudeSpectrum(r.lipFlow, r.sampleRate, f);
    for (std::size_t i = 0; i < f.size(); ++i) m[i] /= std::exp(-0.5 * std::pow(2 * M_PI * f[i] * sigma, 2));
    const std::vector<double> pk = peaks(f, m);
    TubeOptions same;
    same.lossRate = o.viscousDamping;
    same.radiation = radiation;
    const std::vector<Formant> F = formants(a, same);
    ASSERT_GE(pk.size(), 3u);
    ASSERT_GE(F.size(), 3u);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(pk[i] / F[i].frequency, 1.0, 0.01) << "F" << i + 1 << " radiation " << radiation;
  }
}

TEST(TimeDomainTube, VoicedSourceStaysBoundedAndWritesWav) {
  AreaFunction a;
  a.area.assign(20, 3e-4);
  a.length.assign(20, 0.175 / 20);
  TimeDomainOptions o;
  o.viscousDamping = 30.0;
  const TimeDomainResult r = simulateTube(a, [](double t) { return rosenbergFlow(t, 110.0); }, 0.3, o);
  double peak = 0;
  for (double v : r.radiated) peak = std::max(peak, std::abs(v));
  EXPECT_GT(peak, 0.0);
  EXPECT_TRUE(std::isfinite(peak));
  // Periodic at f0: the radiated signal repeats after one glottal period once settled.
  const int T = static_cast<int>(std::round(r.sampleRate / 110.0));
  double diff = 0, norm = 0;
  for (std::size_t i = r.radiated.size() - 2 * T; i + T < r.radiated.size(); ++i) {
    diff += std::pow(r.radiated[i + T] - r.radiated[i], 2);
    norm += r.radiated[i] * r.radiated[i];
  }
  EXPECT_LT(std::sqrt(diff / norm), 0.05);
  core::Audio audio;
  audio.sampleRate = static_cast<int>(r.sampleRate);
  audio.channels = 1;
  for (double v : r.radiated) audio.samples.push_back(static_cast<float>(0.9 * v / peak));
  const auto path = std::filesystem::temp_directory_path() / "orosim_tube.wav";
  core::writeWav(path.string(), audio);
  EXPECT_EQ(core::readWav(path.string()).samples.size(), audio.samples.size());
  std::filesystem::remove(path);
}
