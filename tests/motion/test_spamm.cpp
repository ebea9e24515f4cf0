// SPAMM forward model against closed forms: the pulse-train modulation, the slice affine,
// the relaxed tag pattern at pixel centres (no motion and a translation), the k-space
// truncation of a band-limited pattern, and Rician noise statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "src/core/error.h"
#include "src/motion/spamm.h"
#include "tests/motion/tagged_phantom.h"

using namespace orosim;
using namespace orosim::motion;

namespace {

const ReferenceMap kIdentity = [](const Eigen::Vector3d& x) { return x; };

SpammOptions noiseFree() {
  SpammOptions o;
  o.noiseSigma = 0.0;
  o.oversampling = 1;
  return o;
}

// 1-1 SPAMM, one train, relaxed: rho ((1 - cos(k.X + offset)) / 2 e^{-t/T1} + 1 - e^{-t/T1}).
double relaxedLineTags(const Eigen::Vector3d& X, const TagSpec& tag, double t, double t1) {
  const double f = std::exp(-t / t1);
  return 0.5 * (1 - std::cos(tag.waveVector().dot(X) + tag.phaseOffset)) * f + 1 - f;
}

}  // namespace

// Independent of the rotation-matrix code: Cayley-Klein spinors, M_z = |a|^2 - |b|^2.
double spinorModulation(const std::vector<double>& flips, double phi) {
  using C = std::complex<double>;
  Eigen::Matrix2cd u = Eigen::Matrix2cd::Identity();
  for (std::size_t p = 0; p < flips.size(); ++p) {
    if (p > 0) {
      Eigen::Matrix2cd z;
      z << std::polar(1.0, -phi / 2), 0, 0, std::polar(1.0, phi / 2);
      u = z * u;
    }
    const double h = flips[p] * M_PI / 360.0;
    Eigen::Matrix2cd x;
    x << std::cos(h), C(0, -std::sin(h)), C(0, -std::sin(h)), std::cos(h);
    u = x * u;
  }
  return std::norm(u(0, 0)) - std::norm(u(1, 0));
}

TEST(SpammModulation, OneOneIsRaisedCosineAndOneTwoOneMatchesSpinors) {
  for (double phi = -7.0; phi <= 7.0; phi += 0.37) {
    EXPECT_NEAR(spammModulation(spamm11Flips(), phi), 0.5 * (1 - std::cos(phi)), 1e-14) << phi;
    EXPECT_NEAR(spammModulation(spamm121Flips(), phi), spinorModulation(spamm121Flips(), phi), 1e-14) << phi;
    EXPECT_NEAR(spammModulation({30.0, 50.0, 10.0, 20.0}, phi), spinorModulation({30.0, 50.0, 10.0, 20.0}, phi), 1e-14);
  }
  EXPECT_NEAR(spammModulation(spamm121Flips(), 0.0), 0.0, 1e-14);   // 90 degrees in total
  EXPECT_NEAR(spammModulation(spamm121Flips(), M_PI), 1.0, 1e-14);  // 22.5 - 45 + 22.5 = 0
}

TEST(SpammSlice, AffineMapsPixelsToTheSlicePlane) {
  SliceGeometry g = phantom::centredSlice(SliceOrientation::Sagittal, 8);
  g.position = 4.5;
  core::Image image = spammSlice(g, kIdentity, noiseFree());
  EXPECT_EQ(image.dims[0], 8);
  EXPECT_EQ(image.dims[2], 1);
  // Sagittal: i along x (anterior), j along z (superior), slice at y = 4.5.
  const double o = -3.5 * 1.875;
  EXPECT_LT((image.worldOf(0, 0, 0) - Eigen::Vector3d(o, 4.5, o)).norm(), 1e-12);
  EXPECT_LT((image.worldOf(2, 3, 0) - Eigen::Vector3d(o + 2 * 1.875, 4.5, o + 3 * 1.875)).norm(), 1e-12);
  g.orientation = SliceOrientation::Coronal;  // i along y, j along z, at x = 4.5
  image = spammSlice(g, kIdentity, noiseFree());
  EXPECT_LT((image.worldOf(2, 3, 0) - Eigen::Vector3d(4.5, o + 2 * 1.875, o + 3 * 1.875)).norm(), 1e-12);
  g.orientation = SliceOrientation::Axial;  // i along x, j along y, at z = 4.5
  image = spammSlice(g, kIdentity, noiseFree());
  EXPECT_LT((image.worldOf(2, 3, 0) - Eigen::Vector3d(o + 2 * 1.875, o + 3 * 1.875, 4.5)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(image.spacing.z(), 6.0);
}

TEST(SpammSlice, TagPatternAtPixelCentresFadesWithT1AndMovesWithTheTissue) {
  const SliceGeometry g = phantom::centredSlice(SliceOrientation::Axial, 20);
  SpammOptions o = noiseFree();
  o.tags[0].direction = Eigen::Vector3d(1, 1, 0);  // oblique tags
  o.tags[0].spacing = 7.0;
  o.tags[0].phaseOffset = 0.4;
  o.time = 0.3;
  o.t1 = 0.8;
  const Eigen::Vector3d shift(1.3, -0.7, 0.4);
  const ReferenceMap translated = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d { return x - shift; };
  const core::Image still = spammSlice(g, kIdentity, o), moved = spammSlice(g, translated, o);
  double worst = 0;
  for (int j = 0; j < 20; ++j) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d x = still.worldOf(i, j, 0);
      worst = std::max(worst, std::abs(still.at(i, j, 0) - relaxedLineTags(x, o.tags[0], 0.3, 0.8)));
      worst = std::max(worst, std::abs(moved.at(i, j, 0) - relaxedLineTags(x - shift, o.tags[0], 0.3, 0.8)));
    }
  }
  EXPECT_LT(worst, 1e-6);  // float storage
  // Fully relaxed: no tags left.
  o.time = 50.0;
  const core::Image late = spammSlice(g, kIdentity, o);
  for (float v : late.data) EXPECT_NEAR(v, 1.0, 1e-6);
}

TEST(SpammSlice, GridTagsMultiplyAndKSpaceTruncationKeepsABandLimitedPattern) {
  // 48 pixels of 1.875 mm = 90 mm = 15 periods of 6 mm: the 1-1 pattern is periodic over the
  // field of view and below Nyquist, so truncating the oversampled spectrum reproduces it.
  const SliceGeometry g = phantom::centredSlice(SliceOrientation::Coronal, 48);
  SpammOptions o = noiseFree();
  TagSpec second;
  second.direction = Eigen::Vector3d::UnitZ();
  o.tags[0].direction = Eigen::Vector3d::UnitY();
  o.tags.push_back(second);
  const core::Image point = spammSlice(g, kIdentity, o);
  o.oversampling = 3;
  const core::Image truncated = spammSlice(g, kIdentity, o);
  double worstGrid = 0, worstTruncation = 0;
  for (int j = 0; j < 48; ++j) {
    for (int i = 0; i < 48; ++i) {
      const Eigen::Vector3d x = point.worldOf(i, j, 0);
      const double expected = relaxedLineTags(x, o.tags[0], 0, 1) * relaxedLineTags(x, o.tags[1], 0, 1);
      worstGrid = std::max(worstGrid, std::abs(point.at(i, j, 0) - expected));
      worstTruncation = std::max(worstTruncation, double(std::abs(truncated.at(i, j, 0) - point.at(i, j, 0))));
    }
  }
  EXPECT_LT(worstGrid, 1e-6);
  EXPECT_LT(worstTruncation, 1e-5);
}

TEST(SpammSlice, RicianNoiseHasRayleighBackgroundAndIsSeeded) {
  const SliceGeometry g = phantom::centredSlice(SliceOrientation::Sagittal, 64);
  SpammOptions o;
  o.oversampling = 1;
  o.noiseSigma = 0.05;
  o.time = 50.0;  // relaxed: signal 1 in tissue
  o.tissue = [](const Eigen::Vector3d& X) { return X.x() < 0 ? 0.0 : 1.0; };
  const core::Image a = spammSlice(g, kIdentity, o), b = spammSlice(g, kIdentity, o);
  EXPECT_EQ(a.data, b.data);
  o.seed = 2;
  EXPECT_NE(spammSlice(g, kIdentity, o).data, a.data);
  double bg = 0, fg = 0, fg2 = 0;
  int nb = 0, nf = 0;
  for (int j = 0; j < 64; ++j) {
    for (int i = 0; i < 64; ++i) {
      const double v = a.at(i, j, 0);
      if (a.worldOf(i, j, 0).x() < 0) {
        bg += v, ++nb;
      } else {
        fg += v, fg2 += v * v, ++nf;
      }
    }
  }
  bg /= nb;
  fg /= nf;
  const double fgStd = std::sqrt(fg2 / nf - fg * fg);
  // Rayleigh mean sigma sqrt(pi/2) = 0.0627; at SNR 20 the Rice mean is ~1 + sigma^2/2 and
  // its spread ~sigma. Sampling error of a mean over 2048 pixels: ~0.001.
  EXPECT_NEAR(bg, 0.05 * std::sqrt(M_PI / 2), 0.004);
  EXPECT_NEAR(fg, 1.00125, 0.004);
  EXPECT_NEAR(fgStd, 0.05, 0.004);
}

TEST(SpammSlice, BadOptionsAreInputErrors) {
  const SliceGeometry g = phantom::centredSlice(SliceOrientation::Axial, 8);
  SpammOptions o = noiseFree();
  o.tags[0].spacing = 0;
  EXPECT_THROW(spammSlice(g, kIdentity, o), InputError);
  o = noiseFree();
  o.t1 = -1;
  EXPECT_THROW(spammSlice(g, kIdentity, o), InputError);
  o = noiseFree();
  o.tags.clear();
  EXPECT_THROW(spammSlice(g, kIdentity, o), InputError);
  EXPECT_THROW(spammSlice(g, ReferenceMap(), noiseFree()), InputError);
}

TEST(SpammSlice, TissueFromAnImageIsTrilinear) {
  // A linear density on a rotated, anisotropic 3D grid is reproduced exactly inside it.
  core::Image image;
  image.dims = {5, 4, 3};
  image.affine.block<3, 3>(0, 0) << 0, -2, 0, 1.5, 0, 0, 0, 0, 3;
  image.affine.block<3, 1>(0, 3) = Eigen::Vector3d(4, -1, 2);
  image.data.resize(image.numVoxels());
  const auto density = [](const Eigen::Vector3d& x) { return 0.3 + 0.02 * x.x() - 0.05 * x.y() + 0.01 * x.z(); };
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 5; ++i) image.at(i, j, k) = float(density(image.worldOf(i, j, k)));
  const ScalarField field = scalarFieldFromImage(image);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.3, 1.7, 1.2), Eigen::Vector3d(3.9, 0.2, 0.5)}) {
    const Eigen::Vector3d x = image.worldOf(p.x(), p.y(), p.z());
    EXPECT_NEAR(field(x), density(x), 1e-6);
  }
  EXPECT_EQ(field(image.worldOf(-1.5, 1, 1)), 0.0);  // outside
}
