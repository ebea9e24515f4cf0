// The orosim program as a user runs it: help, version, exit codes, template and inspect.
#include <gtest/gtest.h>

#include "tests/cli/cli_test_util.h"

#include "src/core/csv.h"
#include "src/core/io_vtk.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

using orosim::clitest::Result;
using orosim::clitest::run;
std::filesystem::path tmpDir(const std::string& name) { return orosim::clitest::scratchDir(name, false); }

}  // namespace

TEST(Cli, HelpListsTheSubcommands) {
  const Result r = run("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* sub : {"template", "inspect", "simulate"}) EXPECT_NE(r.out.find(sub), std::string::npos) << sub;
  const Result t = run("template --help");
  EXPECT_EQ(t.code, 0);
  EXPECT_NE(t.out.find("--params"), std::string::npos);
}

TEST(Cli, VersionAndUsageErrors) {
  const Result v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("orosim " OROSIM_VERSION), std::string::npos);
  EXPECT_EQ(run("").code, 2);            // a subcommand is required
  EXPECT_EQ(run("frobnicate").code, 2);  // unknown subcommand
  EXPECT_EQ(run("inspect /no/such/file.json").code, 2);
}

TEST(Cli, TemplateThenInspectJson) {
  const auto dir = tmpDir("template");
  const Result g = run("template --out " + dir.string());
  ASSERT_EQ(g.code, 0) << g.out;
  ASSERT_TRUE(std::filesystem::exists(dir / "model.json"));
  const Result i = run("inspect --json " + (dir / "model.json").string());
  ASSERT_EQ(i.code, 0) << i.out;
  const auto j = nlohmann::json::parse(i.out);
  EXPECT_EQ(j["components"]["tongue"]["element_types"]["hex8"].get<int>(), 720);
  EXPECT_EQ(j["components"]["tongue"]["quality"]["inverted"].get<int>(), 0);
  EXPECT_EQ(j["exciters"].size(), 27u);
  EXPECT_NEAR(j["bodies"]["mandible"]["mass_kg"].get<double>(), 0.2, 1e-15);
  // A mesh file on its own: the tongue's VTU declares mm.
  const Result m = run("inspect --json " + (dir / "tongue.vtu").string());
  ASSERT_EQ(m.code, 0) << m.out;
  const auto jm = nlohmann::json::parse(m.out);
  EXPECT_NEAR(jm["volume_cm3"].get<double>(), j["components"]["tongue"]["volume_cm3"].get<double>(), 1e-9);
  std::filesystem::remove_all(dir);
}

TEST(Cli, BadInputNamesTheFileAndExitsTwo) {
  const auto dir = tmpDir("bad");
  std::filesystem::create_directories(dir);
  const auto params = dir / "p.json";
  std::ofstream(params) << R"({"tongue_lenght": 1.0})";
  const Result r = run("template --params " + params.string() + " --out " + (dir / "t").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("p.json"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tongue_lenght"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "t" / "model.json"));
  const auto obj = dir / "broken.obj";
  std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
  const Result b = run("inspect " + obj.string());
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.out.find("broken.obj:3"), std::string::npos) << b.out;
  std::filesystem::remove_all(dir);
}

TEST(Cli, SimulateWritesASeriesAndASummary) {
  const auto dir = tmpDir("simulate");
  const std::string model = std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json";
  const Result r = run("simulate " + model + " --out " + dir.string() + " --activate GGP=0.3 --duration 0.03 --step 0.01");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  EXPECT_EQ(j["steps"].get<int>(), 3);
  EXPECT_GT(j["max_tongue_displacement_mm"].get<double>(), 0.01);  // GGP moves the tongue
  EXPECT_LE(j["max_element_volume_error"].get<double>(), 1e-3);
  EXPECT_LT(j["max_constraint_error_m"].get<double>(), 1e-9);
  for (int i = 0; i <= 3; ++i) {
    EXPECT_TRUE(std::filesystem::exists(dir / ("tongue_" + std::to_string(i) + ".vtu")));
    EXPECT_TRUE(std::filesystem::exists(dir / ("mandible_" + std::to_string(i) + ".vtp")));
  }
  for (const char* f : {"model.pvd", "markers.csv", "bodies.csv", "muscles.csv", "activations.csv", "area_function.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // The skinned airway's area function: 20 positive areas per step (plus the start), and the
  // acoustics reads the run: a neutral-like F1 from the template's tract.
  const orosim::core::CsvTable areas = orosim::core::readCsv((dir / "area_function.csv").string());
  ASSERT_EQ(areas.numRows(), 4u);
  ASSERT_EQ(areas.numColumns(), 21u);
  for (const auto& row : areas.rows)
    for (std::size_t c = 1; c < row.size(); ++c) EXPECT_GT(row[c], 10.0) << "plane " << c;
  const auto ac = tmpDir("simulate-acoustics");
  const Result a = run("acoustics --run " + dir.string() + " --out " + ac.string() + " --duration 0.1");
  ASSERT_EQ(a.code, 0) << a.out;
  const orosim::core::CsvTable f = orosim::core::readCsv((ac / "formants.csv").string());
  const double f1 = f.rows.front()[f.column("F1_tf_hz")];
  EXPECT_GT(f1, 400);
  EXPECT_LT(f1, 700);
  std::filesystem::remove_all(ac);
  EXPECT_EQ(run("simulate " + model + " --out " + dir.string() + " --activate GGP=2").code, 2);
  std::filesystem::remove_all(dir);
}

TEST(Cli, SimulateRejectsBadExcitationFiles) {
  const auto dir = tmpDir("simulate-bad");
  std::filesystem::create_directories(dir);
  const std::string model = std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json";
  const std::filesystem::path csv = dir / "ex.csv";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"time_s,GGP,XYZ\n0,0,0\n", "'XYZ' is not an exciter"},
      {"time_s,GGP\n0,0\n0.1,1.5\n", "ex.csv:3: column 'GGP': activation"},
      {"time_s,GGP\n0,0\n0.1,0.2\n0.05,0.1\n", "ex.csv:4: time"},
      {"time_s,GGP\n0,0\n0.1,nan\n", "ex.csv:3"},
      {"GGP\n0.1\n", "no column 'time_s'"}};
  for (const auto& [text, expect] : cases) {
    std::ofstream(csv) << text;
    const Result b = run("simulate " + model + " --out " + (dir / "run").string() + " --excitations " + csv.string() +
                         " --duration 0.01");
    EXPECT_EQ(b.code, 2) << text;
    EXPECT_NE(b.out.find(expect), std::string::npos) << b.out;
    EXPECT_FALSE(std::filesystem::exists(dir / "run")) << "nothing is written for bad input";
  }
  std::filesystem::remove_all(dir);
}

TEST(Cli, InverseTracksTargetsFromASimulation) {
  // Targets taken from a forward run (tongue dorsum nodes from its VTU series, the incisor
  // from markers.csv), then the inverse from rest must follow them.
  const auto dir = tmpDir("inverse");
  std::filesystem::create_directories(dir);
  const std::string model = std::string(OROSIM_SOURCE_DIR) + "/data/template/model.json";
  const Result r = run("simulate " + model + " --out " + (dir / "sim").string() +
                       " --activate GGP=0.3 --ramp 0.05 --duration 0.05 --step 0.01");
  ASSERT_EQ(r.code, 0) << r.out;
  const orosim::core::CsvTable markers = orosim::core::readCsv((dir / "sim" / "markers.csv").string());
  std::ofstream csv(dir / "targets.csv");
  csv.precision(17);
  csv << "# unit: mm\ntime_s";
  const std::vector<int> nodes = {533, 536, 540, 450, 620};
  for (int n : nodes) csv << ",n" << n << "_x,n" << n << "_y,n" << n << "_z";
  csv << ",marker:lower_incisor_x,marker:lower_incisor_y,marker:lower_incisor_z\n";
  for (int i = 0; i <= 5; ++i) {
    std::string unit;
    const orosim::core::VolumeMesh m = orosim::core::readVtu((dir / "sim" / ("tongue_" + std::to_string(i) + ".vtu")).string(), &unit);
    csv << markers.rows[i][0];
    for (int n : nodes) csv << "," << m.nodes[n][0] << "," << m.nodes[n][1] << "," << m.nodes[n][2];
    for (const char* q : {"lower_incisor_x", "lower_incisor_y", "lower_incisor_z"}) csv << "," << markers.rows[i][markers.column(q)];
    csv << "\n";
  }
  csv.close();
  const Result inv = run("inverse " + model + " --targets " + (dir / "targets.csv").string() + " --out " +
                         (dir / "inv").string() + " --qp boxqp");
  ASSERT_EQ(inv.code, 0) << inv.out;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "inv" / "summary.json"));
  EXPECT_EQ(j["steps"].get<int>(), 5);
  EXPECT_LT(j["tracking_error_mean_mm"].get<double>(), 0.1);
  EXPECT_EQ(j["interpolation"], "cubic");
  EXPECT_GE(j["rejected_per_step"].get<double>(), 0.0);
  // At most (1 + lineSearchSteps) x (maxIterations - 1 + dampingRetries) rejected forward steps.
  EXPECT_LE(j["rejected_per_step"].get<double>(), 18.0);
  EXPECT_GE(j["damping_retries_per_step"].get<double>(), 0.0);
  EXPECT_LE(j["damping_retries_per_step"].get<double>(), 3.0);
  const orosim::core::CsvTable acts = orosim::core::readCsv((dir / "inv" / "activations.csv").string());
  EXPECT_NEAR(acts.rows.back()[acts.column("GGP")], 0.3, 0.05);
  // A target outside the tongue is an input error naming the target.
  std::ofstream(dir / "bad.csv") << "time_s,p_x,p_y,p_z\n0,100,0,0\n0.01,100,0,0\n";
  const Result bad = run("inverse " + model + " --targets " + (dir / "bad.csv").string() + " --out " + (dir / "inv2").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("target 'p'"), std::string::npos) << bad.out;
  std::filesystem::remove_all(dir);
}

TEST(Cli, PhantomRejectsBadOptionsBeforeAnyWork) {
  const auto dir = orosim::clitest::scratchDir("phantom_bad", false);
  auto r = run("phantom --preset c --out " + dir.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("unknown preset 'c'"), std::string::npos) << r.out;
  r = run("phantom --gravity sideways --out " + dir.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("gravity 'sideways'"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir));
}
