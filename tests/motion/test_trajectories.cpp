// Trajectories: tissue points through affine fields (exact under trilinear sampling and
// sphere averaging), key-frame interpolation against the polynomial motion it should
// reproduce, jaw poses and markers from a known rigid motion, the Targets CSV format.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>

#include "src/core/error.h"
#include "src/motion/trajectories.h"
#include "tests/motion/motion_test_fields.h"

namespace orosim::motion {
namespace {

const Eigen::Matrix4d kGrid = testing::cubeAffine(31, 1.875, Vec3(10, 0, -10));  // ~56 mm cube
const Index3 kDims{31, 31, 31};

std::vector<ControlPoint> points() {
  return {{"tongue01", Vec3(5, 3, -12), 7}, {"tongue02", Vec3(18, -6, -4), 9}, {"tongue03", Vec3(0, 10, -20), 11}};
}

// u_{1->n}(x) = s(t_n) (B x + c): affine in x, so trilinear sampling and averaging are exact.
struct Motion {
  Mat3 B;
  Vec3 c{1, -0.5, 2};
  std::function<double(double)> s;
  Motion(std::function<double(double)> s_) : s(std::move(s_)) {
    B << 0.05, -0.02, 0.01, 0.03, 0.04, 0.0, -0.01, 0.02, -0.06;
  }
  Vec3 at(const Vec3& x, double t) const { return s(t) * (B * x + c); }
  std::vector<DisplacementField> fields(const std::vector<double>& times) const {
    std::vector<DisplacementField> f;
    for (std::size_t n = 1; n < times.size(); ++n)
      f.push_back(DisplacementField::fromFunction(kDims, kGrid, "T(1->" + std::to_string(n + 1) + ")",
                                                  [&](const Vec3& x) { return at(x, times[n]); }));
    return f;
  }
};

const std::vector<double> kTimes = {0, 0.04, 0.08, 0.12, 0.16, 0.2, 0.24};  // 7 TFs, s

TEST(Trajectories, TissuePointsMoveByTheFieldsFromTf1) {
  const Motion m([](double t) { return std::sin(20 * t); });
  const auto fields = m.fields(kTimes);
  for (double radius : {0.0, 2.0, 4.0}) {
    TrajectoryOptions o;
    o.averagingRadiusMm = radius;
    const Trajectories t = tissueTrajectories(points(), fields, kTimes, o);
    ASSERT_EQ(t.positions.size(), kTimes.size());
    double worst = 0;
    for (std::size_t f = 0; f < kTimes.size(); ++f)
      for (std::size_t i = 0; i < 3; ++i) {
        const Vec3 p = points()[i].position;
        worst = std::max(worst, (t.positions[f][i] - (p + m.at(p, kTimes[f]))).norm());
      }
    EXPECT_LT(worst, 2e-5) << radius;  // float32 voxels
    EXPECT_EQ(t.positions[0][1], points()[1].position);  // first row: the reference, exactly
  }
  std::vector<ControlPoint> outside = points();
  outside[2].position = Vec3(100, 0, 0);
  try {
    tissueTrajectories(outside, fields, kTimes);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("T(1->2): control point 'tongue03' at (100 0 0) mm is outside"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(tissueTrajectories(points(), fields, {0, 1}), InputError);
}

TEST(Trajectories, KeyFramesInterpolateThePolynomialMotionTheyShouldReproduce) {
  // Linear in time: linear interpolation between keys TF1, TF4, TF7 is exact.
  const Motion lin([](double t) { return 3 * t; });
  TrajectoryOptions o;
  o.keyFrames = {0, 3, 6};
  const Trajectories a = tissueTrajectories(points(), lin.fields(kTimes), kTimes, o);
  // Cubic in time: the not-a-knot spline through keys TF1, TF3, TF4, TF6, TF7 is exact.
  const Motion cub([](double t) { return 10 * t - 40 * t * t + 60 * t * t * t; });
  o.keyFrames = {0, 2, 3, 5, 6};
  o.interpolation = TemporalInterpolation::NotAKnotCubic;
  const Trajectories b = tissueTrajectories(points(), cub.fields(kTimes), kTimes, o);
  // The measured cubic motion at non-key TFs differs from linear interpolation.
  o.interpolation = TemporalInterpolation::Linear;
  const Trajectories c = tissueTrajectories(points(), cub.fields(kTimes), kTimes, o);
  double ea = 0, eb = 0, ec = 0;
  for (std::size_t f = 0; f < kTimes.size(); ++f)
    for (std::size_t i = 0; i < 3; ++i) {
      const Vec3 p = points()[i].position;
      ea = std::max(ea, (a.positions[f][i] - (p + lin.at(p, kTimes[f]))).norm());
      eb = std::max(eb, (b.positions[f][i] - (p + cub.at(p, kTimes[f]))).norm());
      ec = std::max(ec, (c.positions[f][i] - (p + cub.at(p, kTimes[f]))).norm());
    }
  EXPECT_LT(ea, 2e-5);
  EXPECT_LT(eb, 2e-5);
  EXPECT_GT(ec, 1e-2);
  o.keyFrames = {1, 6};
  EXPECT_THROW(tissueTrajectories(points(), cub.fields(kTimes), kTimes, o), InputError);
}

TEST(Trajectories, JawPosesAndMarkersFollowARigidMotion) {
  std::vector<RigidTransform> truth;
  std::vector<DisplacementField> fields;
  for (std::size_t n = 1; n < kTimes.size(); ++n) {
    RigidTransform T;
    T.R = Eigen::AngleAxisd(0.02 * n, Vec3(0, 1, 0)).toRotationMatrix() *
          Eigen::AngleAxisd(0.005 * n, Vec3(0, 0, 1)).toRotationMatrix();
    T.t = Vec3(0.1 * n, 0.05, -0.4 * n);
    truth.push_back(T);
    fields.push_back(DisplacementField::fromFunction(kDims, kGrid, "T", [&](const Vec3& x) { return Vec3(T(x) - x); }));
  }
  std::vector<ControlPoint> jaw;
  for (int i = 0; i < 20; ++i)
    jaw.push_back({"jaw", Vec3(20 + (i % 5) * 2.0, -8 + (i % 4) * 5.0, -30 + (i / 5) * 3.0), -1});
  const std::vector<RigidFit> poses = jawPoses(jaw, fields);
  ASSERT_EQ(poses.size(), kTimes.size());
  EXPECT_EQ(poses[0].transform.R, Mat3::Identity());
  for (std::size_t n = 1; n < poses.size(); ++n) {
    EXPECT_LT((poses[n].transform.R - truth[n - 1].R).norm(), 1e-6);
    EXPECT_LT((poses[n].transform.t - truth[n - 1].t).norm(), 1e-4);
  }
  const std::vector<ControlPoint> markers = {{"lower_incisor", Vec3(-1.5, 0, -2.5), -1}, {"menton", Vec3(-6, 0, -40), -1}};
  const Trajectories m = markerTrajectories(markers, poses, kTimes);
  EXPECT_EQ(m.names[1], "marker:menton");
  for (std::size_t n = 1; n < kTimes.size(); ++n)
    EXPECT_LT((m.positions[n][1] - truth[n - 1](markers[1].position)).norm(), 1e-4);
}

TEST(Trajectories, TargetsCsvHasTheInverseControllersFormat) {
  const Motion m([](double t) { return t; });
  const Trajectories tissue = tissueTrajectories(points(), m.fields(kTimes), kTimes);
  Trajectories markers;
  markers.names = {"marker:lower_incisor"};
  markers.times = kTimes;
  for (double t : kTimes) markers.positions.push_back({Vec3(-1.5, 0, -2.5 - t)});
  const Trajectories all = combineTrajectories(tissue, markers);
  const core::CsvTable table = trajectoryTable(all, {"source: test"});
  EXPECT_EQ(table.comments.front(), "unit: mm");
  EXPECT_EQ(table.columns.front(), "time_s");
  EXPECT_EQ(table.columns[1], "tongue01_x");
  EXPECT_EQ(table.columns.back(), "marker:lower_incisor_z");
  EXPECT_EQ(table.numColumns(), 1u + 3 * 4);
  const std::string path = (std::filesystem::temp_directory_path() / "orosim_motion_targets.csv").string();
  writeTrajectories(path, all, {"source: test"});
  const core::CsvTable back = core::readCsv(path);
  EXPECT_EQ(back.metadata("unit"), "mm");
  EXPECT_DOUBLE_EQ(back.rows[0][back.column("tongue02_y")], points()[1].position.y());
  const Trajectories r = readTrajectories(path);
  std::filesystem::remove(path);
  EXPECT_EQ(r.names, all.names);
  EXPECT_EQ(r.positions, all.positions);
  EXPECT_THROW(combineTrajectories(tissue, tissue), InputError);
  core::CsvTable bad = table;
  bad.columns[2] = "tongue01_q";
  EXPECT_THROW(parseTrajectories(bad, "bad.csv"), InputError);
}

}  // namespace
}  // namespace orosim::motion
