// The bundled default speakers (data/speakers/, made by `orosim phantom --preset a|b
// --compact`): complete, valid datasets of different anatomy with the budget
// contents (int16 fields, three tagged slices per orientation, the isotropic cine), under
// 20 MB together.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "src/core/dataset.h"
#include "src/core/csv.h"
#include "src/core/dataset_tagged.h"
#include "src/core/io_surface.h"
#include "src/core/nifti.h"
#include "src/phantom/airway_truth.h"

using namespace orosim;
namespace fs = std::filesystem;

namespace {

core::Vec3 extent(const core::TriMesh& m) {
  core::Vec3 lo = m.vertices.front(), hi = lo;
  for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  return hi - lo;
}

}  // namespace

TEST(BundledSpeakers, ValidDifferentAndSmall) {
  const fs::path root = fs::path(OROSIM_SOURCE_DIR) / "data/speakers";
  std::uintmax_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) bytes += e.file_size();
  std::printf("data/speakers: %.1f MB\n", bytes / 1e6);
  EXPECT_LT(bytes, 20e6);
  std::vector<core::Vec3> tongue;
  for (const char* s : {"a", "b"}) {
    SCOPED_TRACE(s);
    const core::SpeakerDataset d = core::readDataset((root / s).string());
    EXPECT_NO_THROW(core::validateDatasetData(d));
    EXPECT_EQ(d.numFrames(), 26);
    EXPECT_EQ(d.keyFrames.size(), 4u);
    EXPECT_EQ(d.motionFields.size(), 26u);
    EXPECT_FALSE(d.airwayAreaFunction.empty());
    EXPECT_FALSE(d.jawPoints.empty());
    EXPECT_EQ(d.cineIsotropic.size(), 26u);
    ASSERT_FALSE(d.tagged.empty());
    const core::TaggedSeries tg = core::readTaggedSeries(d.tagged, d.dir, d.numFrames());
    std::map<std::string, int> per;
    for (const auto& sl : tg.slices) ++per[sl.orientation];
    EXPECT_EQ(per, (std::map<std::string, int>{{"axial", 3}, {"coronal", 3}, {"sagittal", 3}}));
    // The fields are int16 (NIfTI datatype 4) with scl_slope 0.01 mm.
    const core::Image f = core::readNifti(d.motionFields[10]);
    double worst = 0;
    for (float v : f.data) worst = std::max(worst, std::abs(v / 0.01 - std::nearbyint(v / 0.01)));
    EXPECT_LT(worst, 1e-3) << "not on the 0.01 mm grid";
    tongue.push_back(extent(core::readSurface(d.surfaces.at("tongue"))));
    std::printf("speaker %s: tongue %.1f x %.1f x %.1f mm\n", s, tongue.back()[0], tongue.back()[1], tongue.back()[2]);
  }
  EXPECT_GT((tongue[0] - tongue[1]).cwiseAbs().maxCoeff(), 2.0);  // different anatomy
}

// The compact datasets' TF1 airway segmentation is marched on the cine's 1.875 mm grid (a
// quarter of the truth grid's bytes); its area function must still agree with the truth's
// TF1 areas (1 mm grid, clean surface): the coarser grid and the 0.2 mm segmentation noise
// move the 20 areas by a few percent.
TEST(BundledSpeakers, CoarseAirwaySegmentationKeepsTheTruthAreas) {
  const fs::path root = fs::path(OROSIM_SOURCE_DIR) / "data/speakers";
  for (const char* s : {"a", "b"}) {
    SCOPED_TRACE(s);
    const core::SpeakerDataset d = core::readDataset((root / s).string());
    const core::TriMesh air = core::readSurface(d.surfaces.at("airway"));
    const airway::SegmentedAreaFunction af = phantom::areaFunctionOfMm(air);
    const core::CsvTable truth = core::readCsv((root / s / "truth/area_function.csv").string());
    ASSERT_EQ(af.sections.size(), 20u);
    double worst = 0, sum = 0;
    for (int p = 0; p < 20; ++p) {
      const double want = truth.rows[0][1 + p], got = af.sections[p].area * 1e6;
      const double rel = std::abs(got - want) / want;
      worst = std::max(worst, rel);
      sum += rel / 20;
    }
    std::printf("speaker %s: %zu airway faces; TF1 areas against the truth: mean %.1f %%, worst %.1f %%\n", s, air.faces.size(),
                100 * sum, 100 * worst);
    EXPECT_LT(sum, 0.03);
    EXPECT_LT(worst, 0.08);
    EXPECT_LT(air.faces.size(), 40000u);  // the coarse grid (the 1 mm grid gives about 100k)
  }
}

