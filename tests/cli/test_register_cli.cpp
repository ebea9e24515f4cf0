// orosim register from the command line: a dataset made of the template's own surfaces is
// registered (exit 0, a model directory that loads, the report), and bad inputs exit 2 with
// a message naming the file and the component: a surface 1000x too large, a missing
// component, a non-manifold and an open tongue, an --out that is someone else's directory.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "src/core/io_surface.h"
#include "src/core/model_loader.h"
#include "src/core/nifti.h"

namespace orosim {
namespace {

namespace fs = std::filesystem;
using clitest::run;

core::TriMesh templateTongueMm() {
  const core::LoadedModel m = core::loadModel(std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json");
  core::VolumeMesh t = m.components.at("tongue");
  t.scale(1000);
  return t.boundarySurface();
}

// A one-TF dataset: the template's own surfaces (mm), one zero displacement field.
fs::path makeDataset(const std::string& name, const core::TriMesh& tongue, bool withHyoid = true) {
  const fs::path d = clitest::scratchDir(name, true);
  fs::create_directories(d / "surfaces");
  fs::create_directories(d / "motion");
  core::SurfaceWriteOptions w;
  w.unit = "mm";
  core::writeSurface((d / "surfaces/tongue.ply").string(), tongue, w);
  nlohmann::json surf = {{"tongue", "surfaces/tongue.ply"}};
  for (const std::string c : {"palate", "airway", "mandible", "hyoid"}) {
    if (c == "hyoid" && !withHyoid) continue;
    fs::copy_file(std::string(OROSIM_SOURCE_DIR) + "/data/template/" + c + ".obj", d / ("surfaces/" + c + ".obj"));
    surf[c] = "surfaces/" + c + ".obj";
  }
  core::Image f;
  f.dims = {2, 2, 2};
  f.ncomp = 3;
  f.data.assign(24, 0.0f);
  f.intentCode = 1007;
  core::writeNifti((d / "motion/T_01.nii.gz").string(), f);
  nlohmann::json j = {{"format", "orosim-speaker-dataset"}, {"version", 1}, {"unit", "mm"}, {"name", name},
                      {"frames", {{"count", 1}, {"times_s", {0.0}}}}, {"surfaces", surf},
                      {"partial_surfaces", withHyoid ? nlohmann::json{"mandible", "hyoid"} : nlohmann::json{"mandible"}},
                      {"motion", {{"fields", {"motion/T_01.nii.gz"}}}}};
  std::ofstream(d / "manifest.json") << j.dump(2);
  return d;
}

TEST(RegisterCli, TemplateSurfacesGiveAModelThatLoads) {
  const fs::path d = makeDataset("reg_ok", templateTongueMm());
  const fs::path out = clitest::scratchDir("reg_ok_out", false);
  const auto r = run("register --template " + std::string(OROSIM_SOURCE_DIR) + "/data/template --speaker " + d.string() +
                     " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"model.json", "tongue.vtu", "mandible.obj", "airway_centreline.csv", "registration.json",
                        "registration_errors.csv", "element_quality.csv", "element_quality.svg"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  const core::LoadedModel m = core::loadModel((out / "model.json").string());
  EXPECT_EQ(m.spec.name, "reg_ok");
  std::ifstream in(out / "registration.json");
  const nlohmann::json rep = nlohmann::json::parse(in);
  for (const auto& c : rep["components"]) {
    // The speaker is the template: every component ends within a fraction of a millimetre.
    EXPECT_LT(c["registered"]["mean_mm"].get<double>(), 0.2) << c["name"];
  }
  EXPECT_EQ(rep["element_quality"]["tongue"].size(), 3u);
  EXPECT_EQ(rep["pre_alignment"]["candidates"].get<int>(), 25);  // the orientation search: the identity and 24 turns
  // A second run replaces the directory it wrote; without the orientation search one start.
  EXPECT_EQ(run("register --speaker " + d.string() + " --out " + out.string() + " --template " + std::string(OROSIM_SOURCE_DIR) +
                "/data/template --no-orientation-search").code,
            0);
  std::ifstream again(out / "registration.json");
  EXPECT_EQ(nlohmann::json::parse(again)["pre_alignment"]["candidates"].get<int>(), 1);
}

TEST(RegisterCli, BadInputsExitTwoNamingFileAndComponent) {
  const std::string tpl = " --template " + std::string(OROSIM_SOURCE_DIR) + "/data/template";
  core::TriMesh big = templateTongueMm();
  big.scale(1000);
  fs::path d = makeDataset("reg_big", big);
  auto r = run("register --speaker " + d.string() + " --out " + clitest::scratchDir("reg_big_out", false).string() + tpl);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("tongue.ply"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'tongue'"), std::string::npos) << r.out;

  d = makeDataset("reg_missing", templateTongueMm(), false);
  r = run("register --speaker " + d.string() + " --out " + clitest::scratchDir("reg_missing_out", false).string() + tpl);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("hyoid"), std::string::npos) << r.out;

  core::TriMesh nm = templateTongueMm();
  nm.vertices.push_back(nm.vertices[nm.faces[0][0]] + core::Vec3(0, 0, 5));
  nm.faces.push_back({nm.faces[0][0], nm.faces[0][1], static_cast<int>(nm.vertices.size()) - 1});
  d = makeDataset("reg_nm", nm);
  r = run("register --speaker " + d.string() + " --out " + clitest::scratchDir("reg_nm_out", false).string() + tpl);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("non-manifold"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tongue.ply"), std::string::npos) << r.out;

  core::TriMesh open = templateTongueMm();
  open.faces.resize(open.faces.size() * 2 / 3);
  d = makeDataset("reg_open", open);
  r = run("register --speaker " + d.string() + " --out " + clitest::scratchDir("reg_open_out", false).string() + tpl);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("is open"), std::string::npos) << r.out;

  // --out names a directory another command (or a person) owns: refused, left alone.
  const fs::path other = clitest::scratchDir("reg_other", true);
  std::ofstream(other / "keep.txt") << "mine";
  r = run("register --speaker " + d.string() + " --out " + other.string() + tpl);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("is not an earlier register output"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(other / "keep.txt"));
}

}  // namespace
}  // namespace orosim
