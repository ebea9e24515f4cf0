// Tube acoustics: the uniform and two-tube resonances against their closed forms, losses and
// radiation, and the Story, Titze & Hoffman (1996) MRI vowel area functions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "acoustics/tube.h"
#include "src/core/error.h"

using namespace orosim;
using namespace orosim::acoustics;

namespace {
AreaFunction uniform(double A, double L, int n) {
  AreaFunction a;
  a.area.assign(n, A);
  a.length.assign(n, L / n);
  return a;
}
}  // namespace

TEST(Tube, LosslessUniformTubeIsOneOverCosine) {
  const AreaFunction a = uniform(3e-4, 0.175, 20);
  for (double f : {100.0, 733.0, 1900.0, 4100.0}) {
    const double k = 2 * M_PI * f / 350.0;
    EXPECT_NEAR(std::abs(transferFunction(a, f)), std::abs(1 / std::cos(k * 0.175)), 1e-9 * std::abs(1 / std::cos(k * 0.175)));
  }
  const std::vector<Formant> F = formants(a);
  ASSERT_GE(F.size(), 4u);
  // (2n - 1) c / 4L within 0.1 % (the check); the peak search resolves to 2e-3 Hz.
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(F[i].frequency / (500.0 * (2 * i + 1)), 1.0, 1e-3) << "F" << i + 1;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(F[i].frequency, 500.0 * (2 * i + 1), 0.01) << "F" << i + 1;
}

namespace {
// The textbook chain matrix of one section (Flanagan 1972), cosh and sinh of the complex
// propagation constant from std::exp, 2x2 complex products glottis to lips: the second
// method against which the tube's series-and-row-vector evaluation is checked.
std::complex<double> textbookTransfer(const AreaFunction& a, double f, const TubeOptions& o) {
  using cd = std::complex<double>;
  const double w = 2 * M_PI * f, rho = o.density, c = o.soundSpeed;
  cd K[2][2] = {{1, 0}, {0, 1}};
  for (std::size_t i = 0; i < a.area.size(); ++i) {
    const double A = a.area[i], l = a.length[i], S = 2 * std::sqrt(M_PI * A);
    cd Z(rho * o.lossRate / A, w * rho / A), Y(0, w * A / (rho * c * c));
    if (o.viscousLosses) Z += S / (A * A) * std::sqrt(w * rho * o.viscosity / 2);
    if (o.thermalLosses) Y += S * (o.heatRatio - 1) / (rho * c * c) * std::sqrt(w * o.thermalDiffusivity / 2);
    if (o.yieldingWalls) Y += S / cd(o.wallResistance, w * o.wallMass - o.wallStiffness / w);
    const cd g = std::sqrt(Z * Y), z0 = Z / g, ch = std::cosh(g * l), sh = std::sinh(g * l);
    const cd M[2][2] = {{ch, z0 * sh}, {sh / z0, ch}};
    cd R[2][2];
    for (int r = 0; r < 2; ++r)
      for (int q = 0; q < 2; ++q) R[r][q] = K[r][0] * M[0][q] + K[r][1] * M[1][q];
    for (int r = 0; r < 2; ++r)
      for (int q = 0; q < 2; ++q) K[r][q] = R[r][q];
  }
  cd zr = 0;
  if (o.radiation) {
    const double A = a.area.back(), R = 128 * rho * c / (9 * M_PI * M_PI * A), L = 8 * rho / (3 * M_PI * std::sqrt(M_PI * A));
    zr = R * cd(0, w * L) / (R + cd(0, w * L));
  }
  return 1.0 / (K[1][0] * zr + K[1][1]);
}
}  // namespace

TEST(Tube, FastChainProductEqualsTheTextbookChainMatrices) {
  // Short sections (series path), long ones (|u| > 4: the exponential path) and every loss.
  AreaFunction a;
  for (int i = 0; i < 44; ++i) {
    a.area.push_back(1e-4 * (0.3 + 5 * std::pow(std::sin(0.21 * i + 0.3), 2)));
    a.length.push_back(i == 20 ? 0.06 : 0.004);
  }
  TubeOptions all;
  all.viscousLosses = all.thermalLosses = all.yieldingWalls = all.radiation = true;
  all.lossRate = 50;
  double worst = 0;
  for (const TubeOptions& o : {TubeOptions{}, all})
    for (double f = 37; f < 8000; f += 97.3) {
      const auto h = transferFunction(a, f, o), ref = textbookTransfer(a, f, o);
      worst = std::max(worst, std::abs(h - ref) / std::abs(ref));
    }
  EXPECT_LT(worst, 1e-11);
  std::printf("fast chain product vs textbook chain matrices: largest relative difference %.1e\n", worst);
}

TEST(Tube, RadiationAndBoundaryLossesShiftF1ByTheirAnalyticAmounts) {
  const double A = 3e-4, L = 0.175, c = 350, rho = 1.14;
  const AreaFunction a = uniform(A, L, 20);
  // Radiation: at low frequency the piston load is its inertance, an end correction
  // dL = 8 r / (3 pi) (L_rad = rho dL / A), so F1 solves cot(kL) = k dL (bisection); the
  // parallel resistance lowers the load's inertance a little more.
  const double r = std::sqrt(A / M_PI), dL = 8 * r / (3 * M_PI);
  auto g = [&](double f) {
    const double k = 2 * M_PI * f / c;
    return std::cos(k * L) - k * dL * std::sin(k * L);
  };
  double lo = 300, hi = 500;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g(lo) * g(mid) <= 0 ? hi : lo) = mid;
  }
  const double f1Inertance = 0.5 * (lo + hi);
  TubeOptions rad;
  rad.radiation = true;
  const double f1Rad = formants(a, rad).at(0).frequency;
  // Viscous and thermal boundary layers: attenuation alpha = R / (2 Z0) + G Z0 / 2 per metre
  // (R, G the series resistance and shunt conductance per length at F1), so the mode decays
  // at alpha c and its -3 dB bandwidth is alpha c / pi.
  TubeOptions bl;
  bl.viscousLosses = bl.thermalLosses = true;
  const Formant F1 = formants(a, bl).at(0);
  const double w = 2 * M_PI * F1.frequency, S = 2 * std::sqrt(M_PI * A), Z0 = rho * c / A;
  const double Rv = S / (A * A) * std::sqrt(w * rho * bl.viscosity / 2);
  const double Gt = S * (bl.heatRatio - 1) / (rho * c * c) * std::sqrt(w * bl.thermalDiffusivity / 2);
  const double bandwidth = (Rv / (2 * Z0) + Gt * Z0 / 2) * c / M_PI;
  // Yielding walls (mass-dominated at F1): F1^2 = F0^2 + Fw^2 with the closed-tract wall
  // resonance Fw = sqrt(rho c^2 S / (A M)) / 2 pi (Fant 1972).
  TubeOptions walls;
  walls.yieldingWalls = true;
  const double fw = std::sqrt(rho * c * c * S / (A * walls.wallMass)) / (2 * M_PI);
  const double f1Walls = formants(a, walls).at(0).frequency, f1Fant = std::sqrt(500.0 * 500.0 + fw * fw);
  std::printf("F1 shifts of the 17.5 cm tube: radiation %.2f Hz (pure end correction %.2f Hz); boundary layers F1 %.2f Hz, "
              "B1 %.2f Hz (alpha c / pi = %.2f Hz); walls %.2f Hz (Fant sqrt(F0^2 + Fw^2) = %.2f Hz, Fw %.1f Hz)\n",
              f1Rad, f1Inertance, F1.frequency, F1.bandwidth, bandwidth, f1Walls, f1Fant, fw);
  EXPECT_NEAR((f1Rad - 500) / (f1Inertance - 500), 1.0, 0.02);  // the shift, not just F1
  EXPECT_LT(f1Rad, 500.0);
  EXPECT_NEAR(F1.bandwidth / bandwidth, 1.0, 0.01);
  EXPECT_LT(F1.frequency, 500.0);
  EXPECT_GT(F1.frequency, 500.0 - F1.bandwidth);  // the boundary layers shift F1 by less than B1
  EXPECT_NEAR(f1Walls / f1Fant, 1.0, 0.01);
}

TEST(Tube, TwoTubeResonanceSolvesTheClosedForm) {
  // Back cavity A1 l1 (glottis side), front A2 l2: tan(k l1) tan(k l2) = A2 / A1.
  const double A1 = 5e-4, l1 = 0.09, A2 = 0.8e-4, l2 = 0.08;
  AreaFunction a;
  a.area = {A1, A2};
  a.length = {l1, l2};
  auto g = [&](double f) {
    const double k = 2 * M_PI * f / 350.0;
    return std::tan(k * l1) * std::tan(k * l2) - A2 / A1;
  };
  double lo = 100, hi = 700;  // F1 lies below the first quarter-wave of either tube
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g(lo) * g(mid) <= 0 ? hi : lo) = mid;
  }
  const std::vector<Formant> F = formants(a);
  ASSERT_FALSE(F.empty());
  EXPECT_NEAR(F[0].frequency, 0.5 * (lo + hi), 1.5);
}

TEST(Tube, LossesGiveFiniteBandwidthsAndWallsRaiseF1) {
  const AreaFunction a = uniform(3e-4, 0.175, 20);
  TubeOptions all;
  all.viscousLosses = all.thermalLosses = all.yieldingWalls = all.radiation = true;
  const std::vector<Formant> F = formants(a, all);
  ASSERT_GE(F.size(), 3u);
  for (const Formant& f : F) {
    EXPECT_GT(f.bandwidth, 10.0) << f.frequency;
    EXPECT_LT(f.bandwidth, 500.0) << f.frequency;
  }
  TubeOptions walls;
  walls.yieldingWalls = true;
  EXPECT_GT(formants(a, walls)[0].frequency, 505.0);  // the wall mass resonance pushes F1 up
  TubeOptions rad;
  rad.radiation = true;
  EXPECT_LT(formants(a, rad)[0].frequency, 500.0);    // the radiation inertance lengthens the tube
}

TEST(Tube, BadAreaFunctionsAreInputErrors) {
  AreaFunction a = uniform(3e-4, 0.17, 5);
  a.area[3] = 0;
  EXPECT_THROW(transferFunction(a, 500), InputError);
  a.area.pop_back();
  EXPECT_THROW(transferFunction(a, 500), InputError);
}

TEST(Tube, StoryVowelsHaveTheirFormantPattern) {
  const std::filesystem::path csv = std::filesystem::path(OROSIM_SOURCE_DIR) / "../shared/reference/acoustics/story1996-area-functions.csv";
  if (!std::filesystem::exists(csv)) GTEST_SKIP() << "reference area functions not present at " << csv;
  std::ifstream in(csv);
  std::string line;
  std::map<std::string, std::pair<AreaFunction, std::pair<double, double>>> vowels;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("vowel", 0) == 0) continue;
    std::stringstream ss(line);
    std::string name, n, seg, f1, f2, f3, areas;
    std::getline(ss, name, ',');
    std::getline(ss, n, ',');
    std::getline(ss, seg, ',');
    std::getline(ss, f1, ',');
    std::getline(ss, f2, ',');
    std::getline(ss, f3, ',');
    std::getline(ss, areas);
    AreaFunction a;
    std::stringstream as(areas);
    double v;
    while (as >> v) {
      a.area.push_back(std::max(v, 0.01) * 1e-4);  // cm^2 -> m^2 (floor at 0.01 cm^2)
      a.length.push_back(std::stod(seg) * 1e-2);
    }
    vowels[name] = {a, {f1.empty() ? 0.0 : std::stod(f1), f2.empty() ? 0.0 : std::stod(f2)}};  // OW: no reference
  }
  ASSERT_EQ(vowels.size(), 11u);
  TubeOptions all;
  all.viscousLosses = all.thermalLosses = all.yieldingWalls = all.radiation = true;
  std::map<std::string, std::pair<double, double>> sim;
  double errSum = 0;
  int count = 0;
  std::printf("Story, Titze & Hoffman 1996 vowels, walls + viscous + thermal + radiation, against Peterson & Barney male means:\n"
              "vowel    F1 Hz  (P&B)   err      F2 Hz  (P&B)   err\n");
  for (const auto& [name, v] : vowels) {
    const std::vector<Formant> F = formants(v.first, all);
    ASSERT_GE(F.size(), 2u) << name;
    sim[name] = {F[0].frequency, F[1].frequency};
    const double p1 = v.second.first, p2 = v.second.second;
    if (p1 > 0 && p2 > 0) {
      const double e1 = F[0].frequency / p1 - 1, e2 = F[1].frequency / p2 - 1;
      errSum += std::abs(e1) + std::abs(e2);
      count += 2;
      std::printf("%-5s %8.0f %6.0f %+6.1f %% %8.0f %6.0f %+6.1f %%\n", name.c_str(), F[0].frequency, p1, 100 * e1, F[1].frequency, p2, 100 * e2);
    } else {
      std::printf("%-5s %8.0f      -       - %8.0f      -       -   (no reference)\n", name.c_str(), F[0].frequency, F[1].frequency);
    }
  }
  std::printf("mean |error| over %d formants: %.1f %%\n", count, 100 * errSum / count);
  // The sanity bound: F1 and F2 of IY, AA, AE and AH within 20 % of the population means.
  for (const char* name : {"IY", "AA", "AE", "AH"}) {
    EXPECT_NEAR(sim[name].first / vowels[name].second.first, 1.0, 0.20) << name << " F1";
    EXPECT_NEAR(sim[name].second / vowels[name].second.second, 1.0, 0.20) << name << " F2";
  }
  // The vowel quadrilateral: /i/ high front, /a/ low back, /u/ high back.
  EXPECT_LT(sim["IY"].first, sim["AA"].first);
  EXPECT_GT(sim["IY"].second, sim["AA"].second);
  EXPECT_LT(sim["UW"].second, sim["IY"].second);
  EXPECT_LT(sim["UW"].first, sim["AA"].first);
  // Against Peterson & Barney's population means (a different speaker group): mean error.
  EXPECT_LT(errSum / count, 0.15) << "mean relative F1/F2 error " << errSum / count;
}
