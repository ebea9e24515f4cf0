// Sparse solves: CHOLMOD on SPD systems, the UMFPACK fall-back on indefinite ones.
#include <gtest/gtest.h>

#include <cmath>

#include "fem/linear_solver.h"

using namespace orosim::fem;

namespace {
Eigen::SparseMatrix<double> laplacian(int n, double shift) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.0 + shift);
    if (i > 0) t.emplace_back(i, i - 1, -1.0);
    if (i + 1 < n) t.emplace_back(i, i + 1, -1.0);
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}
}  // namespace

TEST(LinearSolver, CholeskyThenLuFallbackOnIndefiniteMatrices) {
  const int n = 200;
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  LinearSolver s;
  const Eigen::SparseMatrix<double> spd = laplacian(n, 0.01);
  ASSERT_TRUE(s.factorize(spd));
  EXPECT_FALSE(s.usedFallback());
  EXPECT_LT((spd * s.solve(b) - b).norm() / b.norm(), 1e-10);
  // Same pattern, shifted to be indefinite (eigenvalues of the Laplacian span (0, 4)).
  const Eigen::SparseMatrix<double> ind = laplacian(n, -1.3);
  ASSERT_TRUE(s.factorize(ind));
  EXPECT_TRUE(s.usedFallback());
  EXPECT_LT((ind * s.solve(b) - b).norm() / b.norm(), 1e-9);
  EXPECT_EQ(s.factorizations(), 2);
}

TEST(LinearSolver, OneThreadAndTwoThreadsSolveAGridLaplacianAlike) {
  // A 3D grid Laplacian large enough for CHOLMOD's supernodal code to open its parallel
  // regions: on one thread they run through the interposed GOMP_parallel (linear_solver.cpp),
  // on two through libgomp's teams. Both must solve the system; several right-hand sides at
  // once must equal one by one.
  const int g = 18, n = g * g * g;
  std::vector<Eigen::Triplet<double>> t;
  auto id = [&](int i, int j, int k) { return (k * g + j) * g + i; };
  for (int k = 0; k < g; ++k)
    for (int j = 0; j < g; ++j)
      for (int i = 0; i < g; ++i) {
        const int r = id(i, j, k);
        t.emplace_back(r, r, 6.01);
        if (i > 0) t.emplace_back(r, id(i - 1, j, k), -1.0);
        if (i + 1 < g) t.emplace_back(r, id(i + 1, j, k), -1.0);
        if (j > 0) t.emplace_back(r, id(i, j - 1, k), -1.0);
        if (j + 1 < g) t.emplace_back(r, id(i, j + 1, k), -1.0);
        if (k > 0) t.emplace_back(r, id(i, j, k - 1), -1.0);
        if (k + 1 < g) t.emplace_back(r, id(i, j, k + 1), -1.0);
      }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  Eigen::MatrixXd B(n, 3);
  for (int i = 0; i < n; ++i) B.row(i) << std::sin(0.01 * i), 1.0, (i % 7) - 3.0;
  Eigen::MatrixXd X[2];
  for (int threads : {1, 2}) {
    LinearSolver s;
    s.setThreads(threads);
    ASSERT_TRUE(s.factorize(A));
    ASSERT_FALSE(s.usedFallback());
    X[threads - 1] = s.solve(B);
    EXPECT_LT((A * X[threads - 1] - B).norm() / B.norm(), 1e-12) << threads << " thread(s)";
    for (int c = 0; c < B.cols(); ++c)
      EXPECT_LT((s.solve(Eigen::VectorXd(B.col(c))) - X[threads - 1].col(c)).norm(), 1e-12 * X[threads - 1].col(c).norm());
  }
  EXPECT_LT((X[0] - X[1]).norm(), 1e-12 * X[0].norm());
}
