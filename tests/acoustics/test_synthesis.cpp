// Speech synthesis on the non-uniform time-domain grid against the frequency domain: the
// response to a flow pulse resonates at the chain-matrix formants with walls and radiation,
// and the formants measured by LPC on synthesised vowels (two-mass glottis) match the
// transfer-function formants with the same losses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "acoustics/lpc.h"
#include "acoustics/time_domain.h"
#include "acoustics/tube.h"
#include "src/core/error.h"
#include "tests/acoustics/acoustics_test_util.h"

using namespace orosim;
using namespace orosim::acoustics;
using orosim::acoustics::test_util::uniformTube;

namespace {

SpeechOptions speechOptions() {
  SpeechOptions o;
  o.lossRate = 100;
  o.yieldingWalls = true;
  o.radiation = true;
  return o;
}

// Relative errors of the LPC formants of a synthesised vowel against formants() of the same
// tube with the same losses: F1..F3. The source is a Rosenberg flow at 120 Hz (the transfer
// function is U_lips / U_glottis for a flow source, so this is its exact time-domain
// counterpart) or the two-mass glottis. LPC with Praat's procedure and the ceiling that
// holds five formants of a tube of that length.
std::vector<double> tdVsFd(const AreaFunction& a, const std::string& name, bool glottis = false) {
  const SpeechOptions o = speechOptions();
  const SpeechResult r = glottis ? synthesizeVoiced(a, GlottisParams{}, 0.5, o)
                                 : synthesizeFromFlow(a, [](double t) { return rosenbergFlow(t, 120.0); }, 0.5, o);
  BurgOptions bo;
  bo.ceiling = formantCeiling(a.totalLength());
  const std::vector<FormantFrame> frames = formantsBurg(r.pressure, r.sampleRate, bo);
  const std::vector<Formant> F = formants(a, o.tubeOptions(), 150, 5000, 2.0);
  std::vector<double> err;
  for (int i = 0; i < 3; ++i) {
    const double lpc = meanFormant(frames, i, 0.15, 0.45);
    err.push_back(lpc / F.at(i).frequency - 1);
    if (std::getenv("OROSIM_PRINT"))
      std::printf("%s (%s) F%d: transfer function %.1f Hz, LPC of the audio %.1f Hz (%+.2f %%)\n", name.c_str(),
                  glottis ? "two-mass glottis" : "Rosenberg 120 Hz", i + 1, F[i].frequency, lpc, 100 * err.back());
  }
  return err;
}

void expectWithin(const std::vector<double>& err, const std::string& name) {
  EXPECT_LT(std::abs(err[0]), 0.08) << name << " F1";
  EXPECT_LT(std::abs(err[1]), 0.03) << name << " F2";
  EXPECT_LT(std::abs(err[2]), 0.03) << name << " F3";
}

std::map<std::string, AreaFunction> storyVowels() {
  std::map<std::string, AreaFunction> out;
  const std::filesystem::path csv =
      std::filesystem::path(OROSIM_SOURCE_DIR) / "../shared/reference/acoustics/story1996-area-functions.csv";
  std::ifstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("vowel", 0) == 0) continue;
    std::stringstream ss(line);
    std::string name, n, seg, f1, f2, f3, areas;
    for (std::string* f : {&name, &n, &seg, &f1, &f2, &f3}) std::getline(ss, *f, ',');
    std::getline(ss, areas);
    AreaFunction a;
    std::stringstream as(areas);
    double v;
    while (as >> v) {
      a.area.push_back(std::max(v, 0.01) * 1e-4);  // cm^2 -> m^2, floor 0.01 cm^2
      a.length.push_back(std::stod(seg) * 1e-2);
    }
    out[name] = a;
  }
  return out;
}

using orosim::acoustics::test_util::peaks;

}  // namespace

TEST(Synthesis, PulseResponseOnNonUniformCellsHasTheChainMatrixResonancesWithWalls) {
  // Sections of unequal lengths (some split into several cells), yielding walls and the lip
  // load; a Gaussian flow pulse; |U_lips / U_g| from the decimated output.
  AreaFunction a;
  a.area = {2e-4, 0.8e-4, 1.5e-4, 4e-4, 6e-4, 3e-4};
  a.length = {0.02, 0.035, 0.012, 0.04, 0.05, 0.018};
  const double sigma = 1e-4, t0 = 6 * sigma;
  auto pulse = [&](double t) { return 1e-6 * std::exp(-0.5 * std::pow((t - t0) / sigma, 2)); };
  SpeechOptions o = speechOptions();
  o.lossRate = 200;
  const SpeechResult r = synthesizeFromFlow(a, pulse, 0.2, o);
  EXPECT_LE(o.soundSpeed / r.internalRate, 0.9 * 0.012 / std::ceil(0.012 / o.maxCellLength) + 1e-12);
  std::vector<double> f;
  for (double x = 150; x <= 4500; x += 2) f.push_back(x);
  std::vector<double> m = magnitudeSpectrum(r.lipFlow, r.sampleRate, f);
  for (std::size_t i = 0; i < f.size(); ++i) m[i] /= std::exp(-0.5 * std::pow(2 * M_PI * f[i] * sigma, 2));
  const std::vector<double> pk = peaks(f, m);
  const std::vector<Formant> F = formants(a, o.tubeOptions(), 150, 4500);
  ASSERT_GE(pk.size(), 3u);
  ASSERT_GE(F.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(pk[i] / F[i].frequency, 1.0, 0.01) << "F" << i + 1;
}

TEST(Synthesis, VoicedUniformTubeFormantsMatchTheTransferFunction) {
  expectWithin(tdVsFd(uniformTube(3e-4, 0.175, 35), "uniform"), "uniform");
}

TEST(Synthesis, VoicedTwoTubeFormantsMatchTheTransferFunction) {
  AreaFunction a;  // /a/-like: narrow pharynx, wide mouth
  a.area.assign(9, 1.0e-4);
  a.area.insert(a.area.end(), 8, 6.0e-4);
  a.length.assign(17, 0.01);
  expectWithin(tdVsFd(a, "two-tube"), "two-tube");
}

TEST(Synthesis, VoicedStoryVowelsMatchTheTransferFunction) {
  const auto v = storyVowels();
  if (v.empty()) GTEST_SKIP() << "reference area functions not present";
  for (const char* name : {"AA", "IY"}) expectWithin(tdVsFd(v.at(name), name), name);
}

TEST(Synthesis, GlottisDrivenVowelsKeepTheirFormants) {
  // With the two-mass glottis the tract is closed only part of each cycle: the open glottis
  // raises and damps F1 (source-tract interaction, absent from the closed-end transfer
  // function), measured here at +8 % (uniform) and +13 % (two-tube); F2 and F3 stay within 3 %.
  AreaFunction two;
  two.area.assign(9, 1.0e-4);
  two.area.insert(two.area.end(), 8, 6.0e-4);
  two.length.assign(17, 0.01);
  for (const auto& [name, a] : {std::pair<std::string, AreaFunction>{"uniform", uniformTube(3e-4, 0.175, 35)}, {"two-tube", two}}) {
    const std::vector<double> err = tdVsFd(a, name, true);
    EXPECT_GT(err[0], 0.0) << name;  // raised, never lowered
    EXPECT_LT(err[0], 0.15) << name;
    EXPECT_LT(std::abs(err[1]), 0.03) << name;
    EXPECT_LT(std::abs(err[2]), 0.03) << name;
  }
}

TEST(Synthesis, MovingTractFollowsTheInterpolatedShape) {
  // /a/-like to /i/-like (two tubes, fixed section lengths) over 0.4 s, held after: the LPC
  // F2 at the start and the end matches the transfer function of the shape there, and rises.
  AreaFunction aa, ii;
  aa.length.assign(17, 0.01);
  ii.length = aa.length;
  for (int i = 0; i < 17; ++i) {
    aa.area.push_back(i < 9 ? 1.0e-4 : 6.0e-4);
    ii.area.push_back(i < 9 ? 6.0e-4 : 0.6e-4);
  }
  const TractShape shape({0.2, 0.6}, {aa, ii});
  const SpeechOptions o = speechOptions();
  const SpeechResult r = synthesizeFromFlow(shape, [](double t) { return rosenbergFlow(t, 120.0); }, 0.8, o);
  BurgOptions bo;
  bo.ceiling = formantCeiling(0.17);
  const std::vector<FormantFrame> frames = formantsBurg(r.pressure, r.sampleRate, bo);
  const double f2a = meanFormant(frames, 1, 0.1, 0.18), f2i = meanFormant(frames, 1, 0.65, 0.75);
  const double fa = formants(aa, o.tubeOptions())[1].frequency, fi = formants(ii, o.tubeOptions())[1].frequency;
  EXPECT_NEAR(f2a / fa, 1.0, 0.03);
  EXPECT_NEAR(f2i / fi, 1.0, 0.03);
  EXPECT_GT(f2i, 1.3 * f2a);
  // Interpolation: half way the shape is the mean.
  EXPECT_DOUBLE_EQ(shape.at(0.4).area[0], 0.5 * (aa.area[0] + ii.area[0]));
  EXPECT_DOUBLE_EQ(shape.at(5.0).area[16], ii.area[16]);
}

TEST(Synthesis, BadShapesAreInputErrors) {
  AreaFunction a = uniformTube(3e-4, 0.17, 10), b = uniformTube(3e-4, 0.17, 11);
  EXPECT_THROW(TractShape({0.0, 0.1}, {a, b}), InputError);  // section counts differ
  EXPECT_THROW(TractShape({0.1, 0.1}, {a, a}), InputError);  // times not increasing
  a.area[2] = -1;
  EXPECT_THROW(TractShape{a}, InputError);
}
