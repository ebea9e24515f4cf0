// Residual analysis (issue 11, step 1) against fields whose answer is known by
// construction: exactly symmetric or antisymmetric about the midsagittal plane, constant or
// zero-mean in time, white or AR(1) noise, residuals proportional to a state or along a
// direction; and the chi-square quantile against the published table.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "src/core/error.h"
#include "src/diagnose/residuals.h"

using namespace orosim;
using namespace orosim::diagnose;

namespace {

// 6 mirror pairs at y = +-10 mm and 2 points on the plane, `frames` frames.
PointResiduals grid(int frames) {
  PointResiduals r;
  for (int i = 0; i < 6; ++i) {
    r.rest.push_back(Vec3(0.01 * i, 0.01, 0.002 * i));
    r.rest.push_back(Vec3(0.01 * i, -0.01, 0.002 * i));
  }
  r.rest.push_back(Vec3(0.005, 0, 0.01));
  r.rest.push_back(Vec3(0.025, 0, 0.012));
  r.residual.assign(frames, std::vector<Vec3>(r.rest.size(), Vec3::Zero()));
  for (int t = 0; t < frames; ++t) r.times.push_back(0.01 * t);
  return r;
}

const Vec3 kS(1, -1, 1);

}  // namespace

TEST(Residuals, SymmetricAndAntisymmetricPartsOfKnownFields) {
  for (int kind = 0; kind < 3; ++kind) {  // 0 symmetric, 1 antisymmetric, 2 half and half
    PointResiduals r = grid(7);
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0, 1e-3);
    for (auto& frame : r.residual) {
      for (int i = 0; i < 6; ++i) {
        const Vec3 u(n(rng), n(rng), n(rng)), v(n(rng), n(rng), n(rng));
        // r_q = S r_p (symmetric) or -S r_p (antisymmetric); kind 2: sym part u, anti part v
        // with |u| = |v| on average.
        if (kind == 0) frame[2 * i] = u, frame[2 * i + 1] = u.cwiseProduct(kS);
        if (kind == 1) frame[2 * i] = u, frame[2 * i + 1] = -u.cwiseProduct(kS);
        if (kind == 2) frame[2 * i] = u + v, frame[2 * i + 1] = (u - v).cwiseProduct(kS);
      }
      // On the plane: forward/vertical residual is symmetric, sideways antisymmetric.
      for (int k = 12; k < 14; ++k)
        frame[k] = kind == 0 ? Vec3(n(rng), 0, n(rng)) : (kind == 1 ? Vec3(0, n(rng), 0) : Vec3::Zero());
    }
    const ResidualSummary s = summarise(r);
    EXPECT_TRUE(s.symmetry.testable);
    EXPECT_EQ(s.symmetry.pairs, 6);
    EXPECT_EQ(s.symmetry.onPlane, 2);
    EXPECT_EQ(s.symmetry.unpaired, 0);
    // The split conserves energy: sym + anti = the total over all points.
    EXPECT_NEAR(s.symmetry.symmetricEnergy + s.symmetry.antisymmetricEnergy, s.rms * s.rms * 7 * 14, 1e-18);
    if (kind == 0) {
      EXPECT_NEAR(s.symmetry.antisymmetricFraction, 0.0, 1e-14);
    }
    if (kind == 1) {
      EXPECT_NEAR(s.symmetry.antisymmetricFraction, 1.0, 1e-14);
    }
    if (kind == 2) {
      // Exactly: the energies of the u's and the v's that were drawn.
      double eu = 0, ev = 0;
      for (const auto& frame : r.residual)
        for (int i = 0; i < 6; ++i) {
          const Vec3 a = frame[2 * i], b = frame[2 * i + 1].cwiseProduct(kS);
          eu += 2 * (0.5 * (a + b)).squaredNorm();
          ev += 2 * (0.5 * (a - b)).squaredNorm();
        }
      EXPECT_NEAR(s.symmetry.antisymmetricFraction, ev / (eu + ev), 1e-14);
      EXPECT_GT(s.symmetry.antisymmetricFraction, 0.3);
      EXPECT_LT(s.symmetry.antisymmetricFraction, 0.7);
    }
  }
}

TEST(Residuals, OneSidedTargetsMakeTheSymmetrySplitUntestable) {
  PointResiduals r;
  for (int i = 0; i < 8; ++i) r.rest.push_back(Vec3(0.01 * i, 0.01 + 0.001 * i, 0));
  r.residual.assign(3, std::vector<Vec3>(8, Vec3(1e-3, 0, 0)));
  const ResidualSummary s = summarise(r);
  EXPECT_FALSE(s.symmetry.testable);
  EXPECT_EQ(s.symmetry.pairs, 0);
  EXPECT_EQ(s.symmetry.unpaired, 8);
  EXPECT_EQ(s.symmetry.antisymmetricFraction, 0.0);
}

TEST(Residuals, RmsMapsAndTheTimeConstantPart) {
  PointResiduals r = grid(20);
  for (int t = 0; t < 20; ++t)
    for (std::size_t p = 0; p < r.rest.size(); ++p)
      r.residual[t][p] = Vec3(1e-3 * (p + 1), 0, 0) + Vec3(0, 2e-3 * std::sin(2 * M_PI * t / 20.0), 0);
  const ResidualSummary s = summarise(r);
  // Per point: sqrt(c_p^2 + (2 mm)^2 / 2) (the sine's mean square over whole periods).
  for (std::size_t p = 0; p < r.rest.size(); ++p)
    EXPECT_NEAR(s.rmsPerPoint[p], std::sqrt(std::pow(1e-3 * (p + 1), 2) + 2e-6), 1e-15);
  double c2 = 0;
  for (std::size_t p = 0; p < r.rest.size(); ++p) c2 += std::pow(1e-3 * (p + 1), 2);
  const double n = static_cast<double>(r.rest.size());
  EXPECT_NEAR(s.constantFraction, c2 / (c2 + n * 2e-6), 1e-12);
  EXPECT_NEAR(s.meanPerPoint[3][0], 4e-3, 1e-15);
  EXPECT_NEAR(s.meanPerPoint[3][1], 0.0, 1e-15);
  EXPECT_NEAR(s.rmsPerFrame[0], std::sqrt(c2 / n), 1e-15);  // sin(0) = 0
}

TEST(Residuals, WhiteNoiseIsWhiteAndAnAutoregressiveResidualIsNot) {
  const int frames = 200;
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 1e-3);
  PointResiduals white = grid(frames), ar = grid(frames);
  for (std::size_t p = 0; p < white.rest.size(); ++p)
    for (int c = 0; c < 3; ++c) {
      double prev = 0;
      for (int t = 0; t < frames; ++t) {
        white.residual[t][p][c] = n(rng);
        prev = 0.8 * prev + n(rng);
        ar.residual[t][p][c] = prev;
      }
    }
  const Whiteness w = summarise(white).whiteness, a = summarise(ar).whiteness;
  std::printf("white: rho1 %.4f, Q %.2f (95 %% quantile %.2f, %d lags); AR(1) 0.8: rho1 %.4f, Q %.1f\n", w.autocorrelation[0],
              w.ljungBox, w.quantile95, w.degreesOfFreedom, a.autocorrelation[0], a.ljungBox);
  // 14 points x 3 components pooled: rho's standard error is about 1/sqrt(42 * 200).
  EXPECT_LT(std::abs(w.autocorrelation[0]), 3 / std::sqrt(42.0 * frames));
  EXPECT_EQ(w.degreesOfFreedom, 5);
  EXPECT_TRUE(w.white);
  // Under the null Q is chi-square with 5 degrees of freedom: over 40 seeds about 5 % exceed
  // the quantile and the mean is about 5.
  int exceed = 0;
  double meanQ = 0;
  for (unsigned seed = 100; seed < 140; ++seed) {
    std::mt19937 g(seed);
    PointResiduals x = grid(frames);
    for (auto& frame : x.residual)
      for (auto& v : frame) v = Vec3(n(g), n(g), n(g));
    const Whiteness q = summarise(x).whiteness;
    exceed += !q.white;
    meanQ += q.ljungBox / 40;
  }
  std::printf("white noise, 40 seeds: mean Q %.2f (expected 5), %d above the 95 %% quantile\n", meanQ, exceed);
  EXPECT_NEAR(meanQ, 5.0, 1.2);  // measured 4.70
  EXPECT_LE(exceed, 5);          // measured 2 (binomial 40 x 5 %: 5 or fewer in 95 % of runs)
  EXPECT_NEAR(a.autocorrelation[0], 0.8, 0.03);
  EXPECT_NEAR(a.autocorrelation[1], 0.64, 0.05);
  EXPECT_FALSE(a.white);
  EXPECT_GT(a.ljungBox, 10 * a.quantile95);
}

TEST(Residuals, ChiSquareQuantileMatchesThePublishedTable) {
  // 95 % quantiles (e.g. NIST/SEMATECH e-Handbook, table of the chi-square distribution).
  const std::pair<int, double> table[] = {{3, 7.815}, {5, 11.070}, {10, 18.307}, {20, 31.410}, {50, 67.505}};
  for (const auto& [k, q] : table) EXPECT_NEAR(chiSquare95(k) / q, 1.0, k >= 5 ? 3e-3 : 6e-3) << k;
  EXPECT_THROW(chiSquare95(0), InputError);
}

TEST(Residuals, CorrelationWithAStateAndTheComponentAlongADirection) {
  PointResiduals r = grid(5);
  std::vector<std::vector<double>> state(5, std::vector<double>(r.rest.size()));
  std::vector<std::vector<Vec3>> normal(5, std::vector<Vec3>(r.rest.size()));
  for (int t = 0; t < 5; ++t)
    for (std::size_t p = 0; p < r.rest.size(); ++p) {
      state[t][p] = 1e-3 * (t + 1) * (p + 1);  // e.g. the displacement magnitude
      const Vec3 nrm = Vec3(1, 2, 2).normalized(), tangent = Vec3(2, -1, 0).normalized();
      normal[t][p] = nrm;
      // 0.5 x the state along the normal, 1 mm across it: |r| = sqrt((0.5 s)^2 + 1 mm^2).
      r.residual[t][p] = 0.5 * state[t][p] * nrm + 1e-3 * tangent;
    }
  const double rho = correlationWithState(r, state);
  EXPECT_GT(rho, 0.99);
  const AlongField a = alongField(r, normal);
  double mean = 0, e1 = 0, e2 = 0;
  for (int t = 0; t < 5; ++t)
    for (std::size_t p = 0; p < r.rest.size(); ++p) {
      mean += 0.5 * state[t][p] / (5.0 * r.rest.size());
      e1 += std::pow(0.5 * state[t][p], 2);
      e2 += 1e-6;
    }
  EXPECT_NEAR(a.mean, mean, 1e-15);
  EXPECT_NEAR(a.energyFraction, e1 / (e1 + e2), 1e-12);
  // Not a unit direction: refused.
  normal[2][3] *= 2;
  EXPECT_THROW(alongField(r, normal), InputError);
}

TEST(Residuals, RaggedOrNonFiniteInputIsRefusedNamingTheFrame) {
  PointResiduals r = grid(3);
  r.residual[1].pop_back();
  try {
    summarise(r);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 1 has 13 points, expected 14"), std::string::npos) << e.what();
  }
  PointResiduals s = grid(3);
  s.residual[2][5][1] = std::nan("");
  EXPECT_THROW(summarise(s), InputError);
  EXPECT_THROW(summarise(PointResiduals{}), InputError);
}

TEST(Residuals, ReadsTheTrackedPositionsOfAnInverseRun) {
  // A two-step tracked_positions.csv in the form orosim inverse writes (mm).
  const auto dir = std::filesystem::temp_directory_path() / "orosim_diagnose_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "tracked_positions.csv").string();
  {
    std::ofstream f(path);
    f << "# unit: mm\n# NAME_x.. the model's tracked point, NAME_target_x.. its target at time_s\n"
         "time_s,tongue01_x,tongue01_y,tongue01_z,tongue01_target_x,tongue01_target_y,tongue01_target_z,"
         "marker:menton_x,marker:menton_y,marker:menton_z,marker:menton_target_x,marker:menton_target_y,marker:menton_target_z\n"
         "0.01,10,5,1,10.5,5,1,80,0,-20,80,0,-20.25\n"
         "0.02,11,5,1,11,4,1,80,0,-21,80,0,-21\n";
  }
  const PointResiduals t = readTrackedPositions(path);
  ASSERT_EQ(t.names.size(), 1u);
  EXPECT_EQ(t.names[0], "tongue01");
  ASSERT_EQ(t.residual.size(), 2u);
  EXPECT_NEAR((t.residual[0][0] - Vec3(-0.5e-3, 0, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((t.residual[1][0] - Vec3(0, 1e-3, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((t.rest[0] - Vec3(10.5e-3, 5e-3, 1e-3)).norm(), 0, 1e-15);
  EXPECT_EQ(t.times[1], 0.02);
  const PointResiduals m = readTrackedPositions(path, true);
  ASSERT_EQ(m.names.size(), 1u);
  EXPECT_EQ(m.names[0], "marker:menton");
  EXPECT_NEAR(m.residual[0][0][2], 0.25e-3, 1e-15);
  // Another unit: refused, naming the file.
  {
    std::ofstream f(path);
    f << "# unit: m\ntime_s,a_x,a_y,a_z,a_target_x,a_target_y,a_target_z\n0,0,0,0,0,0,0\n";
  }
  try {
    readTrackedPositions(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}
