// Formants from sound: Burg LPC recovers known resonances, and agrees with Praat's
// "To Formant (burg)" on the same WAV where praat_nogui is installed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "acoustics/lpc.h"
#include "acoustics/resample.h"
#include "acoustics/time_domain.h"
#include "src/core/wav.h"
#include "tests/acoustics/acoustics_test_util.h"

using namespace orosim;
using namespace orosim::acoustics;

namespace {

// Cascade of two-pole digital resonators (F, B in Hz) at fs driven by x.
std::vector<double> allPole(const std::vector<double>& x, double fs, const std::vector<std::pair<double, double>>& res) {
  std::vector<double> y = x;
  for (const auto& [F, B] : res) {
    const double r = std::exp(-M_PI * B / fs), c1 = 2 * r * std::cos(2 * M_PI * F / fs), c2 = -r * r;
    double y1 = 0, y2 = 0;
    for (double& v : y) {
      const double out = v + c1 * y1 + c2 * y2;
      y2 = y1;
      y1 = out;
      v = out;
    }
  }
  return y;
}

}  // namespace

TEST(Lpc, BurgRecoversAnAutoregressiveProcess) {
  // x[n] = 1.6 x[n-1] - 0.95 x[n-2] + 0.3 x[n-3] - 0.2 x[n-4] + e[n]  (stable; a = -coefficients)
  const std::vector<double> a = {-1.6, 0.95, -0.3, 0.2};
  std::mt19937 gen(7);
  std::normal_distribution<double> noise(0, 1);
  std::vector<double> x(20000, 0.0);
  for (std::size_t n = 4; n < x.size(); ++n) x[n] = -a[0] * x[n - 1] - a[1] * x[n - 2] - a[2] * x[n - 3] - a[3] * x[n - 4] + noise(gen);
  double err = 0;
  const std::vector<double> est = burg(x, 4, &err);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(est[k], a[k], 0.03) << "a" << k + 1;
  EXPECT_NEAR(err, 1.0, 0.05);  // the innovation variance
}

TEST(Lpc, ResamplingKeepsTheBandAndRemovesWhatIsAbove) {
  // 1 kHz passes 44.1 -> 11 kHz unchanged in amplitude; 7 kHz (above 5.5 kHz) is removed.
  const double fs = 44100;
  std::vector<double> lo(22050), hi(22050);
  for (std::size_t i = 0; i < lo.size(); ++i) {
    lo[i] = std::sin(2 * M_PI * 1000 * i / fs);
    hi[i] = std::sin(2 * M_PI * 7000 * i / fs);
  }
  const std::vector<double> l = resample(lo, fs, 11000), h = resample(hi, fs, 11000);
  const std::size_t a = 1000, b = l.size() - 1000;
  EXPECT_NEAR(test_util::rms(l, a, b), std::sqrt(0.5), 1e-3);
  EXPECT_LT(test_util::rms(h, a, b), 1e-3);
  double maxErr = 0;  // and the 1 kHz samples land at the right times
  for (std::size_t i = a; i < b; ++i) maxErr = std::max(maxErr, std::abs(l[i] - std::sin(2 * M_PI * 1000 * i / 11000.0)));
  EXPECT_LT(maxErr, 1e-3);
  // Integer decimation: the same for the synthesis filter (x3).
  const std::vector<double> d = decimate(lo, 3, decimationFilter(3));
  maxErr = 0;
  for (std::size_t i = 500; i + 500 < d.size(); ++i) maxErr = std::max(maxErr, std::abs(d[i] - std::sin(2 * M_PI * 1000 * 3 * i / fs)));
  EXPECT_LT(maxErr, 1e-3);
}

TEST(Lpc, FormantsOfAnAllPoleProcessAreItsPoles) {
  // White noise through five resonators at the analysis rate (11 kHz), the excitation
  // de-emphasised by 1 / (1 - alpha z^-1) so that after the analysis' pre-emphasis from
  // 50 Hz the frames are exactly the all-pole process: Praat's default procedure must give
  // back the pole frequencies.
  const double fs = 11000, alpha = std::exp(-2 * M_PI * 50 / fs);
  const std::vector<std::pair<double, double>> res = {{610, 70}, {1380, 90}, {2450, 120}, {3350, 160}, {4300, 200}};
  std::mt19937 gen(11);
  std::normal_distribution<double> noise(0, 1);
  std::vector<double> src(static_cast<std::size_t>(3.0 * fs));
  double prev = 0;
  for (double& v : src) prev = v = noise(gen) + alpha * prev;
  const std::vector<double> x = allPole(src, fs, res);
  const std::vector<FormantFrame> frames = formantsBurg(x, fs);
  ASSERT_GT(frames.size(), 290u);
  for (int i = 0; i < 5; ++i) {
    const double f = meanFormant(frames, i, 0.0, 3.0);
    EXPECT_NEAR(f / res[i].first, 1.0, 0.01) << "F" << i + 1 << " = " << f;
    if (std::getenv("OROSIM_PRINT"))
      std::printf("all-pole F%d: %.1f Hz (pole %.0f, %+.2f %%)\n", i + 1, f, res[i].first, 100 * (f / res[i].first - 1));
  }
}

TEST(Lpc, FormantsOfResonatorsDrivenByAnImpulseTrainAreThePoles) {
  // Pulses at about 100 Hz with a 10 % random jitter of the period (so that over the frames
  // the harmonics do not sit still and bias F1 towards one of them: the LPC pitch bias),
  // de-emphasised as above, through the resonators, analysed with Praat's defaults.
  const double fs = 11000, alpha = std::exp(-2 * M_PI * 50 / fs);
  const std::vector<std::pair<double, double>> res = {{610, 70}, {1380, 90}, {2450, 120}, {3350, 160}, {4300, 200}};
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> jitter(0.9, 1.1);
  std::vector<double> src(static_cast<std::size_t>(3.0 * fs), 0.0);
  for (double t = 0.001; t < 3.0; t += 0.01 * jitter(gen)) src[static_cast<std::size_t>(t * fs)] = 1.0;
  double prev = 0;
  for (double& v : src) prev = v = v + alpha * prev;
  const std::vector<FormantFrame> frames = formantsBurg(allPole(src, fs, res), fs);
  for (int i = 0; i < 5; ++i) {
    const double f = meanFormant(frames, i, 0.0, 3.0);
    EXPECT_NEAR(f / res[i].first, 1.0, 0.01) << "F" << i + 1 << " = " << f;
    if (std::getenv("OROSIM_PRINT"))
      std::printf("pulse train F%d: %.1f Hz (pole %.0f, %+.2f %%)\n", i + 1, f, res[i].first, 100 * (f / res[i].first - 1));
  }
}

TEST(Lpc, AgreesWithPraatOnASynthesisedVowel) {
  const char* praat = "/usr/bin/praat_nogui";
  if (!std::filesystem::exists(praat)) {
    // Also look on PATH.
    if (std::system("command -v praat_nogui > /dev/null 2>&1") != 0) GTEST_SKIP() << "praat_nogui not installed";
    praat = "praat_nogui";
  }
  // A two-tube /a/-like tract voiced by the two-mass glottis, written as PCM16.
  AreaFunction a;
  a.area = {1.2e-4, 1.2e-4, 1.2e-4, 5e-4, 5e-4, 5e-4};
  a.length = {0.03, 0.03, 0.03, 0.0283, 0.0283, 0.0283};
  SpeechOptions o;
  o.lossRate = 100;
  o.yieldingWalls = true;
  const SpeechResult r = synthesizeVoiced(a, GlottisParams{}, 0.5, o);
  double peak = 0;
  for (double v : r.pressure) peak = std::max(peak, std::abs(v));
  core::Audio audio;
  audio.sampleRate = 44100;
  for (double v : r.pressure) audio.samples.push_back(static_cast<float>(0.8 * v / peak));
  const auto dir = std::filesystem::temp_directory_path() / "orosim_praat_test";
  std::filesystem::create_directories(dir);
  const std::string wav = (dir / "vowel.wav").string(), script = (dir / "formants.praat").string();
  core::writeWav(wav, audio);
  std::ofstream(script) << "form F\n  sentence file\nendform\n"
                           "s = Read from file: file$\n"
                           "f = To Formant (burg): 0, 5, 5500, 0.025, 50\n"
                           "for i to 3\n"
                           "  m = Get mean: i, 0.15, 0.35, \"hertz\"\n"
                           "  appendInfoLine: fixed$(m, 3)\n"
                           "endfor\n";
  const std::string cmd = std::string(praat) + " --run " + script + " " + wav + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ASSERT_EQ(pclose(p), 0) << out;
  std::istringstream in(out);
  std::vector<double> praatF;
  double v;
  while (in >> v) praatF.push_back(v);
  ASSERT_EQ(praatF.size(), 3u) << out;
  // Ours on the very samples Praat read, with Praat's automatic time step (25 % of 25 ms).
  const core::Audio back = core::readWav(wav);
  std::vector<double> x(back.samples.begin(), back.samples.end());
  BurgOptions bo;
  bo.timeStep = 0.25 * bo.windowLength;
  const std::vector<FormantFrame> frames = formantsBurg(x, back.sampleRate, bo);
  for (int i = 0; i < 3; ++i) {
    const double ours = meanFormant(frames, i, 0.15, 0.35);
    EXPECT_NEAR(ours / praatF[i], 1.0, 0.02) << "F" << i + 1 << ": ours " << ours << ", Praat " << praatF[i];
    if (std::getenv("OROSIM_PRINT")) std::printf("Praat F%d %.1f Hz, ours %.1f Hz (%+.2f %%)\n", i + 1, praatF[i], ours, 100 * (ours / praatF[i] - 1));
  }
  std::filesystem::remove_all(dir);
}
