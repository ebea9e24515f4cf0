// The bundled default speakers (data/speakers/, made by `orosim phantom --preset a|b
// --compact --no-cine --no-tagged`): complete, valid datasets of different anatomy, under
// 20 MB together.
#include <gtest/gtest.h>

#include <filesystem>

#include "src/core/dataset.h"
#include "src/core/io_surface.h"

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
    tongue.push_back(extent(core::readSurface(d.surfaces.at("tongue"))));
    std::printf("speaker %s: tongue %.1f x %.1f x %.1f mm\n", s, tongue.back()[0], tongue.back()[1], tongue.back()[2]);
  }
  EXPECT_GT((tongue[0] - tongue[1]).cwiseAbs().maxCoeff(), 2.0);  // different anatomy
}
