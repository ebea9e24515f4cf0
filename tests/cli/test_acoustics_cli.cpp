// orosim acoustics as a user runs it: a uniform tube gives F1 near c / 4L in formants.csv and
// writes every output; a run directory with a time-varying area function and ground truth;
// a bad file exits 2 naming its line and writes nothing.
#include <gtest/gtest.h>

#include "tests/cli/cli_test_util.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

using orosim::clitest::Result;
Result runOrosim(const std::string& args) { return orosim::clitest::run(args); }
std::filesystem::path freshDir(const std::string& name) { return orosim::clitest::scratchDir(name, true); }

// Column `name` of a CSV written by orosim (comments '#', one header row).
std::vector<double> column(const std::filesystem::path& file, const std::string& name) {
  std::ifstream in(file);
  std::string line;
  std::vector<std::string> header;
  std::vector<double> out;
  int col = -1;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string field;
    std::vector<std::string> fields;
    while (std::getline(ss, field, ',')) fields.push_back(field);
    if (col < 0) {
      for (std::size_t i = 0; i < fields.size(); ++i)
        if (fields[i] == name) col = static_cast<int>(i);
      if (col < 0) return out;
      continue;
    }
    out.push_back(std::stod(fields.at(col)));
  }
  return out;
}

}  // namespace

TEST(CliAcoustics, UniformTubeGivesQuarterWaveF1AndAllOutputs) {
  const auto dir = freshDir("acoustics_uniform");
  {
    std::ofstream f(dir / "uniform.csv");
    f << "# order: lips-first\n# unit: mm\nsection,area_mm2,length_mm\n";
    for (int i = 1; i <= 20; ++i) f << i << ",300,8.75\n";
  }
  const Result r = runOrosim("acoustics --area " + (dir / "uniform.csv").string() + " --out " + (dir / "out").string() + " --duration 0.3");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"formants.csv", "transfer_function.csv", "transfer_function.svg", "area_function.svg", "speech.wav"})
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / f)) << f;
  // c / 4L = 350 / 0.7 = 500 Hz; walls and the lip load move it by a few per cent.
  const std::vector<double> tf = column(dir / "out" / "formants.csv", "F1_tf_hz"), lpc = column(dir / "out" / "formants.csv", "F1_lpc_hz");
  ASSERT_FALSE(tf.empty());
  ASSERT_EQ(tf.size(), lpc.size());
  EXPECT_NEAR(tf[tf.size() / 2], 500.0, 0.06 * 500);
  EXPECT_NEAR(lpc[lpc.size() / 2], 500.0, 0.15 * 500);
  std::filesystem::remove_all(dir);
}

TEST(CliAcoustics, RunDirectoryWithTimeVaryingAreasAndTruth) {
  const auto dir = freshDir("acoustics_run");
  for (const char* name : {"area_function.csv", "area_function_truth.csv"}) {
    std::ofstream f(dir / name);
    f << "# order: lips-first\n# section_length_mm: 8.5\ntime_s";
    for (int i = 1; i <= 20; ++i) f << ",area_" << i << "_mm2";
    f << "\n";
    for (double t : {0.0, 0.1, 0.2}) {
      f << t;
      for (int i = 1; i <= 20; ++i) f << "," << (i < 10 ? 500 + 1000 * t : 150 - 200 * t);
      f << "\n";
    }
  }
  const Result r = runOrosim("acoustics --run " + dir.string() + " --out " + (dir / "out").string() + " --tension 0.8");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::vector<double> t = column(dir / "out" / "formants.csv", "time_s");
  ASSERT_GE(t.size(), 10u);
  std::ifstream svg(dir / "out" / "area_function.svg");
  const std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("ground truth"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(CliAcoustics, BadAreaFileExitsTwoNamingTheLineAndWritesNothing) {
  const auto dir = freshDir("acoustics_bad");
  {
    std::ofstream f(dir / "bad.csv");
    f << "# order: glottis-first\nsection,area_mm2,length_mm\n1,300,8.75\n2,300,8.75\n3,-4,8.75\n4,300,8.75\n";
  }
  const Result r = runOrosim("acoustics --area " + (dir / "bad.csv").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("bad.csv:5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("area_mm2"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "formants.csv"));
  // Unknown column, missing order, non-monotone time.
  std::ofstream(dir / "col.csv") << "# order: lips-first\nsection,area_cm2,length_mm\n1,3,8\n";
  Result c = runOrosim("acoustics --area " + (dir / "col.csv").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.out.find("area_cm2"), std::string::npos) << c.out;
  std::ofstream(dir / "order.csv") << "section,area_mm2,length_mm\n1,3,8\n";
  c = runOrosim("acoustics --area " + (dir / "order.csv").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.out.find("order: lips-first"), std::string::npos) << c.out;
  std::ofstream(dir / "time.csv") << "# order: lips-first\n# section_length_mm: 8\ntime_s,area_1_mm2,area_2_mm2\n0,3,3\n0.2,3,3\n0.1,3,3\n";
  c = runOrosim("acoustics --area " + (dir / "time.csv").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.out.find("time.csv:6"), std::string::npos) << c.out;
  std::ofstream(dir / "nan.csv") << "# order: lips-first\nsection,area_mm2,length_mm\n1,nan,8\n";
  c = runOrosim("acoustics --area " + (dir / "nan.csv").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.out.find("nan.csv:3"), std::string::npos) << c.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  std::filesystem::remove_all(dir);
}

TEST(CliAcoustics, AClosedSectionIsRaisedToTheAreaFloor) {
  // The airway reports exactly 0 where it is closed; the acoustics accepts it and raises it
  // (and anything smaller) to --area-floor (1 mm^2 by default), saying how many it raised.
  const auto dir = freshDir("acoustics_closed");
  {
    std::ofstream f(dir / "closed.csv");
    f << "# order: lips-first\n# unit: mm\nsection,area_mm2,length_mm\n";
    for (int i = 1; i <= 20; ++i) f << i << "," << (i == 12 ? 0 : 300) << ",8.75\n";
  }
  const Result r = runOrosim("acoustics --area " + (dir / "closed.csv").string() + " --out " + (dir / "out").string() + " --duration 0.2");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("1 section area(s) below 1 mm^2"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "speech.wav"));
  std::filesystem::remove_all(dir);
}
