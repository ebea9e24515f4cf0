// Candidate ranking (issue 11, step 3) on linear problems whose answer is known: a residual
// made of re-fittable activations plus a known amount of one candidate.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <random>

#include "src/core/error.h"
#include "src/diagnose/ranking.h"

using namespace orosim;
using namespace orosim::diagnose;

namespace {
Eigen::MatrixXd randomMatrix(int rows, int cols, std::mt19937& g) {
  std::normal_distribution<double> n(0, 1);
  Eigen::MatrixXd A(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) A(i, j) = n(g);
  return A;
}
}  // namespace

TEST(Ranking, TheHiddenCandidateWinsWithItsAmplitudeAndAbsorbableOnesScoreNothing) {
  std::mt19937 g(7);
  const Eigen::MatrixXd Ja = randomMatrix(60, 5, g);
  const Eigen::VectorXd s1 = randomMatrix(60, 1, g).col(0), s3 = randomMatrix(60, 1, g).col(0);
  const Eigen::VectorXd s2 = Ja * Eigen::VectorXd::LinSpaced(5, 1, 2);  // activations can make it
  const Eigen::VectorXd b = randomMatrix(5, 1, g).col(0);
  RankingInput in;
  in.activationSensitivity = Ja;
  in.residual = Ja * b + 2.0 * s1;  // the model lacks 2 units of candidate 1
  in.weights = Eigen::VectorXd::Constant(60, 3.0);
  const std::vector<Candidate> c = {{"absorbable", s2}, {"hidden", s1}, {"other", s3}, {"hidden-alike", s1 + 0.05 * s3}};
  const std::vector<CandidateScore> r = rankCandidates(in, c);
  ASSERT_EQ(r.size(), 4u);
  // Exactly: P r = 2 P s1 (P Ja = 0 with lambda = 0), so theta = 2 and T = 4 s1p' W s1p.
  const CandidateScore* hidden = nullptr;
  for (const auto& s : r)
    if (s.name == "hidden") hidden = &s;
  ASSERT_NE(hidden, nullptr);
  EXPECT_NEAR(hidden->theta, 2.0, 1e-10);
  EXPECT_TRUE(r[0].name == "hidden" || r[0].name == "hidden-alike");
  EXPECT_EQ(r.back().name, "absorbable");
  EXPECT_NEAR(r.back().score, 0.0, 1e-12 * hidden->score);
  EXPECT_NEAR(r.back().absorbed, 1.0, 1e-12);
  // A candidate nearly parallel to the hidden one is reported as confounded with it.
  EXPECT_NE(std::find(hidden->confoundedWith.begin(), hidden->confoundedWith.end(), "hidden-alike"), hidden->confoundedWith.end());
  for (const auto& s : r) {
    if (s.name == "other") {
      EXPECT_TRUE(s.confoundedWith.empty());
    }
  }
}

TEST(Ranking, RidgeAndWeightsEnterAsTheFormulaSays) {
  std::mt19937 g(3);
  const Eigen::MatrixXd Ja = randomMatrix(30, 3, g);
  const Eigen::VectorXd s = randomMatrix(30, 1, g).col(0), r = randomMatrix(30, 1, g).col(0);
  Eigen::VectorXd w(30);
  for (int i = 0; i < 30; ++i) w[i] = 0.5 + (i % 4);
  RankingInput in{r, Ja, w, 0.7};
  const CandidateScore got = rankCandidates(in, {{"k", s}}).front();
  // The formula written out with dense matrices.
  const Eigen::MatrixXd W = w.asDiagonal();
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(30, 30) -
                            Ja * (Ja.transpose() * W * Ja + 0.7 * Eigen::MatrixXd::Identity(3, 3)).inverse() * Ja.transpose() * W;
  const Eigen::VectorXd p = P * s;
  const double e = p.dot(W * p);
  EXPECT_NEAR(got.score, std::pow(p.dot(W * r), 2) / e, 1e-12 * got.score);
  EXPECT_NEAR(got.theta, p.dot(W * r) / e, 1e-12 * std::abs(got.theta));
  EXPECT_NEAR(got.absorbed, 1 - e / s.dot(W * s), 1e-12);
}

TEST(Ranking, MismatchedSizesAreRefused) {
  RankingInput in;
  in.residual = Eigen::VectorXd::Ones(4);
  in.activationSensitivity = Eigen::MatrixXd::Ones(3, 2);
  EXPECT_THROW(rankCandidates(in, {{"a", Eigen::VectorXd::Ones(4)}}), InputError);
  in.activationSensitivity.resize(4, 0);
  EXPECT_THROW(rankCandidates(in, {{"a", Eigen::VectorXd::Ones(5)}}), InputError);
  in.lambda = -1;
  EXPECT_THROW(rankCandidates(in, {{"a", Eigen::VectorXd::Ones(4)}}), InputError);
}

TEST(Ranking, BlocksWithTheirOwnActivationsEqualTheBlockDiagonalProblem) {
  // Three steps, each with its own activations (4, 3, 5 columns) and 20-30 observations, two
  // candidates and a residual of 1.5 units of the first beyond the activations: the block
  // version gives the dense version's numbers with Ja block-diagonal, to round-off, and
  // finds theta = 1.5 (lambda = 0, where the projection removes the activations exactly).
  std::mt19937 g(11);
  const int rows[] = {20, 25, 30}, cols[] = {4, 3, 5};
  std::vector<RankingBlock> blocks;
  int m = 0, n = 0;
  for (int b = 0; b < 3; ++b) m += rows[b], n += cols[b];
  Eigen::MatrixXd Ja = Eigen::MatrixXd::Zero(m, n);
  Eigen::VectorXd r(m), s1(m), s2(m), w(m);
  int r0 = 0, c0 = 0;
  for (int b = 0; b < 3; ++b) {
    RankingBlock k;
    k.activationSensitivity = randomMatrix(rows[b], cols[b], g);
    const Eigen::VectorXd a = randomMatrix(rows[b], 1, g).col(0), c = randomMatrix(rows[b], 1, g).col(0);
    k.signatures = {a, c};
    k.weights = Eigen::VectorXd::LinSpaced(rows[b], 0.5, 2.0);
    k.residual = k.activationSensitivity * randomMatrix(cols[b], 1, g).col(0) + 1.5 * a;
    Ja.block(r0, c0, rows[b], cols[b]) = k.activationSensitivity;
    r.segment(r0, rows[b]) = k.residual;
    s1.segment(r0, rows[b]) = a;
    s2.segment(r0, rows[b]) = c;
    w.segment(r0, rows[b]) = k.weights;
    blocks.push_back(k);
    r0 += rows[b];
    c0 += cols[b];
  }
  const std::vector<CandidateScore> got = rankCandidates(blocks, {"first", "second"});
  RankingInput dense{r, Ja, w, 0.0};
  const std::vector<CandidateScore> want = rankCandidates(dense, {{"first", s1}, {"second", s2}});
  ASSERT_EQ(got.size(), 2u);
  ASSERT_EQ(want.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(got[k].name, want[k].name);
    EXPECT_NEAR(got[k].score, want[k].score, 1e-10 * want[0].score);
    EXPECT_NEAR(got[k].theta, want[k].theta, 1e-10);
    EXPECT_NEAR(got[k].absorbed, want[k].absorbed, 1e-12);
  }
  EXPECT_EQ(got[0].name, "first");
  EXPECT_NEAR(got[0].theta, 1.5, 1e-10);
  // A block with a signature count that does not match the names is refused, naming it.
  blocks[1].signatures.pop_back();
  try {
    rankCandidates(blocks, {"first", "second"});
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("block 1"), std::string::npos) << e.what();
  }
}
