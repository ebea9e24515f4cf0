// The inverse QP layer: forming the tracking QP, the Ipopt solver and the projected Newton
// box-QP, each against independent truths (an LDLT solve, a hand-solved 2-variable case,
// KKT conditions checked here from Q and c, the other solver, the unit-invariance of the
// normalised tracking weight) and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "inverse/box_qp.h"
#include "inverse/ipopt_qp.h"
#include "inverse/qp.h"
#include "src/core/error.h"

using namespace orosim;
using namespace orosim::inverse;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

struct Problem {
  MatrixXd H;
  VectorXd b, w, aPrev;
};

// Random tracking problem: b = H a_true + noise with a_true partly outside [0, 1], so
// bounds are active at the solution.
Problem randomProblem(int m, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Problem p;
  p.H.resize(m, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i) p.H(i, j) = N(rng) * 1e-3;  // metres per unit activation
  VectorXd aTrue(n);
  for (int j = 0; j < n; ++j) aTrue[j] = -0.6 + 2.2 * U(rng);
  p.b = p.H * aTrue;
  for (int i = 0; i < m; ++i) p.b[i] += 2e-4 * N(rng);
  p.w.resize(m);
  for (int i = 0; i < m; ++i) p.w[i] = 0.5 + U(rng);
  p.aPrev.resize(n);
  for (int j = 0; j < n; ++j) p.aPrev[j] = U(rng);
  return p;
}

MatrixXd randomSpd(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  MatrixXd B(n + 5, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n + 5; ++i) B(i, j) = N(rng);
  MatrixXd Q = B.transpose() * B;
  Q.diagonal().array() += 0.1;
  return Q;
}

// Independent KKT check from Q and c: feasibility, and the gradient's sign per variable,
// classifying a variable as active when it is within `atBound` of its bound.
struct KktReport {
  double maxFreeGradient = 0, maxWrongSign = 0, maxInfeasibility = 0;
  int active = 0;
};

KktReport checkKkt(const BoxQp& qp, const VectorXd& a, double atBound) {
  MatrixXd Qfull = qp.Q;  // use the full matrix, not the solvers' lower triangle
  const VectorXd g = Qfull * a + qp.c;
  KktReport k;
  for (int i = 0; i < a.size(); ++i) {
    k.maxInfeasibility = std::max({k.maxInfeasibility, qp.lower[i] - a[i], a[i] - qp.upper[i]});
    if (a[i] - qp.lower[i] <= atBound) {
      ++k.active;
      k.maxWrongSign = std::max(k.maxWrongSign, -g[i]);
    } else if (qp.upper[i] - a[i] <= atBound) {
      ++k.active;
      k.maxWrongSign = std::max(k.maxWrongSign, g[i]);
    } else {
      k.maxFreeGradient = std::max(k.maxFreeGradient, std::abs(g[i]));
    }
  }
  return k;
}

template <class F>
void expectInputError(F f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "expected InputError mentioning '" << fragment << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace

// (a) interior solution: both solvers equal the LDLT solve of Q a = -c.
TEST(InverseQp, InteriorSolutionEqualsLinearSolve) {
  for (int n : {5, 26}) {
    BoxQp qp;
    qp.Q = randomSpd(n, 11 + n);
    VectorXd aStar = VectorXd::LinSpaced(n, 0.2, 0.8);
    qp.c = -qp.Q * aStar;
    qp.lower = VectorXd::Zero(n);
    qp.upper = VectorXd::Ones(n);
    const VectorXd truth = qp.Q.ldlt().solve(-qp.c);
    ProjectedNewtonQpSolver box;
    IpoptQpSolver ipopt;
    const QpResult rb = box.solve(qp), ri = ipopt.solve(qp);
    EXPECT_TRUE(rb.converged);
    EXPECT_TRUE(ri.converged) << ri.status;
    EXPECT_LT((rb.a - truth).cwiseAbs().maxCoeff(), 1e-9) << "n = " << n;
    EXPECT_LT((ri.a - truth).cwiseAbs().maxCoeff(), 1e-9) << "n = " << n;
    EXPECT_NEAR(rb.objective, -0.5 * truth.dot(qp.Q * truth), 1e-9 * std::abs(rb.objective));
    // Infinite bounds: the same answer.
    qp.lower.setConstant(-std::numeric_limits<double>::infinity());
    qp.upper.setConstant(std::numeric_limits<double>::infinity());
    EXPECT_LT((box.solve(qp).a - truth).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((ipopt.solve(qp).a - truth).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// (b) Q = [2 1; 1 2], c = (-4, 1), 0 <= a <= 5. Unconstrained minimiser (3, -2) is
// infeasible; with a2 = 0 active, 2 a1 - 4 = 0 gives a1 = 2, and g2 = a1 + 1 = 3 > 0
// confirms a2's bound. f = 1/2 * 2 * 4 - 8 = -4. With the upper bound at 1 instead, a1 = 1
// is active too (g1 = -2 < 0), g2 = 2, f = 1 - 4 = -3.
TEST(InverseQp, TwoVariablesWithActiveBoundByHand) {
  BoxQp qp;
  qp.Q.resize(2, 2);
  qp.Q << 2, 1, 1, 2;
  qp.c = VectorXd(2);
  qp.c << -4, 1;
  qp.lower = VectorXd::Zero(2);
  qp.upper = VectorXd::Constant(2, 5.0);
  ProjectedNewtonQpSolver box;
  IpoptQpSolver ipopt;
  for (const QpResult& r : {box.solve(qp), ipopt.solve(qp)}) {
    EXPECT_NEAR(r.a[0], 2.0, 1e-9) << r.status;
    EXPECT_NEAR(r.a[1], 0.0, 1e-9) << r.status;
    EXPECT_NEAR(r.objective, -4.0, 1e-9);
    EXPECT_LT(r.kktResidual, 1e-9);
  }
  qp.upper.setOnes();
  for (const QpResult& r : {box.solve(qp), ipopt.solve(qp)}) {
    EXPECT_NEAR(r.a[0], 1.0, 1e-9) << r.status;
    EXPECT_NEAR(r.a[1], 0.0, 1e-9) << r.status;
    EXPECT_NEAR(r.objective, -3.0, 1e-9);
  }
}

// (c) random tracking problems, bounds active: both solvers agree and satisfy KKT.
TEST(InverseQp, RandomProblemsSolversAgreeAndSatisfyKkt) {
  IpoptQpSolver ipopt;  // reused across problems
  ProjectedNewtonQpSolver box;
  for (int n : {26, 60}) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const Problem p = randomProblem(300, n, 1000 * n + seed);
      TrackingQpParams prm;
      prm.wm = 1.0;
      prm.wa = 0.01;
      prm.wd = 1e-6;
      prm.h = 0.005;
      prm.normalisation = TrackingNormalisation::ResponseNorm;
      const BoxQp qp = formTrackingQp(p.H, p.b, p.w, p.aPrev, prm);
      const QpResult ri = ipopt.solve(qp), rb = box.solve(qp);
      ASSERT_TRUE(ri.converged) << ri.status;
      ASSERT_TRUE(rb.converged);
      const double diff = (ri.a - rb.a).cwiseAbs().maxCoeff();
      EXPECT_LT(diff, 1e-7) << "n = " << n << " seed " << seed;
      const double gscale = std::max({1.0, qp.c.cwiseAbs().maxCoeff(), qp.Q.diagonal().maxCoeff()});
      for (const QpResult* r : {&ri, &rb}) {
        // The box-QP puts active variables exactly on their bounds; Ipopt's interior point
        // stops at mu / z_i from them (up to ~1e-8 for a small multiplier z_i).
        const KktReport k = checkKkt(qp, r->a, r == &rb ? 0.0 : 1e-7);
        EXPECT_LE(k.maxInfeasibility, 0.0);
        EXPECT_LT(k.maxFreeGradient, 1e-7 * gscale) << r->status;
        EXPECT_LT(k.maxWrongSign, 1e-7 * gscale) << r->status;
        EXPECT_GT(k.active, n / 5) << "bounds should be active";
        EXPECT_LT(k.active, n) << "some variables should be free";
        EXPECT_NEAR(r->kktResidual, qpKktResidual(qp, r->a), 0.0);
      }
      EXPECT_LT(rb.kktResidual, 1e-10 * gscale);
      EXPECT_LT(ri.kktResidual, 1e-7 * gscale);
      // The box-QP's objective is the lower of the two (it is exact on its face).
      EXPECT_LE(rb.objective, ri.objective + 1e-12 * std::abs(ri.objective));
      // Objective plus constant is f(a) computed from the tracking terms directly.
      const double wmEff = prm.wm * trackingNormalisationFactor(p.H, p.w);
      const VectorXd res = p.w.cwiseProduct(p.b - p.H * rb.a);
      const double f = 0.5 * wmEff * res.squaredNorm() + 0.5 * prm.wa * rb.a.squaredNorm() +
                       0.5 * prm.wd * ((rb.a - p.aPrev) / prm.h).squaredNorm();
      EXPECT_NEAR(rb.objective + qp.constant, f, 1e-10 * std::abs(f));
      // Warm start from the solution: the box-QP stops at once, Ipopt returns the same point.
      EXPECT_EQ(box.solve(qp, rb.a).iterations, 0);
      EXPECT_LT((ipopt.solve(qp, rb.a).a - rb.a).cwiseAbs().maxCoeff(), 1e-7);
    }
  }
}

// The primal active-set method (the projected Newton's fall-back) reaches the projected
// Newton's exact minimiser from any start, and a projected Newton run stopped at once
// hands over to it and still ends on the KKT point.
TEST(InverseQp, ActiveSetFallBackReachesTheSameExactMinimiser) {
  ProjectedNewtonQpSolver box;
  BoxQpOptions stall;
  stall.maxIterations = 0;  // hand over at once
  ProjectedNewtonQpSolver stalled(stall);
  for (int n : {26, 60}) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const Problem p = randomProblem(300, n, 7000 * n + seed);
      TrackingQpParams prm;
      prm.wa = 0.01;
      prm.wd = 1e-6;
      prm.h = 0.005;
      const BoxQp qp = formTrackingQp(p.H, p.b, p.w, p.aPrev, prm);
      const QpResult ref = box.solve(qp);
      const double gscale = std::max({1.0, qp.c.cwiseAbs().maxCoeff(), qp.Q.diagonal().maxCoeff()});
      for (const VectorXd& start : {VectorXd(VectorXd::Zero(n)), VectorXd(VectorXd::Ones(n)), VectorXd(p.aPrev)}) {
        const QpResult as = solveBoxQpActiveSet(qp, start);
        EXPECT_EQ(as.status, "Converged (active set)");
        EXPECT_LT((as.a - ref.a).cwiseAbs().maxCoeff(), 1e-9) << "n = " << n << " seed " << seed;
        EXPECT_LT(as.kktResidual, 1e-10 * gscale);
      }
      const QpResult fb = stalled.solve(qp);
      EXPECT_EQ(fb.status, "Converged (active set)");
      EXPECT_LT((fb.a - ref.a).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
}

// A reused Ipopt solver gives the same numbers as a fresh one (deterministic, no state
// leaks between solves) up to round-off: the callbacks map Ipopt's own arrays, whose
// alignment decides where vectorised sums start (a few ulps in the clean-room build).
TEST(InverseQp, ReusedIpoptSolverIsDeterministic) {
  const Problem p1 = randomProblem(200, 26, 7), p2 = randomProblem(200, 26, 8);
  TrackingQpParams prm;
  prm.wa = 1e-2;
  prm.normalisation = TrackingNormalisation::ResponseNorm;
  const BoxQp q1 = formTrackingQp(p1.H, p1.b, p1.w, p1.aPrev, prm);
  const BoxQp q2 = formTrackingQp(p2.H, p2.b, p2.w, p2.aPrev, prm);
  IpoptQpSolver reused;
  reused.solve(q1);
  const VectorXd a2 = reused.solve(q2).a;
  IpoptQpSolver fresh;
  EXPECT_LT((fresh.solve(q2).a - a2).cwiseAbs().maxCoeff(), 1e-14);
  ProjectedNewtonQpSolver box;
  EXPECT_EQ((box.solve(q2).a - ProjectedNewtonQpSolver().solve(q2).a).cwiseAbs().maxCoeff(), 0.0);
}

// (d) lengths in mm instead of m (H and b times 1000), and W times 7: with the normalised
// tracking weight the activations are unchanged; without it they move.
TEST(InverseQp, NormalisedTrackingWeightIsUnitInvariant) {
  const Problem p = randomProblem(300, 26, 42);
  TrackingQpParams prm;
  prm.wm = 1.0;
  prm.wa = 0.05;
  prm.wd = 1e-6;
  prm.h = 0.01;
  prm.normalisation = TrackingNormalisation::ResponseNorm;
  const MatrixXd Hmm = p.H * 1000.0;
  const VectorXd bmm = p.b * 1000.0;
  const BoxQp qm = formTrackingQp(p.H, p.b, p.w, p.aPrev, prm);
  const BoxQp qmm = formTrackingQp(Hmm, bmm, p.w, p.aPrev, prm);
  const BoxQp qw = formTrackingQp(Hmm, bmm, 7.0 * p.w, p.aPrev, prm);
  EXPECT_LT((qm.Q - qmm.Q).cwiseAbs().maxCoeff(), 1e-12 * qm.Q.cwiseAbs().maxCoeff());
  IpoptQpSolver ipopt;
  ProjectedNewtonQpSolver box;
  const VectorXd am = box.solve(qm).a;
  EXPECT_LT((box.solve(qmm).a - am).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((box.solve(qw).a - am).cwiseAbs().maxCoeff(), 1e-8);
  const VectorXd aim = ipopt.solve(qm).a;
  EXPECT_LT((ipopt.solve(qmm).a - aim).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((ipopt.solve(qw).a - aim).cwiseAbs().maxCoeff(), 1e-8);
  // The factor is n / ||W H||_F^2.
  EXPECT_NEAR(trackingNormalisationFactor(Hmm, p.w),
              26.0 / (p.w.asDiagonal() * Hmm).squaredNorm(), 1e-15);
  // Without normalisation the same weights mean something else in mm.
  prm.normalisation = TrackingNormalisation::None;
  const VectorXd rawM = box.solve(formTrackingQp(p.H, p.b, p.w, p.aPrev, prm)).a;
  const VectorXd rawMm = box.solve(formTrackingQp(Hmm, bmm, p.w, p.aPrev, prm)).a;
  EXPECT_GT((rawM - rawMm).cwiseAbs().maxCoeff(), 1e-2);
}

// Forming: Q and c equal the textbook expressions; W empty means identity.
TEST(InverseQp, FormTrackingQpMatchesDirectExpressions) {
  const Problem p = randomProblem(50, 6, 3);
  TrackingQpParams prm;
  prm.wm = 2.0;
  prm.wa = 0.3;
  prm.wd = 0.02;
  prm.h = 0.1;
  const BoxQp qp = formTrackingQp(p.H, p.b, p.w, p.aPrev, prm);
  const MatrixXd W2 = p.w.cwiseAbs2().asDiagonal();
  MatrixXd Q = prm.wm * p.H.transpose() * W2 * p.H;
  Q.diagonal().array() += prm.wa + prm.wd / (prm.h * prm.h);
  const VectorXd c = -prm.wm * p.H.transpose() * W2 * p.b - prm.wd / (prm.h * prm.h) * p.aPrev;
  EXPECT_LT((qp.Q - Q).cwiseAbs().maxCoeff(), 1e-12 * Q.cwiseAbs().maxCoeff());
  EXPECT_LT((qp.c - c).cwiseAbs().maxCoeff(), 1e-12 * c.cwiseAbs().maxCoeff());
  EXPECT_EQ((qp.Q - qp.Q.transpose()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(qp.lower, VectorXd::Zero(6));
  EXPECT_EQ(qp.upper, VectorXd::Ones(6));
  const BoxQp qi = formTrackingQp(p.H, p.b, VectorXd(), VectorXd(), TrackingQpParams{});
  EXPECT_LT((qi.Q - p.H.transpose() * p.H).cwiseAbs().maxCoeff(), 1e-15);
}

// (e) bad input.
TEST(InverseQp, BadInputIsAnInputErrorSayingWhatIsWrong) {
  const Problem p = randomProblem(20, 4, 5);
  TrackingQpParams prm;
  prm.wd = 1.0;
  prm.h = 0.01;
  expectInputError([&] { formTrackingQp(p.H, VectorXd::Zero(19), p.w, p.aPrev, prm); }, "b has 19");
  expectInputError([&] { formTrackingQp(p.H, p.b, VectorXd::Ones(3), p.aPrev, prm); }, "W has 3");
  expectInputError([&] { formTrackingQp(p.H, p.b, p.w, VectorXd::Zero(3), prm); }, "a_prev has 3");
  expectInputError([&] { formTrackingQp(p.H, p.b, p.w, VectorXd(), prm); }, "a_prev has 0");
  MatrixXd Hnan = p.H;
  Hnan(2, 1) = std::nan("");
  expectInputError([&] { formTrackingQp(Hnan, p.b, p.w, p.aPrev, prm); }, "H has a non-finite");
  VectorXd wneg = p.w;
  wneg[3] = -1;
  expectInputError([&] { formTrackingQp(p.H, p.b, wneg, p.aPrev, prm); }, "W weight 3");
  TrackingQpParams bad = prm;
  bad.h = 0;
  expectInputError([&] { formTrackingQp(p.H, p.b, p.w, p.aPrev, bad); }, "step h");
  bad = prm;
  bad.wa = -1;
  expectInputError([&] { formTrackingQp(p.H, p.b, p.w, p.aPrev, bad); }, "weight wa");
  bad = prm;
  bad.lower = 1;
  bad.upper = 0;
  expectInputError([&] { formTrackingQp(p.H, p.b, p.w, p.aPrev, bad); }, "lower <= upper");
  bad = prm;
  bad.normalisation = TrackingNormalisation::ResponseNorm;
  expectInputError([&] { formTrackingQp(MatrixXd::Zero(20, 4), p.b, p.w, p.aPrev, bad); },
                   "cannot normalise");
  expectInputError([&] { formTrackingQp(MatrixXd(20, 0), p.b, p.w, p.aPrev, prm); }, "no columns");

  BoxQp good;
  good.Q = randomSpd(3, 1);
  good.c = VectorXd::Ones(3);
  good.lower = VectorXd::Zero(3);
  good.upper = VectorXd::Ones(3);
  ProjectedNewtonQpSolver box;
  IpoptQpSolver ipopt;
  auto both = [&](const BoxQp& q, const std::string& frag) {
    expectInputError([&] { validateBoxQp(q); }, frag);
    expectInputError([&] { box.solve(q); }, frag);
    expectInputError([&] { ipopt.solve(q); }, frag);
  };
  BoxQp q = good;
  q.c = VectorXd::Ones(2);
  both(q, "c has 2");
  q = good;
  q.Q = MatrixXd::Identity(3, 2);
  both(q, "expected square");
  q = good;
  q.Q(0, 2) += 1.0;
  both(q, "not symmetric");
  q = good;
  q.Q = -MatrixXd::Identity(3, 3);
  both(q, "not positive semi-definite");
  q = good;
  q.Q << 1, 2, 0, 2, 1, 0, 0, 0, 1;  // eigenvalues 3, 1, -1: indefinite with a positive diagonal
  both(q, "not positive semi-definite");
  q = good;
  q.lower[1] = 2;
  both(q, "bounds of variable 1");
  q = good;
  q.upper[2] = std::nan("");
  both(q, "bounds of variable 2");
  q = good;
  q.c[0] = std::numeric_limits<double>::infinity();
  both(q, "c has a non-finite");
  expectInputError([&] { box.solve(good, VectorXd::Zero(2)); }, "starting point has 2");
  expectInputError([&] { ipopt.solve(good, VectorXd::Zero(2)); }, "starting point has 2");
}

// A QP without a minimiser (no curvature, unbounded direction) is a NumericalError.
TEST(InverseQp, UnboundedProblemIsANumericalError) {
  BoxQp qp;
  qp.Q = MatrixXd::Zero(2, 2);
  qp.c = VectorXd::Ones(2);
  qp.lower = VectorXd::Constant(2, -std::numeric_limits<double>::infinity());
  qp.upper = VectorXd::Ones(2);
  EXPECT_THROW(ProjectedNewtonQpSolver().solve(qp), NumericalError);
  EXPECT_THROW(IpoptQpSolver().solve(qp), NumericalError);
  // Bounded: fine, a = lower.
  qp.lower.setZero();
  EXPECT_LT(ProjectedNewtonQpSolver().solve(qp).a.norm(), 1e-12);
}
