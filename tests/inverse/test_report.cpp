// The inverse run's reports: key-frame parsing, the mean +- std tables against hand-computed
// values, interpolation of recorded positions to a key time, the activation plot's panels
// and SVG, and the checkpoint file (round trip, foreign fingerprint, truncation).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <unistd.h>

#include "inverse/checkpoint.h"
#include "inverse/report.h"
#include "src/core/error.h"

using namespace orosim;
using inverse::Vec3;

TEST(InverseReport, KeyFramesAreTimeFrameNumbersOrTimes) {
  const std::vector<double> times{0.0, 0.04, 0.08, 0.12};
  const auto k = inverse::parseKeyFrames("2, 4", times, "--key-frames");
  ASSERT_EQ(k.size(), 2u);
  EXPECT_EQ(k[0].label, "TF2");
  EXPECT_EQ(k[0].frame, 2);
  EXPECT_DOUBLE_EQ(k[0].time, 0.04);
  EXPECT_DOUBLE_EQ(k[1].time, 0.12);
  EXPECT_THROW(inverse::parseKeyFrames("5", times, "x"), InputError);
  EXPECT_THROW(inverse::parseKeyFrames("0", times, "x"), InputError);
  EXPECT_THROW(inverse::parseKeyFrames("2.5", times, "x"), InputError);
  EXPECT_THROW(inverse::parseKeyFrames("2,,3", times, "x"), InputError);
  const auto t = inverse::parseKeyTimes("0.05,0.1", "--key-times");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t[1].time, 0.1);
  EXPECT_EQ(t[1].frame, 0);
  EXPECT_THROW(inverse::parseKeyTimes("abc", "x"), InputError);
  try {
    inverse::parseKeyFrames("9", times, "--key-frames");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("beyond the targets' 4 time frames"), std::string::npos) << e.what();
  }
}

TEST(InverseReport, MeanAndStdOverTargetsMatchHandValues) {
  const inverse::ErrorStats s = inverse::errorStats({1, 2, 3, 6});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_NEAR(s.std, std::sqrt((4 + 1 + 0 + 9) / 3.0), 1e-15);
  EXPECT_DOUBLE_EQ(s.max, 6.0);
  EXPECT_EQ(inverse::errorStats({2}).std, 0.0);
}

TEST(InverseReport, KeyFrameErrorsInterpolateTheRecordedPositions) {
  // Two targets (a tissue point and a marker) moving linearly; the model lags by a known
  // offset that grows linearly in time, so the interpolated error is exact.
  inverse::Trajectories traj;
  traj.times = {0.0, 0.1};
  traj.positions = {{Vec3(0, 0, 0), Vec3(1, 0, 0)}, {Vec3(0, 0.1, 0), Vec3(1, 0.2, 0)}};
  std::vector<double> times{0.0, 0.04, 0.08, 0.1};
  std::vector<std::vector<Vec3>> pos;
  for (double t : times) pos.push_back({traj.position(0, t) + Vec3(0, 0, 10 * t), traj.position(1, t) + Vec3(20 * t, 0, 0)});
  const std::vector<inverse::KeyFrame> keys{{"t=0.05", 0.05, 0}, {"TF2", 0.1, 2}};
  const auto e = inverse::keyFrameErrors(keys, times, pos, traj, {false, true});
  ASSERT_EQ(e.size(), 2u);
  EXPECT_NEAR(e[0].perTarget[0], 0.5, 1e-12);
  EXPECT_NEAR(e[0].perTarget[1], 1.0, 1e-12);
  EXPECT_EQ(e[0].tongue.count, 1);
  EXPECT_EQ(e[0].jaw.count, 1);
  EXPECT_NEAR(e[0].tongue.mean, 0.5, 1e-12);
  EXPECT_NEAR(e[0].jaw.mean, 1.0, 1e-12);
  EXPECT_NEAR(e[0].all.mean, 0.75, 1e-12);
  EXPECT_NEAR(e[0].all.std, std::sqrt(2 * 0.25 * 0.25), 1e-12);
  EXPECT_NEAR(e[1].perTarget[1], 2.0, 1e-12);
  EXPECT_THROW(inverse::keyFrameErrors({{"late", 0.2, 0}}, times, pos, traj, {false, true}), InputError);
}

TEST(InverseReport, ActivationPanelsFollowTheSeedsFigure) {
  const std::vector<std::string> names{"GGA", "GGM", "GGP", "HG", "STY", "VERTA", "VERTM", "VERTP", "TRANSA", "TRANSM",
                                       "TRANSP", "IL", "SL", "GH", "MH", "AT", "MT", "PT", "SM", "DM", "MP", "SP",
                                       "IP", "AD", "PD", "SH", "SH_L", "OH", "TRANSA_R"};
  const auto p = inverse::activationPanels(names);
  std::map<std::string, std::vector<std::string>> byTitle;
  std::size_t total = 0;
  for (const auto& [title, idx] : p) {
    for (int i : idx) byTitle[title].push_back(names[i]);
    total += idx.size();
  }
  EXPECT_EQ(total, names.size());  // every exciter in exactly one panel
  EXPECT_EQ(byTitle["VERT (verticalis A/M/P)"], (std::vector<std::string>{"VERTA", "VERTM", "VERTP"}));
  EXPECT_EQ(byTitle["TRANS (transversus A/M/P)"], (std::vector<std::string>{"TRANSA", "TRANSM", "TRANSP", "TRANSA_R"}));
  EXPECT_EQ(byTitle["jaw closers: AT MT PT SM DM MP"].size(), 6u);
  EXPECT_EQ(byTitle["other exciters"], (std::vector<std::string>{"OH"}));  // e.g. an infrahyoid exciter
  // The SVG: one polyline per exciter, A/M/P in red/blue/green, key frames drawn.
  std::vector<double> t{0.0, 0.01, 0.02};
  std::vector<std::vector<double>> a(3, std::vector<double>(names.size(), 0.25));
  const std::string svg = inverse::activationPlotSvg(t, a, names, {{"TF2", 0.01, 2}}, "test");
  const std::regex line("<polyline class=\"exciter\" data-exciter=\"([A-Z_]+)\" fill=\"none\" stroke=\"(#[0-9a-f]{6})\"");
  std::map<std::string, std::string> colour;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), line); it != std::sregex_iterator(); ++it)
    colour[(*it)[1]] = (*it)[2];
  EXPECT_EQ(colour.size(), names.size());
  EXPECT_EQ(colour["VERTA"], "#d62728");
  EXPECT_EQ(colour["VERTM"], "#1f77b4");
  EXPECT_EQ(colour["TRANSP"], "#2ca02c");
  EXPECT_NE(svg.find(">TF2</text>"), std::string::npos);
  EXPECT_EQ(svg.rfind("</svg>\n"), svg.size() - 7);
  EXPECT_THROW(inverse::activationPlotSvg(t, {{0.1}}, names, {}, "x"), InputError);
}

TEST(InverseCheckpoint, RoundTripIsExactAndForeignFilesAreRejected) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("orosim_ckpt_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  inverse::Checkpoint c;
  c.fingerprint = "model abc steps 10";
  c.model.x = Eigen::VectorXd::LinSpaced(7, -1.0 / 3, 5.0 / 7);
  c.model.v = Eigen::VectorXd::Constant(7, std::nextafter(1.0, 2.0));
  c.model.t = 0.07;
  c.model.pressure = {1e-300, -2.5};
  c.model.bodies = {0.1, 0.2, 0.3};
  c.model.activations = {0.5};
  c.model.cache.x = c.model.x;
  c.model.cache.f = -c.model.x;
  std::vector<Eigen::Triplet<double>> tr{{0, 0, 1.0 / 3}, {2, 1, -7.0}, {6, 6, 1e-17}};
  c.model.cache.K.resize(7, 7);
  c.model.cache.K.setFromTriplets(tr.begin(), tr.end());
  c.model.couplingMultipliers = Eigen::VectorXd::Constant(2, M_PI);
  c.controller.aPrev = {0.125, 1.0 / 7};
  c.controller.steps = 7;
  c.blocks["rows"] = {3, 1, 2, 3};
  c.texts["files"] = {"tongue_0.vtu", "tongue_5.vtu"};
  const std::string path = (dir / "state.bin").string();
  inverse::writeCheckpoint(path, c);
  const inverse::Checkpoint r = inverse::readCheckpoint(path, c.fingerprint);
  EXPECT_EQ(r.model.x, c.model.x);  // bit for bit
  EXPECT_EQ(r.model.v, c.model.v);
  EXPECT_EQ(r.model.t, c.model.t);
  EXPECT_EQ(r.model.pressure, c.model.pressure);
  EXPECT_EQ(r.model.bodies, c.model.bodies);
  EXPECT_EQ(r.model.cache.f, c.model.cache.f);
  EXPECT_EQ((r.model.cache.K - c.model.cache.K).norm(), 0.0);
  EXPECT_EQ(r.model.cache.K.nonZeros(), 3);
  EXPECT_EQ(r.model.couplingMultipliers, c.model.couplingMultipliers);
  EXPECT_EQ(r.controller.aPrev, c.controller.aPrev);
  EXPECT_EQ(r.controller.steps, 7);
  EXPECT_EQ(r.blocks.at("rows"), c.blocks.at("rows"));
  EXPECT_EQ(r.texts.at("files"), c.texts.at("files"));
  // Another run's checkpoint, a truncated file, a foreign file: InputError naming the file.
  EXPECT_THROW(inverse::readCheckpoint(path, "model xyz steps 10"), InputError);
  {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  try {
    inverse::readCheckpoint(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::ofstream(path) << "time_s,a\n0,1\n";
  EXPECT_THROW(inverse::readCheckpoint(path), InputError);
  EXPECT_THROW(inverse::readCheckpoint((dir / "missing.bin").string()), InputError);
  fs::remove_all(dir);
}
