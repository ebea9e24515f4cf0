// Cross-sections of deformed tubes: a plane that misses reports zero with a warning, a
// closed (inverted) airway reports zero and never a negative area, a partly crossed one
// counts only its open lobe (against the analytic lens area), and centroids sit on the axis.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "src/airway/area_function.h"
#include "src/core/log.h"
#include "tests/airway/skin_test_util.h"

using namespace orosim;
using core::Vec3;

namespace {

// Captures warnings for the lifetime of the object.
struct LogCapture {
  std::ostringstream text;
  std::ostream* previous;
  core::LogLevel level;
  LogCapture() : previous(core::setLogStream(&text)), level(core::logLevel()) { core::setLogLevel(core::LogLevel::Warn); }
  ~LogCapture() {
    core::setLogStream(previous);
    core::setLogLevel(level);
  }
};

// The tube along x with its lower half (z < 0) lifted by `lift` r where 0.02 < x < 0.03
// (ramping over 5 mm either side): the lower wall passes through the upper one.
core::TriMesh liftedTube(double r, double lift) {
  core::TriMesh m = testutil::cylinder(0.05, r, 96, 101);
  for (Vec3& p : m.vertices) {
    if (p.z() >= -1e-12) continue;
    const double x = p.x();
    const double s = x < 0.015 || x > 0.035 ? 0.0 : x < 0.02 ? (x - 0.015) / 0.005 : x > 0.03 ? (0.035 - x) / 0.005 : 1.0;
    p.z() += lift * r * s;
  }
  return m;
}

std::vector<airway::Plane> axisPlanes(int n) {
  std::vector<airway::Plane> planes;
  for (int j = 0; j < n; ++j) planes.push_back({Vec3(0.05 * (j + 0.5) / n, 0, 0), Vec3::UnitX()});
  return planes;
}

}  // namespace

TEST(CrossSection, APlaneMissingTheAirwayReportsZeroWithAWarning) {
  const core::TriMesh tube = testutil::cylinder(0.05, 0.01, 48, 21);
  std::vector<airway::Plane> planes = axisPlanes(3);
  planes[1].point = Vec3(0.025, 0.05, 0);  // beside the tube: the plane cuts it, but not around the point
  planes.push_back({Vec3(0.08, 0, 0), Vec3::UnitX()});  // beyond its end: no cut at all
  LogCapture log;
  const std::vector<airway::CrossSection> cs = airway::crossSections(tube, planes);
  ASSERT_EQ(cs.size(), 4u);
  for (int j : {1, 3}) {
    EXPECT_EQ(cs[j].area, 0.0);
    EXPECT_EQ(cs[j].status, airway::SectionStatus::Missed);
    EXPECT_EQ(cs[j].centroid, planes[j].point);
  }
  const double ngon = 48 / (2 * M_PI) * std::sin(2 * M_PI / 48);
  for (int j : {0, 2}) EXPECT_NEAR(cs[j].area / (M_PI * 1e-4 * ngon), 1.0, 1e-12);
  const std::string text = log.text.str();
  EXPECT_NE(text.find("plane 2 "), std::string::npos) << text;
  EXPECT_NE(text.find("plane 4 "), std::string::npos) << text;
  EXPECT_NE(text.find("misses the airway"), std::string::npos) << text;
  EXPECT_EQ(text.find("plane 1 "), std::string::npos) << text;
}

TEST(CrossSection, AClosedAirwayNeverReportsANegativeArea) {
  const double r = 0.01;
  // Lift 2.5 r: the lower wall lies wholly above the upper one (an inverted, closed airway).
  // Lift 1.6 r: they cross; the open lens |y| < 0.6 r, between the upper arc and the lifted
  // lower one, has area r^2 (2 (0.6 * 0.8 + asin 0.6) - 1.6 * 1.2) = 0.3270 r^2.
  const double lens = r * r * (2 * (0.6 * 0.8 + std::asin(0.6)) - 1.6 * 1.2);
  for (double lift : {2.5, 1.6}) {
    const core::TriMesh m = liftedTube(r, lift);
    const std::vector<airway::CrossSection> cs = airway::crossSections(m, axisPlanes(25));
    for (std::size_t j = 0; j < cs.size(); ++j) {
      EXPECT_GE(cs[j].area, 0.0) << "plane " << j + 1;
      EXPECT_LE(cs[j].area, M_PI * r * r) << "plane " << j + 1;
    }
    const airway::CrossSection& mid = cs[12];  // x = 0.025: fully lifted
    if (std::getenv("OROSIM_PRINT"))
      std::printf("lifted %.1f r: mid-plane area %.4f r^2 (%s, %d pieces), lens %.4f r^2\n", lift, mid.area / (r * r),
                  airway::sectionStatusName(mid.status), mid.pieces, lens / (r * r));
    // The walls have moved past the axis: the nearest contour is the section's.
    EXPECT_FALSE(mid.pointInside);
    if (lift > 2) {
      EXPECT_EQ(mid.area, 0.0);
      EXPECT_EQ(mid.status, airway::SectionStatus::Closed);
    } else {
      EXPECT_EQ(mid.status, airway::SectionStatus::Ok);
      EXPECT_EQ(mid.pieces, 1);
      EXPECT_NEAR(mid.area / lens, 1.0, 0.02);
      EXPECT_NEAR(mid.centroid.y(), 0.0, 1e-9);
    }
    // Planes away from the lift are untouched circles.
    EXPECT_NEAR(cs[0].area / (M_PI * r * r), 1.0, 0.001);
    EXPECT_NEAR(cs[24].area / (M_PI * r * r), 1.0, 0.001);
  }
}

TEST(CrossSection, InwardOrientedSurfacesGiveTheSameAreas) {
  core::TriMesh tube = testutil::cylinder(0.05, 0.01, 48, 21);
  core::TriMesh flipped = tube;
  for (auto& f : flipped.faces) std::swap(f[1], f[2]);
  const airway::Plane pl{Vec3(0.02, 0.001, -0.002), Vec3(1, 0.2, 0.1).normalized()};
  const airway::CrossSection a = airway::crossSection(tube, pl), b = airway::crossSection(flipped, pl);
  EXPECT_GT(a.area, 0.0);
  EXPECT_DOUBLE_EQ(a.area, b.area);
  // A tilted cut of a straight cylinder has its centroid on the axis.
  EXPECT_LT(std::hypot(a.centroid.y(), a.centroid.z()), 1e-12);
  EXPECT_LT(std::hypot(b.centroid.y(), b.centroid.z()), 1e-12);
}
