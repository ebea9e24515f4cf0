// Centreline re-estimation from contour centroids on a curved tube (a 120-degree torus
// segment, axis radius 40 mm, tube radius 8 mm): from a centreline displaced by up to
// 0.45 r it converges onto the true axis, and the 20 areas are then pi r^2.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "src/airway/area_function.h"
#include "src/airway/centreline.h"

using namespace orosim;
using core::Vec3;

namespace {

constexpr double kR = 0.04, kr = 0.008, kSweep = 2 * M_PI / 3;
constexpr int kPhi = 64, kRings = 241;

core::TriMesh torusSegment() {
  core::TriMesh m;
  for (int i = 0; i < kRings; ++i) {
    const double th = kSweep * i / (kRings - 1);
    const Vec3 er(std::cos(th), std::sin(th), 0);
    for (int k = 0; k < kPhi; ++k) {
      const double phi = 2 * M_PI * k / kPhi;
      m.vertices.push_back(kR * er + kr * (std::cos(phi) * er + std::sin(phi) * Vec3::UnitZ()));
    }
  }
  auto vid = [&](int i, int k) { return i * kPhi + (k % kPhi); };
  for (int i = 0; i + 1 < kRings; ++i)
    for (int k = 0; k < kPhi; ++k) {
      m.faces.push_back({vid(i, k), vid(i + 1, k), vid(i + 1, k + 1)});
      m.faces.push_back({vid(i, k), vid(i + 1, k + 1), vid(i, k + 1)});
    }
  const int c0 = static_cast<int>(m.vertices.size());
  m.vertices.push_back(Vec3(kR, 0, 0));
  m.vertices.push_back(kR * Vec3(std::cos(kSweep), std::sin(kSweep), 0));
  for (int k = 0; k < kPhi; ++k) {
    m.faces.push_back({c0, vid(0, k + 1), vid(0, k)});
    m.faces.push_back({c0 + 1, vid(kRings - 1, k), vid(kRings - 1, k + 1)});
  }
  return m;
}

double axisError(const Vec3& p) { return std::hypot(std::hypot(p.x(), p.y()) - kR, p.z()); }

}  // namespace

TEST(Centreline, ReestimationConvergesToTheAxisOfABentTube) {
  const core::TriMesh tube = torusSegment();
  // Initial guess: the axis displaced outward by 0.35 r sin(pi s) and up by 0.25 r sin(2 pi s).
  std::vector<Vec3> guess;
  const int n = 61;
  double err0 = 0;
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1), th = kSweep * s;
    const Vec3 er(std::cos(th), std::sin(th), 0);
    guess.push_back((kR + 0.35 * kr * std::sin(M_PI * s)) * er + 0.25 * kr * std::sin(2 * M_PI * s) * Vec3::UnitZ());
    err0 = std::max(err0, axisError(guess.back()));
  }
  airway::CentrelineOptions o;
  o.iterations = 10;
  o.tolerance = 1e-7;
  const airway::CentrelineFit fit = airway::reestimateCentreline(tube, guess, o);
  double err = 0;
  for (const Vec3& p : fit.centreline) err = std::max(err, axisError(p));
  // Areas at 20 planes of the new centreline: the 64-gon's area pi r^2 (64 / 2 pi) sin(2 pi / 64).
  const std::vector<airway::CrossSection> cs = airway::crossSections(tube, fit.centreline, 20);
  const std::vector<airway::CrossSection> cs0 = airway::crossSections(tube, guess, 20);
  const double circle = M_PI * kr * kr, ngon = kPhi / (2 * M_PI) * std::sin(2 * M_PI / kPhi);
  double worst = 0, worst0 = 0, worstCentroid = 0;
  for (std::size_t j = 0; j < cs.size(); ++j) {
    worst = std::max(worst, std::abs(cs[j].area / circle - 1));
    worst0 = std::max(worst0, std::abs(cs0[j].area / circle - 1));
    worstCentroid = std::max(worstCentroid, axisError(cs[j].centroid));
  }
  if (std::getenv("OROSIM_PRINT")) {
    std::printf("bent tube: axis error %.3f mm -> %.4f mm (%.2e r) in %d iterations; moves", err0 * 1e3, err * 1e3, err / kr, fit.iterations);
    for (double c : fit.change) std::printf(" %.1e", c);
    std::printf(" m\nbent tube: area error (vs pi r^2) %.3f %% at the initial centreline, %.3f %% after (64-gon %.3f %%); centroids %.1e m off\n",
                100 * worst0, 100 * worst, 100 * (1 - ngon), worstCentroid);
  }
  EXPECT_TRUE(fit.converged);
  EXPECT_EQ(fit.planesUsed, o.planes);
  EXPECT_LT(err, 0.005 * kr);
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(worst0, 0.01);  // the displaced centreline's tilted planes overestimate
  EXPECT_LT(worstCentroid, 0.005 * kr);
  // The ends stay where they were given.
  EXPECT_EQ(fit.centreline.front(), guess.front());
  EXPECT_EQ(fit.centreline.back(), guess.back());
}
