// HARP against the analytic in-plane motion of tests/motion/tagged_phantom.h (a 6 degree
// rotation plus a 3 mm Gaussian bump, up to ~5 mm): material points tracked by phase
// constancy are compared with the closed-form forward map, dense reference positions with
// the fixed-point inverse map. Tags 6 mm along u and v (two acquisitions per frame), 1-1
// SPAMM, 6 frames 0.1 s apart (T1 = 1 s), 48 x 48 pixels of 1.875 mm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "src/core/error.h"
#include "src/motion/harp.h"
#include "tests/motion/tagged_phantom.h"

using namespace orosim;
using namespace orosim::motion;

namespace {

constexpr int kFrames = 6;

struct Errors {
  double rms = 0, max = 0, maxDisplacement = 0;
  int points = 0, lost = 0, restarts = 0;
};

// Material points of the slice plane on a 4 mm grid inside the ellipse shrunk to 0.7.
Errors trackingErrors(const HarpSlice& harp, const phantom::InPlaneMotion& motion, const SliceGeometry& g) {
  Errors e;
  const Eigen::Matrix3d axes = sliceAxes(g.orientation);
  for (double a = -30; a <= 30; a += 4) {
    for (double b = -30; b <= 30; b += 4) {
      const Eigen::Vector3d X = axes.col(0) * a + axes.col(1) * b + axes.col(2) * g.position;
      if (!phantom::insideEllipsoid(X, 0.7)) continue;
      const HarpTrack track = harp.track(X);
      e.restarts += track.restarts;
      ++e.points;
      if (!track.tracked.back()) {
        ++e.lost;
        continue;
      }
      for (int t = 1; t < kFrames; ++t) {
        const Eigen::Vector3d truth = motion.forward(X, double(t) / (kFrames - 1));
        const double d = (track.positions[std::size_t(t)] - truth).norm();
        e.rms += d * d;
        e.max = std::max(e.max, d);
        e.maxDisplacement = std::max(e.maxDisplacement, (truth - X).norm());
      }
    }
  }
  e.rms = std::sqrt(e.rms / std::max(1, (e.points - e.lost) * (kFrames - 1)));
  return e;
}

HarpSlice harpOf(const SliceGeometry& g, const phantom::InPlaneMotion& motion, const SpammOptions& o) {
  const phantom::TaggedSeries s = phantom::taggedSeries(g, motion, kFrames, o);
  return HarpSlice(s.first, s.second, s.firstTags, s.secondTags);
}

SpammOptions noiseFree() {
  SpammOptions o;
  o.noiseSigma = 0.0;
  return o;
}

}  // namespace

TEST(HarpHarmonicImage, PhaseOfStillTagsIsTheTagPhaseAndItsGradientTheTagFrequency) {
  const SliceGeometry g = phantom::centredSlice(SliceOrientation::Axial, 32);
  SpammOptions o = noiseFree();
  o.oversampling = 1;
  // Oblique tags with whole periods over the 60 mm field of view (8 along x, 5 along y), so
  // the pattern is periodic and its spectrum one clean peak.
  o.tags[0].direction = Eigen::Vector3d(8, 5, 0);
  o.tags[0].spacing = 60.0 / std::sqrt(89.0);
  const core::Image image = spammSlice(g, [](const Eigen::Vector3d& x) { return x; }, o);
  const HarmonicImage h(image, o.tags[0].waveVector());
  // 1-1 SPAMM: (1 - cos k.X) / 2, its +k harmonic is -e^{i k.X} / 4: phase k.X + pi.
  const Eigen::Vector2d w = h.frequency();
  EXPECT_NEAR(w.norm(), 2 * M_PI / o.tags[0].spacing * 1.875, 1e-12);
  double worstPhase = 0, worstGradient = 0;
  for (double i = 0; i <= 31; i += 0.7) {
    for (double j = 0; j <= 31; j += 0.9) {
      const Eigen::Vector3d x = image.worldOf(i, j, 0);
      const double expected = o.tags[0].waveVector().dot(x) + M_PI;
      worstPhase = std::max(worstPhase, std::abs(std::remainder(h.phase({i, j}) - expected, 2 * M_PI)));
      worstGradient = std::max(worstGradient, (h.phaseGradient({i, j}) - w).norm());
      EXPECT_NEAR(h.magnitude({i, j}), 0.25, 1e-6);
    }
  }
  // Float pixels; between pixels the demodulated interpolation is exact for a plane wave.
  EXPECT_LT(worstPhase, 1e-5);
  EXPECT_LT(worstGradient, 1e-5);
  EXPECT_THROW(HarmonicImage(image, Eigen::Vector3d(0, 0, 1)), InputError);  // through-plane tags
  HarpOptions bad;
  bad.bandRadius = 1.2;
  EXPECT_THROW(HarmonicImage(image, o.tags[0].waveVector(), bad), InputError);
  bad = HarpOptions{};
  bad.maxStep = 0;
  EXPECT_THROW(HarmonicImage(image, o.tags[0].waveVector(), bad), InputError);
}

TEST(HarpTracking, NoiseFreeRecoversInPlaneMotionWithinHalfAMillimetre) {
  const phantom::InPlaneMotion motion;
  const SliceGeometry g = phantom::centredSlice(SliceOrientation::Sagittal);
  const Errors e = trackingErrors(harpOf(g, motion, noiseFree()), motion, g);
  std::printf("HARP noise-free: %d points, %d lost, %d restarts, max displacement %.2f mm, RMS error %.3f mm, max %.3f mm\n",
              e.points, e.lost, e.restarts, e.maxDisplacement, e.rms, e.max);
  EXPECT_GT(e.maxDisplacement, 4.5);
  EXPECT_EQ(e.lost, 0);
  EXPECT_LT(e.rms, 0.5);
}

TEST(HarpTracking, DefaultNoiseSnr20RecoversInPlaneMotionWithinOneMillimetre) {
  const phantom::InPlaneMotion motion;
  const SliceGeometry g = phantom::centredSlice(SliceOrientation::Sagittal);
  SpammOptions o;  // default: Rician sigma 0.05, tissue / sigma = 20
  ASSERT_DOUBLE_EQ(o.noiseSigma, 0.05);
  for (const bool textured : {false, true}) {
    if (textured) {  // 1-2-1 tags on tissue whose density varies by +-30 % with a ~25 mm period
      o.flipAngles = spamm121Flips();
      o.tissue = [](const Eigen::Vector3d& X) {
        return phantom::ellipsoidTissue(X) * (0.7 + 0.3 * std::sin(X.x() / 4.0) * std::cos(X.z() / 5.0));
      };
    }
    const Errors e = trackingErrors(harpOf(g, motion, o), motion, g);
    std::printf("HARP SNR 20%s: %d points, %d lost, %d restarts, RMS error %.3f mm, max %.3f mm\n",
                textured ? ", 1-2-1 tags, textured tissue" : "", e.points, e.lost, e.restarts, e.rms, e.max);
    EXPECT_LE(e.lost, e.points / 20);
    EXPECT_LT(e.rms, 1.0);
  }
}

TEST(HarpDense, ReferencePositionOfEachPixelMatchesTheInverseMap) {
  phantom::InPlaneMotion motion;
  motion.normal = Eigen::Vector3d::UnitZ();  // axial slices: motion in x-y
  motion.bumpAmplitude = Eigen::Vector3d(-2.0, 2.2, 0.0);
  motion.bumpCentre = Eigen::Vector3d(-6, 5, 0);
  const SliceGeometry g = phantom::centredSlice(SliceOrientation::Axial);
  for (const double sigma : {0.0, 0.05}) {
    SpammOptions o;
    o.noiseSigma = sigma;
    const HarpSlice harp = harpOf(g, motion, o);
    for (const bool sweep : {false, true}) {
    const DenseReference dense = sweep ? harp.denseReferences({kFrames - 1})[0] : harp.denseReference(kFrames - 1);
    double sum = 0, sumAll = 0;
    int n = 0, tissue = 0, all = 0;
    for (int j = 0; j < g.height; ++j) {
      for (int i = 0; i < g.width; ++i) {
        const Eigen::Vector3d x = dense.reference.worldOf(i, j, 0);
        const Eigen::Vector3d X = motion.reference(x, 1.0);
        const bool interior = phantom::insideEllipsoid(X, 0.7);
        tissue += interior;
        if (dense.tracked.at(i, j, 0) == 0) continue;
        const Eigen::Vector3d got(dense.reference.at(i, j, 0, 0), dense.reference.at(i, j, 0, 1),
                                  dense.reference.at(i, j, 0, 2));
        sumAll += (got - X).squaredNorm();
        ++all;
        if (!interior) continue;
        sum += (got - X).squaredNorm();
        ++n;
      }
    }
    const double rms = std::sqrt(sum / std::max(n, 1));
    // Reported only: up to the tissue edge the band-pass mixes in the background.
    std::printf("HARP dense (%s), sigma %.2f: %d of %d interior pixels tracked, %d restarts, RMS error %.3f mm; all %d "
                "tracked pixels (to the edge) %.3f mm\n",
                sweep ? "forward sweep" : "chain", sigma, n, tissue, dense.restarts, rms, all, std::sqrt(sumAll / std::max(all, 1)));
    EXPECT_GE(n, 0.95 * tissue);
    EXPECT_LT(rms, sigma == 0 ? 0.5 : 1.0);
    }
  }
}

TEST(HarpSlice, MismatchedSeriesAreInputErrors) {
  const SliceGeometry g = phantom::centredSlice(SliceOrientation::Axial, 16);
  const core::Image image = spammSlice(g, [](const Eigen::Vector3d& x) { return x; }, noiseFree());
  TagSpec u, v;
  v.direction = Eigen::Vector3d::UnitY();
  EXPECT_THROW(HarpSlice({image, image}, {image}, u, v), InputError);
  EXPECT_THROW(HarpSlice({image}, {image}, u, u), InputError);  // one direction twice
  SliceGeometry moved = g;
  moved.position = 3;
  EXPECT_THROW(HarpSlice({image, spammSlice(moved, [](const Eigen::Vector3d& x) { return x; }, noiseFree())},
                         {image, image}, u, v),
               InputError);
}

// Tissue accelerating from rest along the first tag direction, steps of 0.6 to 3.4 mm (0.57
// tag period) between frames.
struct AcceleratingSeries {
  std::vector<core::Image> first, second;
  TagSpec a, b;
  std::vector<double> offset{0.0};  // mm along x at each frame
  SliceGeometry g = phantom::centredSlice(SliceOrientation::Axial, 40);
};

AcceleratingSeries acceleratingSeries() {
  AcceleratingSeries s;
  const Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  const double steps[] = {0.0, 0.6, 1.6, 2.5, 3.4};  // mm per frame
  for (int t = 1; t < 5; ++t) s.offset.push_back(s.offset.back() + steps[t]);
  SpammOptions o;
  o.tissue = phantom::ellipsoidTissue;
  s.b.direction = Eigen::Vector3d::UnitY();
  for (int t = 0; t < 5; ++t) {
    const double off = s.offset[t];
    const ReferenceMap map = [off, direction](const Eigen::Vector3d& x) -> Eigen::Vector3d { return x - off * direction; };
    o.time = 0.05 * t;
    o.tags = {s.a};
    o.seed = 50 + 2 * std::uint64_t(t);
    s.first.push_back(spammSlice(s.g, map, o));
    o.tags = {s.b};
    ++o.seed;
    s.second.push_back(spammSlice(s.g, map, o));
  }
  return s;
}

// Started from the previous position (Osman et al. 2000) the last step lands one tag short;
// the constant-velocity prediction keeps it.
TEST(HarpTracking, PredictionFollowsStepsAboveHalfATagPeriod) {
  const AcceleratingSeries series = acceleratingSeries();
  const auto& [first, second, a, b, offset, g] = series;
  const Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  for (const bool predict : {false, true}) {
    HarpOptions options;
    options.predict = predict;
    const HarpSlice harp(first, second, a, b, options);
    double sum = 0;
    int n = 0, lost = 0;
    for (double u = -16; u <= 12; u += 4)
      for (double v = -12; v <= 12; v += 4) {
        const Eigen::Vector3d X(u, v, 0);
        const HarpTrack track = harp.track(X);
        if (!track.tracked.back()) {
          ++lost;
          continue;
        }
        sum += (track.positions.back() - (X + offset.back() * direction)).squaredNorm();
        ++n;
      }
    const double rms = std::sqrt(sum / n);
    std::printf("HARP steps up to 0.57 tag period, %s: %d of %d points lost, final-frame RMS error %.3f mm\n",
                predict ? "constant-velocity start" : "previous-position start", lost, n + lost, rms);
    if (predict) {
      EXPECT_EQ(lost, 0);
      EXPECT_LT(rms, 0.3);
    } else {
      EXPECT_NEAR(rms, 6.0, 0.3);  // one tag period behind (or lost: no solution near the start)
    }
  }
}

// The same series densely at the last frame: the frame-by-frame chain back from each pixel
// (denseReference) has no motion to extrapolate in its first step (3.4 mm, 0.57 period) and
// lands a tag off or loses the pixel; the forward sweep (denseReferences) predicts each step
// from the previous frame's solution and finds every interior pixel's TF1 position.
TEST(HarpDense, ForwardSweepFollowsStepsAboveHalfATagPeriod) {
  const AcceleratingSeries s = acceleratingSeries();
  const HarpSlice harp(s.first, s.second, s.a, s.b);
  const DenseReference chain = harp.denseReference(4);
  const std::vector<DenseReference> sweep = harp.denseReferences({2, 4});
  ASSERT_EQ(sweep.size(), 2u);
  auto errors = [&](const DenseReference& d, double offset, int* tracked, int* interior) {
    double sum = 0;
    int n = 0;
    *tracked = *interior = 0;
    for (int j = 0; j < s.g.height; ++j)
      for (int i = 0; i < s.g.width; ++i) {
        const Eigen::Vector3d x = d.reference.worldOf(i, j, 0);
        const Eigen::Vector3d X = x - offset * Eigen::Vector3d::UnitX();
        if (!phantom::insideEllipsoid(X, 0.7)) continue;
        ++*interior;
        if (d.tracked.at(i, j, 0) == 0) continue;
        ++*tracked;
        const Eigen::Vector3d got(d.reference.at(i, j, 0, 0), d.reference.at(i, j, 0, 1), d.reference.at(i, j, 0, 2));
        sum += (got - X).squaredNorm();
        ++n;
      }
    return std::sqrt(sum / std::max(n, 1));
  };
  int tc = 0, ic = 0, t2 = 0, i2 = 0, t4 = 0, i4 = 0;
  const double rc = errors(chain, s.offset[4], &tc, &ic);
  const double r2 = errors(sweep[0], s.offset[2], &t2, &i2), r4 = errors(sweep[1], s.offset[4], &t4, &i4);
  std::printf("HARP dense, steps up to 0.57 tag period: chain %d of %d interior pixels, RMS %.3f mm; forward sweep frame 2 "
              "%d of %d, RMS %.3f mm, frame 4 %d of %d, RMS %.3f mm\n",
              tc, ic, rc, t2, i2, r2, t4, i4, r4);
  EXPECT_GE(t4, 0.95 * i4);
  EXPECT_GE(t2, 0.95 * i2);
  EXPECT_LT(r4, 0.3);
  EXPECT_LT(r2, 0.3);
  EXPECT_TRUE(tc < 0.5 * ic || rc > 2.0) << "the chain was expected to fail here";
}

// Grid tags in one acquisition: both harmonic images come from the same slice (the other
// direction's peak and the cross terms lie outside the band).
TEST(HarpTracking, GridTagsInOneAcquisitionTrackAsWell) {
  const phantom::InPlaneMotion motion;
  const SliceGeometry g = phantom::centredSlice(SliceOrientation::Sagittal);
  const Eigen::Matrix3d axes = sliceAxes(g.orientation);
  SpammOptions o;
  o.tissue = phantom::ellipsoidTissue;
  TagSpec a, b;
  a.direction = axes.col(0);
  b.direction = axes.col(1);
  o.tags = {a, b};
  std::vector<core::Image> grid;
  for (int t = 0; t < kFrames; ++t) {
    const double s = double(t) / (kFrames - 1);
    o.time = 0.1 * t;
    o.seed = 300 + std::uint64_t(t);
    grid.push_back(spammSlice(g, [&motion, s](const Eigen::Vector3d& x) { return motion.reference(x, s); }, o));
  }
  const Errors e = trackingErrors(HarpSlice(grid, grid, a, b), motion, g);
  std::printf("HARP grid tags, SNR 20: %d points, %d lost, RMS error %.3f mm, max %.3f mm\n", e.points, e.lost, e.rms,
              e.max);
  EXPECT_EQ(e.lost, 0);
  EXPECT_LT(e.rms, 1.0);
}
