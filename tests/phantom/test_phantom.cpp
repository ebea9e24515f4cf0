// The mini virtual speaker end to end (generated once): the dataset reads and validates,
// T(1->1) is zero, the sampled fields are volume-preserving like the incompressible truth,
// cine partial volumes give the truth's tongue volume, and bad datasets are refused with
// messages naming the file and key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "src/core/csv.h"
#include "src/core/dataset.h"
#include "src/core/element_shape.h"
#include "src/core/error.h"
#include "src/core/io_surface.h"
#include "src/core/io_vtk.h"
#include "src/core/nifti.h"
#include "src/core/surface_ops.h"
#include "src/core/text_input.h"
#include "src/phantom/phantom.h"
#include "tests/phantom/phantom_tagged_checks.h"

using namespace orosim;
namespace fs = std::filesystem;

namespace {

const std::string& miniDir() {
  static const std::string dir = [] {
    // Developers: OROSIM_TEST_MINI_PHANTOM=DIR reuses a phantom made with --motion-noise 0 and
    // cine noise 0 instead of generating one (about a minute).
    if (const char* reuse = std::getenv("OROSIM_TEST_MINI_PHANTOM")) return std::string(reuse);
    const std::string d = (fs::temp_directory_path() / "orosim_phantom_mini").string();
    phantom::PhantomOptions o = phantom::phantomPreset("mini");
    o.motionNoise = 0;  // the checks below compare with the truth
    o.cineNoise = 0;
    const phantom::PhantomReport r = phantom::makePhantom(o, d);
    std::printf("mini phantom: %d truth steps on %d elements, max displacement %.1f mm, %.1f s\n", r.steps, r.truthElements,
                r.maxDisplacement, r.wallSeconds);
    return d;
  }();
  return dir;
}

double meshVolume(const core::VolumeMesh& m) {
  double v = 0;
  for (int e = 0; e < static_cast<int>(m.cells.size()); ++e) v += core::cellVolume(m, e);
  return v;
}

std::string expectInputError(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

}  // namespace

void checkDatasetReadsValidatesAndStartsAtRest() {
  const core::SpeakerDataset d = core::readDataset(miniDir());
  EXPECT_EQ(d.numFrames(), 9);
  EXPECT_EQ(d.motionFields.size(), 9u);
  EXPECT_EQ(d.cineVolumes.size(), 9u);
  EXPECT_EQ(d.keyFrames.size(), 4u);
  EXPECT_NO_THROW(core::validateDatasetData(d));
  const core::Image u1 = core::readNifti(d.motionFields[0]);
  for (float v : u1.data) ASSERT_EQ(v, 0.0f);  // T(1->1) = 0 (noise off)
  // The truth moved: the largest TF displacement in the fields is several mm.
  double umax = 0;
  for (const std::string& f : d.motionFields) {
    const core::Image u = core::readNifti(f);
    for (std::size_t v = 0; v < u.numVoxels(); ++v)
      umax = std::max(umax, std::sqrt(std::pow(u.data[v], 2) + std::pow(u.data[v + u.numVoxels()], 2) +
                                      std::pow(u.data[v + 2 * u.numVoxels()], 2)));
  }
  std::printf("largest sampled displacement %.2f mm\n", umax);
  EXPECT_GT(umax, 2.0);
  EXPECT_LT(umax, 40.0);
  // Partial bones: 60 % of the template's points plus 10 % outliers.
  const nlohmann::json truth = nlohmann::json::parse(core::readFileBytes(miniDir() + "/truth/phantom.json"));
  EXPECT_EQ(truth["effects"]["gravity"], "off");
  const core::TriMesh full = core::readSurface(miniDir() + "/truth/model/mandible.obj");
  const core::TriMesh part = core::readSurface(d.surfaces.at("mandible"));
  EXPECT_NEAR(double(part.vertices.size()) / full.vertices.size(), 0.6 * 1.1, 0.01);
}

void checkFieldsPreserveVolumeLikeTheIncompressibleTruth() {
  // det(I + grad u) by central differences at voxels whose whole stencil is inside the
  // TF1 tongue: the truth is incompressible element-wise (0.1 %), so the sampled map must be
  // too, up to the trilinear sampling of a piecewise-smooth field.
  const core::SpeakerDataset d = core::readDataset(miniDir());
  const core::Image mask = core::readNifti(d.motionMask);
  std::vector<double> err;
  for (int tf : {4, 6, 9}) {
    const core::Image u = core::readNifti(d.motionFields[tf - 1]);
    const int nx = u.dims[0], ny = u.dims[1], nz = u.dims[2];
    for (int k = 1; k + 1 < nz; ++k)
      for (int j = 1; j + 1 < ny; ++j)
        for (int i = 1; i + 1 < nx; ++i) {
          bool interior = true;
          for (int c = -1; c <= 1 && interior; ++c)
            for (int b = -1; b <= 1 && interior; ++b)
              for (int a = -1; a <= 1 && interior; ++a) interior = mask.at(i + a, j + b, k + c) > 0.5f;
          if (!interior) continue;
          Eigen::Matrix3d G;
          for (int comp = 0; comp < 3; ++comp) {
            G(comp, 0) = (u.at(i + 1, j, k, comp) - u.at(i - 1, j, k, comp)) / (2 * u.spacing[0]);
            G(comp, 1) = (u.at(i, j + 1, k, comp) - u.at(i, j - 1, k, comp)) / (2 * u.spacing[1]);
            G(comp, 2) = (u.at(i, j, k + 1, comp) - u.at(i, j, k - 1, comp)) / (2 * u.spacing[2]);
          }
          err.push_back(std::abs((Eigen::Matrix3d::Identity() + G).determinant() - 1));
        }
  }
  ASSERT_GT(err.size(), 100u);
  std::sort(err.begin(), err.end());
  const double median = err[err.size() / 2], p90 = err[err.size() * 9 / 10];
  std::printf("|det(I + grad u) - 1| over %zu interior voxels: median %.4f, 90th percentile %.4f\n", err.size(), median, p90);
  EXPECT_LT(median, 0.02);
  EXPECT_LT(p90, 0.06);
}

void checkCinePartialVolumesGiveTheTruthTongueVolume() {
  const core::SpeakerDataset d = core::readDataset(miniDir());
  for (int tf : {1, 5, 9}) {
    char name[64];
    std::snprintf(name, sizeof name, "/truth/tongue_%02d.vtu", tf);
    const double truth = meshVolume(core::readVtu(miniDir() + name));
    const core::Image c = core::readNifti(d.cineVolumes[tf - 1]);
    double occ = 0;
    for (float v : c.data) occ += (v - 60.0) / 140.0;  // noise off: intensity = 60 + 140 x fraction (rounded)
    occ *= c.spacing.prod();
    std::printf("TF %d: truth tongue %.0f mm^3, cine %.0f mm^3 (%+.2f %%)\n", tf, truth, occ, 100 * (occ / truth - 1));
    EXPECT_NEAR(occ / truth, 1.0, 0.03);
  }
}

void checkTruthActivationsFollowTheUtterance() {
  const core::CsvTable a = core::readCsv(miniDir() + "/truth/activations.csv");
  EXPECT_EQ(a.numRows(), 9u);
  const int gga = a.column("GGA"), il = a.column("IL");
  double ggaMax = 0;
  for (const auto& r : a.rows) {
    ggaMax = std::max(ggaMax, r[gga]);
    EXPECT_EQ(r[il], 0.0);  // not in the seeds' table for /@-gis/
    for (std::size_t c = 1; c < r.size(); ++c) EXPECT_LE(r[c], 0.1 + 1e-12);
  }
  EXPECT_GT(ggaMax, 0.03);
  EXPECT_EQ(a.rows[0][gga], 0.0);
}

// One test (one process, one phantom: ctest runs each test in its own process).
TEST(Phantom, MiniSpeakerEndToEnd) {
  {
    SCOPED_TRACE("dataset");
    checkDatasetReadsValidatesAndStartsAtRest();
  }
  {
    SCOPED_TRACE("volume preservation");
    checkFieldsPreserveVolumeLikeTheIncompressibleTruth();
  }
  {
    SCOPED_TRACE("cine");
    checkCinePartialVolumesGiveTheTruthTongueVolume();
  }
  {
    SCOPED_TRACE("activations");
    checkTruthActivationsFollowTheUtterance();
  }
  {
    SCOPED_TRACE("tagged slices and HARP");
    phantomtest::checkTaggedSlicesGiveTheTruthInPlaneMotion(miniDir());
  }
  {
    SCOPED_TRACE("isotropic cine and demons");
    phantomtest::checkIsotropicCineAndDemonsSurfaceMotion(miniDir());
  }
  {
    SCOPED_TRACE("E-IDEA field");
    phantomtest::checkTaggedPipelineFieldIsAccurateAndIncompressible(miniDir());
  }
  {
    SCOPED_TRACE("jaw points");
    phantomtest::checkJawPointsGiveTheMandiblePose(miniDir());
  }
}

// The tagged pipeline against the truth of any full (not --compact) phantom dataset, e.g.
// preset a or b: OROSIM_TEST_PHANTOM_DIR=DIR (skipped without it: presets take 11 min to
// make). The same E-IDEA check as the mini's, per TF; its numbers are in docs/motion.md.
TEST(Phantom, TaggedPipelineOnAGivenFullPhantom) {
  const char* dir = std::getenv("OROSIM_TEST_PHANTOM_DIR");
  if (!dir) GTEST_SKIP() << "set OROSIM_TEST_PHANTOM_DIR to a full phantom dataset";
  motion::TaggedMotionOptions o;
  if (const char* v = std::getenv("OROSIM_TEST_HARP_SWEEP")) o.harpSweep = std::atoi(v) != 0;
  if (const char* v = std::getenv("OROSIM_TEST_HARP_GATE")) o.harpGate = std::atof(v);
  phantomtest::checkTaggedPipelineFieldIsAccurateAndIncompressible(dir, o);
}

// HARP's samples per TF on the same dataset, from the chain back to TF1 and the forward sweep.
TEST(Phantom, HarpSamplesOnAGivenFullPhantom) {
  const char* dir = std::getenv("OROSIM_TEST_PHANTOM_DIR");
  if (!dir) GTEST_SKIP() << "set OROSIM_TEST_PHANTOM_DIR to a full phantom dataset";
  const std::vector<int> tfs{5, 8, 10, 11, 12, 13, 15, 18, 22, 26};
  for (const bool sweep : {false, true}) phantomtest::reportHarpPerTf(dir, sweep, tfs);
}

// A small hand-made dataset for the reader's error paths.
class BadDataset : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / "orosim_bad_dataset").string();
    fs::remove_all(dir_);
    fs::create_directories(dir_ + "/s");
    core::TriMesh box;
    for (int i = 0; i < 8; ++i) box.vertices.push_back(core::Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1) * 40.0);
    box.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    d_.name = "bad";
    d_.times = {0.0, 0.04};
    for (const std::string& c : core::requiredSurfaces()) {
      d_.surfaces[c] = dir_ + "/s/" + c + ".obj";
      core::writeSurface(d_.surfaces[c], box);
    }
    core::Image u;
    u.dims = {4, 4, 4};
    u.ncomp = 3;
    u.data.assign(u.numVoxels() * 3, 0.0f);
    for (int n = 1; n <= 2; ++n) {
      d_.motionFields.push_back(dir_ + "/T_0" + std::to_string(n) + ".nii");
      core::writeNifti(d_.motionFields.back(), u);
    }
    core::writeDatasetManifest(d_, dir_);
  }
  nlohmann::json manifest() const { return nlohmann::json::parse(core::readFileBytes(dir_ + "/manifest.json")); }
  void writeManifest(const nlohmann::json& j) const { std::ofstream(dir_ + "/manifest.json") << j.dump(2); }
  std::string dir_;
  core::SpeakerDataset d_;
};

TEST_F(BadDataset, TheGoodOneReadsAndEachDefectIsNamed) {
  EXPECT_NO_THROW(core::validateDatasetData(core::readDataset(dir_)));
  nlohmann::json j = manifest();
  j["motion"]["fields"].erase(1);
  writeManifest(j);
  std::string e = expectInputError([&] { core::readDataset(dir_); });
  EXPECT_NE(e.find("manifest.json"), std::string::npos) << e;
  EXPECT_NE(e.find("motion.fields"), std::string::npos) << e;
  EXPECT_NE(e.find("2 TFs"), std::string::npos) << e;

  j = manifest();
  j["motion"]["fields"] = {"T_01.nii", "T_02.nii"};
  j["surfaces"].erase("hyoid");
  writeManifest(j);
  e = expectInputError([&] { core::readDataset(dir_); });
  EXPECT_NE(e.find("surfaces.hyoid"), std::string::npos) << e;

  j["surfaces"]["hyoid"] = "s/hyoid.obj";
  j["frames"]["times_s"] = {0.04, 0.0};
  writeManifest(j);
  e = expectInputError([&] { core::readDataset(dir_); });
  EXPECT_NE(e.find("times_s[1]"), std::string::npos) << e;

  j["frames"]["times_s"] = {0.0, 0.04};
  j["unit"] = "m";
  writeManifest(j);
  e = expectInputError([&] { core::readDataset(dir_); });
  EXPECT_NE(e.find("'unit'"), std::string::npos) << e;
}

TEST_F(BadDataset, WrongUnitsNanVoxelsAndMismatchedGridsAreRefused) {
  // A tongue in metres.
  core::TriMesh t = core::readSurface(d_.surfaces.at("tongue"));
  t.scale(1e-3);
  core::writeSurface(d_.surfaces.at("tongue"), t);
  std::string e = expectInputError([&] { core::validateDatasetData(core::readDataset(dir_)); });
  EXPECT_NE(e.find("tongue"), std::string::npos) << e;
  EXPECT_NE(e.find("metres"), std::string::npos) << e;
  t.scale(1e3);
  core::writeSurface(d_.surfaces.at("tongue"), t);
  // A NaN voxel: formatNifti refuses NaN, so patch the float in the file's bytes (data at
  // vox_offset 352).
  {
    const core::Image u = core::readNifti(d_.motionFields[1]);
    std::string bytes = core::readFileBytes(d_.motionFields[1]);
    const std::size_t offset = 352 + 4 * u.index(1, 2, 3, 0);
    const float nan = std::nanf("");
    std::memcpy(&bytes[offset], &nan, 4);
    std::ofstream(d_.motionFields[1], std::ios::binary) << bytes;
  }
  e = expectInputError([&] { core::validateDatasetData(core::readDataset(dir_)); });
  EXPECT_NE(e.find("T_02.nii"), std::string::npos) << e;
  EXPECT_NE(e.find("NaN"), std::string::npos) << e;
  // Another grid.
  core::Image v;
  v.dims = {5, 4, 4};
  v.ncomp = 3;
  v.data.assign(v.numVoxels() * 3, 0.0f);
  core::writeNifti(d_.motionFields[1], v);
  e = expectInputError([&] { core::validateDatasetData(core::readDataset(dir_)); });
  EXPECT_NE(e.find("grid differs"), std::string::npos) << e;
}

TEST(Phantom, BadOptionsAreInputErrors) {
  phantom::PhantomOptions o = phantom::phantomPreset("mini");
  o.effects.gravity = "sideways";
  EXPECT_THROW(phantom::makePhantom(o, (fs::temp_directory_path() / "orosim_phantom_bad").string()), InputError);
  EXPECT_THROW(phantom::phantomPreset("c"), InputError);
  // An existing directory that is not a dataset is never replaced.
  const fs::path keep = fs::temp_directory_path() / "orosim_phantom_keep";
  fs::create_directories(keep);
  std::ofstream(keep / "notes.txt") << "precious";
  o = phantom::phantomPreset("mini");
  EXPECT_THROW(phantom::makePhantom(o, keep.string()), InputError);
  EXPECT_TRUE(fs::exists(keep / "notes.txt"));
}
