// The ground-truth area function of a segmented airway surface, with a centreline from the
// surface alone: on a bent tube meshed like a segmentation (marching tetrahedra, no rings)
// the centreline finds the axis and the areas are pi r^2; a tube closed in the middle (two
// pieces) reports zero area at the closure and the tube's area elsewhere; on the template
// airway it reproduces the area function along the template's own centreline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "src/airway/area_function.h"
#include "src/airway/segmented_airway.h"
#include "src/core/implicit_surface.h"
#include "src/core/surface_ops.h"
#include "src/template/generator.h"

using namespace orosim;
using core::Vec3;

namespace {

constexpr double kR = 0.04, kr = 0.008, kSweep = 2 * M_PI / 3;

// A capped torus segment in the z = 0 plane from angle 0 to kSweep (exact implicit).
double torusSegment(const Vec3& p) {
  const double tube = std::hypot(std::hypot(p.x(), p.y()) - kR, p.z()) - kr;
  // The wedge 0..kSweep (< 180 deg) is the intersection of two half-spaces through the axis.
  const double cap0 = -p.y(), cap1 = p.dot(Vec3(-std::sin(kSweep), std::cos(kSweep), 0));
  return std::max({tube, cap0, cap1});
}

double axisError(const Vec3& p) { return std::hypot(std::hypot(p.x(), p.y()) - kR, p.z()); }

}  // namespace

TEST(SegmentedAirway, BentTubeCentrelineAndAreasFromTheSurfaceAlone) {
  const core::TriMesh tube = core::meshImplicit(torusSegment, Vec3(-0.03, -0.01, -0.01), Vec3(0.05, 0.05, 0.01), 6e-4);
  // The "lips" end: the end at angle kSweep lies farther along -x than the end at 0.
  airway::SegmentedAirwayOptions o;
  o.lipsDirection = -Vec3::UnitX();
  const airway::SegmentedAreaFunction r = airway::segmentedAreaFunction(tube, o);
  ASSERT_EQ(r.sections.size(), 20u);
  EXPECT_EQ(r.components, 1);
  const Vec3 lipsEnd = kR * Vec3(std::cos(kSweep), std::sin(kSweep), 0), otherEnd(kR, 0, 0);
  EXPECT_LT((r.centreline.front() - lipsEnd).norm(), 0.1 * kr);
  EXPECT_LT((r.centreline.back() - otherEnd).norm(), 0.1 * kr);
  double worst = 0, worstArea = 0;
  for (std::size_t i = 1; i + 1 < r.centreline.size(); ++i) worst = std::max(worst, axisError(r.centreline[i]));
  for (const auto& c : r.sections) {
    EXPECT_EQ(c.status, airway::SectionStatus::Ok);
    worstArea = std::max(worstArea, std::abs(c.area / (M_PI * kr * kr) - 1));
  }
  std::printf("segmented bent tube: %zu faces, centreline within %.4f r of the axis after %d iterations, length %.3f of R*sweep, "
              "areas within %.3f %% of pi r^2\n",
              tube.faces.size(), worst / kr, r.fit.iterations, r.length / (kR * kSweep), 100 * worstArea);
  EXPECT_LT(worst, 0.02 * kr);
  EXPECT_NEAR(r.length / (kR * kSweep), 1.0, 0.01);
  EXPECT_LT(worstArea, 0.01);  // the marching-tetrahedra surface's own deficit
}

TEST(SegmentedAirway, AClosedTubeReportsZeroAtTheClosure) {
  // Two capped cylinders of radius r along x, 0..40 and 50..90 mm: an airway closed over
  // 10 mm. Planes 10 and 11 (44-46 mm) fall in the closure.
  const double r = 0.006;
  auto f = [&](const Vec3& p) {
    const double radial = std::hypot(p.y(), p.z()) - r;
    const double a = std::max({radial, -p.x(), p.x() - 0.04}), b = std::max({radial, 0.05 - p.x(), p.x() - 0.09});
    return std::min(a, b);
  };
  const core::TriMesh m = core::meshImplicit(f, Vec3(-0.001, -0.007, -0.007), Vec3(0.091, 0.007, 0.007), 5e-4);
  const airway::SegmentedAreaFunction s = airway::segmentedAreaFunction(m);  // lips at +x
  EXPECT_EQ(s.components, 2);
  ASSERT_EQ(s.sections.size(), 20u);
  EXPECT_GT(s.planes.front().point.x(), s.planes.back().point.x());
  int zero = 0;
  for (std::size_t j = 0; j < s.sections.size(); ++j) {
    const double x = s.planes[j].point.x();
    if (x > 0.0405 && x < 0.0495) {
      EXPECT_EQ(s.sections[j].area, 0.0) << "plane " << j + 1 << " at x " << x;
      ++zero;
    } else if (x < 0.038 || x > 0.052) {
      EXPECT_NEAR(s.sections[j].area / (M_PI * r * r), 1.0, 0.02) << "plane " << j + 1 << " at x " << x;
    }
  }
  EXPECT_GE(zero, 2);
}

TEST(SegmentedAirway, TemplateAirwayMatchesItsAreaFunctionAlongItsOwnCentreline) {
  const tmpl::Template t = tmpl::generateTemplate(tmpl::TemplateParams{});
  const core::TriMesh& air = t.surfaces.at("airway");
  const std::vector<double> ref = airway::areaFunction(air, t.centreline, 20);
  const airway::SegmentedAreaFunction s = airway::segmentedAreaFunction(air);
  double refLen = 0, worst = 0, worstPoint = 0;
  for (std::size_t i = 1; i < t.centreline.size(); ++i) refLen += (t.centreline[i] - t.centreline[i - 1]).norm();
  for (int j = 0; j < 20; ++j) {
    EXPECT_NEAR(s.sections[j].area / ref[j], 1.0, 0.01) << "plane " << j + 1;
    worst = std::max(worst, std::abs(s.sections[j].area / ref[j] - 1));
  }
  for (const Vec3& p : s.centreline) {
    double d = 1e9;
    for (std::size_t i = 0; i + 1 < t.centreline.size(); ++i) {
      const Vec3 a = t.centreline[i], b = t.centreline[i + 1];
      const double u = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      d = std::min(d, (p - (a + u * (b - a))).norm());
    }
    worstPoint = std::max(worstPoint, d);
  }
  std::printf("template airway: own centreline %.1f mm (template's %.1f mm), within %.2f mm of the template's; areas within %.2f %%\n",
              s.length * 1e3, refLen * 1e3, worstPoint * 1e3, 100 * worst);
  EXPECT_NEAR(s.length / refLen, 1.0, 0.005);
  EXPECT_LT(worstPoint, 0.5e-3);
}
