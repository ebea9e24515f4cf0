// The speaker dataset's tagged-slice description and lower-lip/chin points: a good pair
// reads back, and each defect is an InputError naming the file and the key (or line).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "src/core/csv.h"
#include "src/core/dataset_jaw.h"
#include "src/core/dataset_tagged.h"
#include "src/core/error.h"
#include "src/core/text_input.h"

using namespace orosim;
namespace fs = std::filesystem;

namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

class TaggedDescription : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("orosim_tagged_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "tagged");
    series_.times = {0.0, 0.01, 0.02};
    series_.tfFrames = {0, 2};
    core::TaggedSlice s;
    s.name = "sagittal_1";
    s.orientation = "sagittal";
    for (int t = 0; t < 2; ++t) {
      core::TaggedDirection d;
      d.direction = t == 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
      d.file = (dir_ / "tagged" / (t == 0 ? "s_u.nii" : "s_v.nii")).string();
      s.tags.push_back(d);
      core::Image im;
      im.dims = {6, 5, 1};
      im.ncomp = 3;  // frames
      im.affine.col(0).head<3>() = Eigen::Vector3d(1.875, 0, 0);
      im.affine.col(1).head<3>() = Eigen::Vector3d(0, 0, 1.875);
      im.affine.col(2).head<3>() = Eigen::Vector3d(0, 6, 0);  // normal y
      im.data.assign(im.numVoxels() * 3, 100.0f);
      core::writeNifti(d.file, im);
    }
    series_.slices = {s};
    path_ = (dir_ / "tagged" / "tagged.json").string();
    core::writeTaggedSeries(series_, path_, dir_.string());
  }
  void TearDown() override { fs::remove_all(dir_); }
  nlohmann::json json() const { return nlohmann::json::parse(core::readFileBytes(path_)); }
  void write(const nlohmann::json& j) const { std::ofstream(path_) << j.dump(2); }
  fs::path dir_;
  std::string path_;
  core::TaggedSeries series_;
};

}  // namespace

TEST_F(TaggedDescription, ReadsBackAndFramesSplit) {
  const core::TaggedSeries s = core::readTaggedSeries(path_, dir_.string(), 2);
  EXPECT_EQ(s.numFrames(), 3);
  EXPECT_EQ(s.tfFrames, (std::vector<int>{0, 2}));
  ASSERT_EQ(s.slices.size(), 1u);
  EXPECT_EQ(s.slices[0].tags[1].direction, Eigen::Vector3d::UnitZ());
  EXPECT_NO_THROW(core::validateTaggedSeries(s));
  const core::Image f = core::taggedFrame(core::readNifti(s.slices[0].tags[0].file), 2);
  EXPECT_EQ(f.ncomp, 1);
  EXPECT_EQ(f.numVoxels(), 30u);
}

TEST_F(TaggedDescription, EachDefectIsNamed) {
  EXPECT_NE(errorOf([&] { core::readTaggedSeries(path_, dir_.string(), 3); }).find("tf_frames"), std::string::npos);
  nlohmann::json j = json();
  j["slices"][0]["orientation"] = "oblique";
  write(j);
  EXPECT_NE(errorOf([&] { core::readTaggedSeries(path_, dir_.string(), 2); }).find("slices[0].orientation"), std::string::npos);
  j = json();
  j["slices"][0]["orientation"] = "sagittal";
  j["slices"][0]["tags"][1]["direction"] = {0, 0, 2};
  write(j);
  EXPECT_NE(errorOf([&] { core::readTaggedSeries(path_, dir_.string(), 2); }).find("tags[1].direction"), std::string::npos);
  j["slices"][0]["tags"][1]["direction"] = {0, 0, 1};
  j["slices"][0]["tags"][1]["file"] = "tagged/missing.nii";
  write(j);
  const std::string e = errorOf([&] { core::readTaggedSeries(path_, dir_.string(), 2); });
  EXPECT_NE(e.find("tagged.json"), std::string::npos) << e;
  EXPECT_NE(e.find("missing.nii"), std::string::npos) << e;
  j["slices"][0]["tags"][1]["file"] = "tagged/s_v.nii";
  j["times_s"] = {0.0, 0.02, 0.01};
  write(j);
  EXPECT_NE(errorOf([&] { core::readTaggedSeries(path_, dir_.string(), 2); }).find("times_s[2]"), std::string::npos);
  // A tag direction across the slice (y is the sagittal normal) and a wrong frame count.
  j["times_s"] = {0.0, 0.01, 0.02};
  j["slices"][0]["tags"][1]["direction"] = {0, 1, 0};
  write(j);
  std::string v = errorOf([&] { core::validateTaggedSeries(core::readTaggedSeries(path_, dir_.string(), 2)); });
  EXPECT_NE(v.find("not in the slice plane"), std::string::npos) << v;
  j["slices"][0]["tags"][1]["direction"] = {0, 0, 1};
  j["times_s"] = {0.0, 0.01, 0.02, 0.03};
  write(j);
  v = errorOf([&] { core::validateTaggedSeries(core::readTaggedSeries(path_, dir_.string(), 2)); });
  EXPECT_NE(v.find("frames (components)"), std::string::npos) << v;
}

TEST(JawPoints, RoundTripAndDefects) {
  const fs::path p = fs::temp_directory_path() / ("orosim_jaw_" + std::to_string(::getpid()) + ".csv");
  core::JawPoints jp;
  jp.names = {"chin01", "chin02", "chin03"};
  jp.times = {0, 0.04};
  jp.positions = {{{1, 2, 3}, {4, 5, 6}, {7, 8, 10}}, {{1.5, 2, 3}, {4.5, 5, 6}, {7.5, 8, 10}}};
  core::writeJawPoints(p.string(), jp);
  const core::JawPoints back = core::readJawPoints(p.string(), 2);
  EXPECT_EQ(back.names, jp.names);
  EXPECT_EQ(back.positions[1][2], core::Vec3(7.5, 8, 10));
  EXPECT_NE(errorOf([&] { core::readJawPoints(p.string(), 3); }).find("one per TF"), std::string::npos);
  std::ofstream(p) << "# unit: m\ntime_s,a_x,a_y,a_z,b_x,b_y,b_z,c_x,c_y,c_z\n0,1,2,3,4,5,6,7,8,9\n";
  EXPECT_NE(errorOf([&] { core::readJawPoints(p.string(), 1); }).find("unit 'm'"), std::string::npos);
  std::ofstream(p) << "time_s,a_x,a_y,a_w,b_x,b_y,b_z,c_x,c_y,c_z\n0,1,2,3,4,5,6,7,8,9\n";
  EXPECT_NE(errorOf([&] { core::readJawPoints(p.string(), 1); }).find("a_z"), std::string::npos);
  fs::remove(p);
}
