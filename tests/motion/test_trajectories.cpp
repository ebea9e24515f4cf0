// Trajectories: tissue points through affine fields (exact under trilinear sampling and
// sphere averaging), key-frame interpolation against the polynomial motion it should
// reproduce, jaw poses and markers from a known rigid motion, the Targets CSV format.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>

#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/io_vtk.h"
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

// The template: 40 tongue points and 20 chin points, TF1..TF6 of a motion made of a rigid jaw
// motion plus a tongue-centred Gaussian deformation (negligible at the chin), sampled at the
// seeds' 1.875 mm; trajectories with 2 mm averaging against the analytic motion.
TEST(Trajectories, TemplateTongueAndJawEndToEnd) {
  const std::filesystem::path dir = std::filesystem::path(OROSIM_SOURCE_DIR) / "data" / "template";
  const core::VolumeMesh tongue = core::readVtu((dir / "tongue.vtu").string());
  const core::TriMesh mandible = core::readSurface((dir / "mandible.obj").string());
  const std::vector<ControlPoint> tissue = selectTongueControlPoints(tongue, {}, "template tongue");
  const std::vector<ControlPoint> jaw = selectJawControlPoints(mandible, {}, "template mandible");
  Vec3 lo = Vec3::Constant(INFINITY), hi = -lo, centre = Vec3::Zero();
  for (const Vec3& v : tongue.nodes) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v), centre += v;
  centre = centre / double(tongue.numNodes()) + Vec3(-5, 0, 10);  // towards the dorsum, away from the chin
  for (const ControlPoint& c : jaw) lo = lo.cwiseMin(c.position), hi = hi.cwiseMax(c.position);
  const double h = 1.875;
  const Vec3 margin = Vec3::Constant(8);
  const Eigen::Vector3i n = (((hi - lo + 2 * margin) / h).array().ceil().cast<int>() + 1).matrix();
  Eigen::Matrix4d aff = Eigen::Matrix4d::Identity();
  aff.topLeftCorner<3, 3>() *= h;
  aff.topRightCorner<3, 1>() = lo - margin;
  const std::vector<double> times = {0, 0.05, 0.1, 0.15, 0.2, 0.25};
  std::vector<RigidTransform> rigid;
  auto motion = [&](std::size_t f, const Vec3& x) {
    const double s = std::sin(M_PI * times[f] / 0.25 * 0.5);
    const Vec3 bump = s * 3.0 * std::exp(-(x - centre).squaredNorm() / (2 * 9.0 * 9.0)) * Vec3(0.6, 0.2, 0.77);
    return Vec3(rigid[f](x) - x + bump);
  };
  std::vector<DisplacementField> fields;
  for (std::size_t f = 0; f < times.size(); ++f) {
    RigidTransform T;
    T.R = Eigen::AngleAxisd(-0.08 * times[f] / 0.25, Vec3(0, 1, 0)).toRotationMatrix();  // opening
    T.t = Vec3(0, 0, -1.0 * times[f] / 0.25);
    rigid.push_back(T);
    if (f > 0)
      fields.push_back(DisplacementField::fromFunction({n[0], n[1], n[2]}, aff, "T(1->" + std::to_string(f + 1) + ")",
                                                       [&](const Vec3& x) { return motion(f, x); }));
  }
  const std::vector<ControlPoint> markers = {{"lower_incisor", Vec3(-1.5, 0, -2.5), -1}};
  const Trajectories t = motionTargets(tissue, jaw, markers, fields, times);
  ASSERT_EQ(t.names.size(), 41u);
  EXPECT_EQ(t.names.back(), "marker:lower_incisor");
  double tongueErr = 0, markerErr = 0, jawRms = 0;
  for (std::size_t f = 0; f < times.size(); ++f) {
    for (std::size_t i = 0; i < tissue.size(); ++i)
      tongueErr = std::max(tongueErr, (t.positions[f][i] - (tissue[i].position + motion(f, tissue[i].position))).norm());
    markerErr = std::max(markerErr, (t.positions[f][40] - rigid[f](markers[0].position)).norm());
  }
  for (const RigidFit& p : jawPoses(jaw, fields)) jawRms = std::max(jawRms, p.rmsResidual);
  double bumpAtJaw = 0;  // the non-rigid part the jaw fit sees
  for (const ControlPoint& c : jaw) bumpAtJaw = std::max(bumpAtJaw, (motion(times.size() - 1, c.position) - (rigid.back()(c.position) - c.position)).norm());

  std::printf("[ template, 40 tongue + 20 chin points, 1.875 mm grid %dx%dx%d ] tongue error max %.4f mm "
              "(2 mm averaging bias and interpolation), marker error %.4f mm, jaw fit rms %.4f mm (non-rigid motion "
              "at the jaw points up to %.4f mm)\n",
              n[0], n[1], n[2], tongueErr, markerErr, jawRms, bumpAtJaw);
  // Bias of the 7-point average h^2/7 |Laplacian u| with |Laplacian u| <= 3 * 3 mm / 9^2 mm^2:
  // 0.056 mm, plus trilinear interpolation's about as much.
  EXPECT_LT(tongueErr, 0.12);
  // The jaw fit sees only the rigid motion and what is left of the Gaussian at the chin.
  EXPECT_LT(bumpAtJaw, 0.03);
  EXPECT_LT(markerErr, 0.01);
}

}  // namespace
}  // namespace orosim::motion
