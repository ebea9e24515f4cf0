// Control-point selection: farthest-point sampling on a line (hand result), on the template
// tongue (40 points and 21 on the left half; every point an element centroid, no element
// twice, covering radius <= spacing, Gonzalez's property) and on the template mandible's chin.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <set>

#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/io_vtk.h"
#include "src/motion/control_points.h"

namespace orosim::motion {
namespace {

const std::filesystem::path kTemplate = std::filesystem::path(OROSIM_SOURCE_DIR) / "data" / "template";

double coveringRadius(const std::vector<Vec3>& all, const std::vector<ControlPoint>& chosen) {
  double r = 0;
  for (const Vec3& a : all) {
    double d = INFINITY;
    for (const ControlPoint& c : chosen) d = std::min(d, (a - c.position).norm());
    r = std::max(r, d);
  }
  return r;
}

std::vector<Vec3> centroids(const core::VolumeMesh& m) {
  std::vector<Vec3> out;
  for (const core::Cell& c : m.cells) {
    Vec3 s = Vec3::Zero();
    for (int a = 0; a < c.size(); ++a) s += m.nodes[c[a]];
    out.push_back(s / c.size());
  }
  return out;
}

TEST(ControlPoints, FarthestPointSamplingOnALine) {
  std::vector<Vec3> line;
  for (int i = 0; i <= 10; ++i) line.emplace_back(i, 0, 0);
  // Nearest the mean: 5; then the farthest: 0 and 10 tie, the lower index wins; then 10.
  // The distances left are 1 2 2 1 . 1 2 2 1 (indices 1-4, 6-9): the first 2 is index 2.
  EXPECT_EQ(farthestPointSample(line, 4, 0, "line"), (std::vector<int>{5, 0, 10, 2}));
  EXPECT_THROW(farthestPointSample(line, 4, 2.5, "line"), InputError);
  EXPECT_THROW(farthestPointSample(line, 12, 0, "line"), InputError);
  std::vector<Vec3> same(5, Vec3(1, 2, 3));
  EXPECT_THROW(farthestPointSample(same, 2, 0, "duplicates"), InputError);
}

TEST(ControlPoints, FortyTonguePointsAndTwentyOneOnTheLeftHalf) {
  std::string unit;
  const core::VolumeMesh tongue = core::readVtu((kTemplate / "tongue.vtu").string(), &unit);
  ASSERT_EQ(unit, "mm");
  const std::vector<Vec3> all = centroids(tongue);
  TongueControlPointOptions o;
  const std::vector<ControlPoint> p = selectTongueControlPoints(tongue, o, "template tongue");
  ASSERT_EQ(p.size(), 40u);
  std::set<int> elements;
  for (const ControlPoint& c : p) {
    elements.insert(c.element);
    EXPECT_LT((c.position - all.at(c.element)).norm(), 1e-12);
  }
  EXPECT_EQ(elements.size(), 40u);
  EXPECT_EQ(p.front().name, "tongue01");
  EXPECT_EQ(p.back().name, "tongue40");
  const double spacing = minPairDistance(p), cover = coveringRadius(all, p);
  std::printf("[ 40 tongue points, %zu elements ] min spacing %.2f mm, covering radius %.2f mm\n", all.size(), spacing,
              cover);
  EXPECT_LE(cover, spacing + 1e-12);
  EXPECT_GT(spacing, 5.0);

  o.count = 21;
  o.side = TongueSide::Left;
  o.prefix = "L";
  const std::vector<ControlPoint> left = selectTongueControlPoints(tongue, o, "template tongue");
  ASSERT_EQ(left.size(), 21u);
  std::vector<Vec3> leftAll;
  for (const Vec3& c : all)
    if (c.y() > 0) leftAll.push_back(c);
  for (const ControlPoint& c : left) EXPECT_GT(c.position.y(), 0.0);
  const double ls = minPairDistance(left), lc = coveringRadius(leftAll, left);
  std::printf("[ 21 left-half points ] min spacing %.2f mm, covering radius %.2f mm\n", ls, lc);
  EXPECT_LE(lc, ls + 1e-12);
  o.minSpacing = 100;
  EXPECT_THROW(selectTongueControlPoints(tongue, o, "template tongue"), InputError);
}

TEST(ControlPoints, TwentyChinPointsOnTheMandible) {
  const core::TriMesh mandible = core::readSurface((kTemplate / "mandible.obj").string());
  JawControlPointOptions o;
  const std::vector<ControlPoint> p = selectJawControlPoints(mandible, o, "template mandible");
  ASSERT_EQ(p.size(), 20u);
  double front = -INFINITY;
  for (const Vec3& v : mandible.vertices) front = std::max(front, v.x());
  for (const ControlPoint& c : p) EXPECT_GE(c.position.x(), front - o.anteriorDepth);
  std::printf("[ 20 chin points ] min spacing %.2f mm\n", minPairDistance(p));
  EXPECT_GT(minPairDistance(p), 2.0);
}

}  // namespace
}  // namespace orosim::motion
