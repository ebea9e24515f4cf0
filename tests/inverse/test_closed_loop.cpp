// Closed loop on synthetic truth (issue 5's checks): the template forward-simulated with
// known smooth activations of every exciter gives the trajectories of 40 tongue material
// points and the 5 mandible markers; the inverse controller, from rest, must track them and
// recover the activations. Also: noisy targets, the rate weight's smoothing, contact inside
// the inverse, unreachable targets, and the excitation response against finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <cstdlib>
#include <Eigen/SVD>

#include "inverse/box_qp.h"
#include "inverse/qp.h"
#include "tests/inverse/closed_loop.h"

using namespace orosim;
using namespace closedloop;

namespace {

constexpr double kStep = 0.01;
constexpr int kSteps = 16;

// Every exciter active: a raised-cosine bump each, staggered starts and different widths;
// tongue exciters up to 0.06-0.16, jaw and hyoid exciters up to 0.02-0.05.
std::vector<double> allExciters(const model::CoupledModel& m, double t) {
  const auto& ex = m.exciters().exciters();
  std::vector<double> a(ex.size(), 0.0);
  for (std::size_t k = 0; k < ex.size(); ++k) {
    const bool tongue = k < 15;
    const double peak = tongue ? 0.06 + 0.1 * ((k * 7) % 11) / 10.0 : 0.02 + 0.03 * ((k * 5) % 7) / 6.0;
    const double start = -0.02 + 0.04 * ((k * 3) % 8) / 7.0;
    const double width = 0.12 + 0.06 * ((k * 5) % 9) / 8.0;
    a[k] = bump(t, start, width, peak);
  }
  return a;
}

const std::vector<inverse::Vec3>& points() {
  static const std::vector<inverse::Vec3> p = tonguePoints(templateModel().components.at("tongue"));
  return p;
}

const Truth& truthAll() {
  static const Truth t = simulateTruth(allExciters, kSteps, kStep, points(), jawMarkers());
  return t;
}

inverse::ControllerSettings settings(inverse::QpSolver s = inverse::QpSolver::BoxQp) {
  inverse::ControllerSettings cs;
  cs.solver = s;
  return cs;
}

}  // namespace

const InverseRun& noiseFreeRun() {
  static const InverseRun r = runInverse(truthAll().traj, kSteps, kStep, points(), jawMarkers(), settings());
  return r;
}

TEST(ClosedLoop, NoiseFreeTruthIsTrackedWithinATenthOfAMillimetre) {
  const Truth& truth = truthAll();
  const InverseRun& r = noiseFreeRun();
  double motion = 0;
  for (std::size_t k = 0; k < truth.traj.positions.front().size(); ++k)
    for (const auto& row : truth.traj.positions) motion = std::max(motion, (row[k] - truth.traj.positions.front()[k]).norm());
  const double err = meanError(r, truth.traj);
  std::printf("noise-free: %zu targets (40 tongue points, %zu markers), truth motion up to %.2f mm; mean tracking error %.4f mm\n",
              truth.traj.positions.front().size(), jawMarkers().size(), motion * 1e3, err * 1e3);
  EXPECT_GT(motion, 2e-3);
  EXPECT_LT(err, 0.1e-3);
  // Bounds and QP optimality at every step.
  for (const auto& s : r.steps) {
    for (double a : s.activations) {
      EXPECT_GE(a, 0.0);
      EXPECT_LE(a, 1.0);
    }
    EXPECT_LT(s.qpRelativeKkt, 1e-8) << "t = " << s.time;
  }
}

// The criterion, literally: r > 0.9 for every exciter whose response column has
// cosine < 0.8 with every other column, and for every near-parallel group (connected
// components of |cos| >= 0.8) the group's summed force, i.e. its combined response. With
// the default weights (wa = 1e-4, wd = 1e-9 s^2). The table it prints is in docs/inverse.md.
TEST(ClosedLoop, RecoveredActivationsCorrelateWithTheTruth) {
  const Truth& truth = truthAll();
  const InverseRun& r = noiseFreeRun();
  const int ne = static_cast<int>(r.exciters.size());
  // Which H columns are near-parallel: cosine of the target responses of two exciters.
  const Eigen::MatrixXd& A = r.firstResponse;
  {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(A * std::sqrt(double(ne)) / A.norm());
    std::printf("singular values of the normalised response:");
    for (int i = 0; i < ne; ++i) std::printf(" %.2e", svd.singularValues()[i]);
    std::printf("\n");
  }
  Eigen::MatrixXd cosine(ne, ne);
  for (int i = 0; i < ne; ++i)
    for (int j = 0; j < ne; ++j) cosine(i, j) = A.col(i).dot(A.col(j)) / (A.col(i).norm() * A.col(j).norm() + 1e-300);
  // Groups: connected components of |cos| >= 0.8.
  std::vector<int> group(ne, -1);
  int ng = 0;
  for (int i = 0; i < ne; ++i) {
    if (group[i] >= 0) continue;
    std::vector<int> stack{i};
    group[i] = ng;
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      for (int v = 0; v < ne; ++v)
        if (group[v] < 0 && std::abs(cosine(u, v)) >= 0.8) group[v] = ng, stack.push_back(v);
    }
    ++ng;
  }
  // Independence of a column from the span of all the others: |(I - P_others) A_k| / |A_k|
  // (pairwise cosines below 0.8 do not exclude a column lying near a combination of others).
  auto outsideSpan = [&](const Eigen::MatrixXd& F, const std::vector<int>& others) {
    Eigen::MatrixXd B(A.rows(), others.size());
    for (std::size_t j = 0; j < others.size(); ++j) B.col(j) = A.col(others[j]) / A.col(others[j]).norm();
    Eigen::JacobiSVD<Eigen::MatrixXd> sv(B, Eigen::ComputeThinU);
    int rank = 0;
    for (int i = 0; i < sv.singularValues().size(); ++i)
      if (sv.singularValues()[i] > 1e-9 * sv.singularValues()[0]) ++rank;
    const Eigen::MatrixXd U = sv.matrixU().leftCols(rank);
    return (F - U * (U.transpose() * F)).norm() / F.norm();
  };
  std::vector<double> independence(ne);
  for (int k = 0; k < ne; ++k) {
    std::vector<int> others;
    for (int j = 0; j < ne; ++j)
      if (j != k) others.push_back(j);
    independence[k] = outsideSpan(A.col(k), others);
  }
  std::vector<std::vector<double>> est(ne), tru(ne);
  for (int k = 0; k < ne; ++k)
    for (int i = 0; i < kSteps; ++i) {
      est[k].push_back(r.steps[i].activations[k]);
      tru[k].push_back(truth.acts[i][k]);
    }
  std::printf("%-8s %6s %9s %9s %9s %8s %6s\n", "exciter", "group", "max cos", "off-span", "peak", "peak est", "r");
  int literal = 0, literalFail = 0;
  for (int k = 0; k < ne; ++k) {
    double mc = 0;
    for (int j = 0; j < ne; ++j)
      if (j != k) mc = std::max(mc, std::abs(cosine(k, j)));
    const double rr = correlation(est[k], tru[k]);
    std::printf("%-8s %6d %9.3f %9.3f %9.3f %8.3f %6.3f\n", r.exciters[k].c_str(), group[k], mc, independence[k],
                *std::max_element(tru[k].begin(), tru[k].end()), *std::max_element(est[k].begin(), est[k].end()), rr);
    if (mc < 0.8) {
      ++literal;
      if (rr <= 0.9) ++literalFail;
    }
    if (mc < 0.8) {
      EXPECT_GT(rr, 0.9) << r.exciters[k] << " (max cosine with another column " << mc << ", off-span " << independence[k] << ")";
    }
  }
  // Near-parallel groups: the group's summed force, i.e. its combined response A_G a_G(t)
  // (the motion the group's activations make, all target components stacked over time),
  // estimated against true. Within a group only this is identifiable (the jaw muscles'
  // responses span the few mobilities of the mandible: A has 4 zero singular values).
  for (int g = 0; g < ng; ++g) {
    std::vector<int> members;
    for (int k = 0; k < ne; ++k)
      if (group[k] == g) members.push_back(k);
    if (members.size() < 2) continue;
    std::vector<double> se, st;
    std::string names;
    for (int k : members) names += r.exciters[k] + " ";
    for (int i = 0; i < kSteps; ++i) {
      Eigen::VectorXd fe = Eigen::VectorXd::Zero(A.rows()), ft = fe;
      for (int k : members) {
        fe += A.col(k) * est[k][i];
        ft += A.col(k) * tru[k][i];
      }
      se.insert(se.end(), fe.data(), fe.data() + fe.size());
      st.insert(st.end(), ft.data(), ft.data() + ft.size());
    }
    const double rr = correlation(se, st);
    std::vector<int> rest;
    for (int k = 0; k < ne; ++k)
      if (group[k] != g) rest.push_back(k);
    Eigen::MatrixXd F(A.rows(), kSteps);
    for (int i = 0; i < kSteps; ++i) F.col(i) = Eigen::Map<const Eigen::VectorXd>(st.data() + i * A.rows(), A.rows());
    const double off = outsideSpan(F, rest);
    std::printf("group %d (%s): combined response of the group, r = %.3f (off the others' span %.3f)\n", g, names.c_str(), rr, off);
    EXPECT_GT(off, 0.1) << "group " << names << ": its combined response is not identifiable from the others'";
    EXPECT_GT(rr, 0.9) << "group " << names;
  }
  std::printf("the issue's criterion: %d of %d exciters with max pairwise cosine < 0.8 reach r > 0.9\n", literal - literalFail,
              literal);
}

namespace {

// The truth with 0.5 mm RMS noise (Gaussian, sigma 0.5/sqrt(3) mm per coordinate, fixed
// seed; sigma 0: none) on the target samples, sampled every `stride` steps; the controller
// interpolates between samples (cubic Hermite, its default).
inverse::Trajectories noisy(const Truth& t, unsigned seed, std::size_t stride = 4, double rms = 0.5e-3) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, rms / std::sqrt(3.0));
  inverse::Trajectories out;
  for (std::size_t i = 0; i < t.traj.times.size(); i += stride) {
    out.times.push_back(t.traj.times[i]);
    std::vector<inverse::Vec3> row = t.traj.positions[i];
    if (i > 0 && rms > 0)  // TF1 is the reference configuration: no noise there
      for (auto& p : row) p += inverse::Vec3(n(rng), n(rng), n(rng));
    out.positions.push_back(row);
  }
  return out;
}

double rmsNoiseOf(const inverse::Trajectories& targets, const Truth& truth, std::size_t stride) {
  double s = 0;
  int n = 0;
  for (std::size_t i = 1; i < targets.times.size(); ++i)
    for (std::size_t k = 0; k < targets.positions[i].size(); ++k, ++n)
      s += (targets.positions[i][k] - truth.traj.positions[stride * i][k]).squaredNorm();
  return std::sqrt(s / n);
}

}  // namespace

// The check: 0.5 mm RMS noise on targets sampled at every controller step; the error
// against the noise-free truth must stay under 0.5 mm (measured 0.150 mm: the model cannot
// follow most of the noise, and the line search keeps a step from chasing it into a worse
// state; 0.56 mm before the line search, with one step at 2.1 mm). Then the same noise on
// samples every 40 ms (the rate of tagged-MRI frames): between samples this fast truth
// (15 mm in 0.16 s, every exciter moving) is off any interpolant by up to a millimetre, so
// the noise-free samples alone give 0.47 mm. There the checks are that the noise adds less
// than 0.1 mm to that, and that at the sample times the error stays under 0.3 mm.
TEST(ClosedLoop, NoisyTargetsStayWithinHalfAMillimetreOfTheNoiseFreeTruth) {
  const Truth& truth = truthAll();
  const inverse::Trajectories every = noisy(truth, 7, 1);
  const double noise1 = rmsNoiseOf(every, truth, 1);
  const InverseRun r1 = runInverse(every, kSteps, kStep, points(), jawMarkers(), settings());
  const double err1 = meanError(r1, truth.traj);
  std::printf("noisy targets at every step (RMS noise %.3f mm): mean error against the noise-free truth %.3f mm\n", noise1 * 1e3,
              err1 * 1e3);
  EXPECT_GT(noise1, 0.4e-3);
  EXPECT_LT(err1, 0.5e-3);
  for (const auto& s : r1.steps)
    for (double a : s.activations) EXPECT_TRUE(a >= 0 && a <= 1);

  const inverse::Trajectories sparse = noisy(truth, 7, 4), clean = noisy(truth, 7, 4, 0.0);
  const InverseRun r4 = runInverse(sparse, kSteps, kStep, points(), jawMarkers(), settings());
  const InverseRun r4c = runInverse(clean, kSteps, kStep, points(), jawMarkers(), settings());
  const double err4 = meanError(r4, truth.traj), err4c = meanError(r4c, truth.traj), at4 = meanError(r4, truth.traj, 4);
  std::printf("samples every 40 ms: RMS noise %.3f mm; mean error %.3f mm (noise-free samples %.3f mm, so the noise adds "
              "%+.3f mm); at the sample times %.3f mm\n",
              rmsNoiseOf(sparse, truth, 4) * 1e3, err4 * 1e3, err4c * 1e3, (err4 - err4c) * 1e3, at4 * 1e3);
  EXPECT_LT(err4 - err4c, 0.1e-3);
  EXPECT_LT(at4, 0.3e-3);
}

TEST(ClosedLoop, TheRateWeightSmoothsTheActivationsAtABoundedTrackingCost) {
  const Truth& truth = truthAll();
  const inverse::Trajectories targets = noisy(truth, 11);
  inverse::ControllerSettings rough = settings(), smooth = settings();
  rough.dampingWeight = 0;
  smooth.dampingWeight = 2e-6;  // s^2: the rate term wd/h^2 = 0.02 against Q's mean diagonal 1
  const InverseRun a = runInverse(targets, kSteps, kStep, points(), jawMarkers(), rough);
  const InverseRun b = runInverse(targets, kSteps, kStep, points(), jawMarkers(), smooth);
  const double tvA = totalVariation(a), tvB = totalVariation(b);
  const double eA = meanError(a, truth.traj), eB = meanError(b, truth.traj);
  std::printf("wd = 0: activation total variation %.3f, mean error %.3f mm; wd = %.0e s^2: total variation %.3f (%.0f %%), "
              "mean error %.3f mm (%+.3f mm)\n",
              tvA, eA * 1e3, smooth.dampingWeight, tvB, 100 * tvB / tvA, eB * 1e3, (eB - eA) * 1e3);
  EXPECT_LT(tvB, 0.8 * tvA);
  EXPECT_LT(eB, eA + 0.1e-3);
}

TEST(ClosedLoop, UnreachableTargetsGiveBoundedActivationsAndAReportedResidual) {
  // Every target 5 cm above its rest position (well outside the tongue), for 5 steps.
  const core::VolumeMesh& mesh = templateModel().components.at("tongue");
  const std::vector<inverse::Vec3> pts = tonguePoints(mesh);
  const Truth rest = simulateTruth([](const model::CoupledModel& m, double) { return std::vector<double>(m.exciters().size(), 0.0); },
                                   1, kStep, pts, jawMarkers());
  inverse::Trajectories far;
  far.times = {0.0, 1.0};
  std::vector<inverse::Vec3> row = rest.traj.positions.front();
  for (auto& p : row) p += inverse::Vec3(0, 0, 0.05);
  far.positions = {row, row};
  const InverseRun r = runInverse(far, 5, kStep, pts, jawMarkers(), settings());
  ASSERT_EQ(r.steps.size(), 5u);
  for (const auto& s : r.steps) {
    std::printf("t %.2f: residual RMS %.1f mm (max %.1f), forward steps %d, backtracks %d, max activation %.2f\n", s.time,
                s.trackingError * 1e3, s.maxError * 1e3, s.iterations, s.backtracks,
                *std::max_element(s.activations.begin(), s.activations.end()));
    EXPECT_TRUE(std::isfinite(s.trackingError));
    EXPECT_GT(s.trackingError, 0.03);  // reported, and honest: the targets are out of reach
    for (double a : s.activations) EXPECT_TRUE(a >= 0 && a <= 1) << a;
  }
  for (const auto& p : r.positions.back()) EXPECT_TRUE(p.allFinite());
}

TEST(ClosedLoop, TheExcitationResponseMatchesFiniteDifferencesOfForwardSteps) {
  // A mid-motion state: 4 steps of the all-exciter truth.
  const core::LoadedModel& L = templateModel();
  model::CoupledModel m(L);
  m.initialize();
  std::vector<double> a;
  for (int i = 1; i <= 4; ++i) m.step(kStep, a = allExciters(m, i * kStep));
  const std::vector<inverse::Vec3>& pts = points();
  inverse::InverseController c(m, makeTargets(L.components.at("tongue"), pts, jawMarkers()), truthAll().traj, settings());
  // Step 5 with the truth's activations and its H; then finite differences of step 5 with
  // a + d e_k from the same start.
  const model::CoupledModel::Snapshot start = m.snapshot();
  const std::vector<double> a5 = allExciters(m, 5 * kStep);
  m.step(kStep, a5);
  const Eigen::MatrixXd J = c.targetJacobian();
  const Eigen::MatrixXd A = J * m.excitationResponse();
  auto velocities = [&]() {
    Eigen::VectorXd v(m.numVelocities());
    const int nx = m.tongue().numDofs();
    v.head(nx) = m.solver().velocities();
    for (int i = 0; i < m.state().getNU(); ++i) v[nx + i] = m.state().getU()[i];
    return Eigen::VectorXd(J * v);
  };
  const Eigen::VectorXd v0 = velocities();
  const double d = 2e-3;
  double worst = 0, total = 0, norm = 0;
  for (int k = 0; k < A.cols(); ++k) {
    m.restore(start);
    std::vector<double> ak = a5;
    const double dk = ak[k] + d <= 1 ? d : -d;
    ak[k] += dk;
    m.step(kStep, ak);
    const Eigen::VectorXd fd = (velocities() - v0) / dk;
    const double rel = (A.col(k) - fd).norm() / fd.norm();
    total += (A.col(k) - fd).squaredNorm();
    norm += fd.squaredNorm();
    std::printf("%-8s |dv/da| %.3e m/s  relative difference %.4f\n", m.exciters().exciters()[k].name.c_str(), fd.norm(), rel);
    worst = std::max(worst, rel);
  }
  std::printf("H against finite differences of forward steps (d = %.0e): worst column %.4f, all columns %.4f\n", d, worst,
              std::sqrt(total / norm));
  // All columns together within 1 % (measured 0.9 %); single columns within 5 % (the
  // worst, AD, measured 4 %: the linearisation holds the pressure multipliers and the step's
  // penalty is a stand-in for them, see CoupledModel::excitationResponse).
  EXPECT_LT(std::sqrt(total / norm), 0.01);
  EXPECT_LT(worst, 0.05);
}

// Contact inside the inverse: it failed in its second step (the FE Newton solve cycled
// between 2 and 4 contact nodes at t = 0.013 s) until the penalty's force was made continuous
// where nodes pass under the palate sheet's rim (src/model/contact.h).
TEST(ClosedLoop, WithContactTheControllerPlansAgainstThePalate) {
  // The palate lowered 12 mm onto the dorsum (no gravity): a truth whose transversus presses
  // the tongue against it (contact nodes through the run), tracked by the inverse with the
  // contact inside its linearised step, and by one without contact for comparison.
  core::LoadedModel L = templateModel();
  for (core::Vec3& v : L.surfaces.at("palate").vertices) v[2] -= 0.012;
  model::CoupledOptions on, off;
  on.contact = true;
  on.gravity = off.gravity = core::Vec3::Zero();
  const int steps = 12;
  auto profile = [](const model::CoupledModel& m, double t) {
    std::vector<double> a(m.exciters().size(), 0.0);
    a[m.exciters().index("TRANSM")] = 0.3 * std::min(1.0, t / 0.06);
    a[m.exciters().index("GGP")] = bump(t, 0.0, 0.1, 0.1);
    a[m.exciters().index("SL")] = bump(t, 0.02, 0.1, 0.08);
    return a;
  };
  const std::vector<inverse::Vec3> pts = tonguePoints(L.components.at("tongue"));
  Truth truth;
  InverseRun withContact, without;
  try {
    truth = simulateTruth(profile, steps, kStep, pts, jawMarkers(), on, &L);
  } catch (const std::exception& e) {
    FAIL() << "truth (contact on): " << e.what();
  }
  try {
    withContact = runInverse(truth.traj, steps, kStep, pts, jawMarkers(), settings(), on, &L);
  } catch (const std::exception& e) {
    FAIL() << "inverse with contact: " << e.what();
  }
  try {
    without = runInverse(truth.traj, steps, kStep, pts, jawMarkers(), settings(), off, &L);
  } catch (const std::exception& e) {
    FAIL() << "inverse without contact: " << e.what();
  }
  const double eOn = meanError(withContact, truth.traj), eOff = meanError(without, truth.traj);
  const double tvOn = totalVariation(withContact), tvOff = totalVariation(without);
  std::printf("contact truth: up to %d palate-contact nodes; inverse with contact: mean error %.4f mm, total variation %.3f; "
              "without contact: %.4f mm, %.3f (ratio %.2f)\n",
              truth.contactNodes, eOn * 1e3, tvOn, eOff * 1e3, tvOff, tvOn / tvOff);
  EXPECT_GT(truth.contactNodes, 0);
  EXPECT_LT(eOn, 0.2e-3);
  EXPECT_LT(tvOn, 1.5 * tvOff);
}


TEST(ClosedLoop, RealQpIsUnitInvariantAndIpoptMeetsTheOptimalityConditions) {
  // Three controlled steps with Ipopt on the all-exciter truth: bounds and first-order
  // optimality of every QP (projected gradient < 1e-8 of the gradient at a = 0).
  const Truth& truth = truthAll();
  const InverseRun r = runInverse(truth.traj, 3, kStep, points(), jawMarkers(), settings(inverse::QpSolver::Ipopt));
  for (const auto& s : r.steps) {
    std::printf("t %.2f: %d QP solves, worst relative KKT residual %.2e\n", s.time, s.qpSolves, s.qpRelativeKkt);
    EXPECT_LT(s.qpRelativeKkt, 1e-8);
    for (double a : s.activations) EXPECT_TRUE(a >= 0 && a <= 1);
  }
  // The first step's real response A (targets x exciters) and a right-hand side from the
  // truth's velocities: the QP in m and in mm (A, b times 1000) gives the same activations.
  const Eigen::MatrixXd& A = r.firstResponse;
  Eigen::VectorXd b(A.rows());
  for (std::size_t k = 0; k < truth.traj.positions[1].size(); ++k)
    b.segment<3>(3 * k) = (truth.traj.positions[2][k] - truth.traj.positions[1][k]) / kStep;
  inverse::TrackingQpParams p;
  p.wm = 1;
  p.wa = 1e-4;
  p.wd = 1e-7;
  p.h = kStep;
  p.normalisation = inverse::TrackingNormalisation::ResponseNorm;
  const Eigen::VectorXd aPrev = Eigen::VectorXd::Constant(A.cols(), 0.05);
  const inverse::BoxQp qm = inverse::formTrackingQp(A, b, Eigen::VectorXd(), aPrev, p);
  const inverse::BoxQp qmm = inverse::formTrackingQp(1e3 * A, 1e3 * b, Eigen::VectorXd(), aPrev, p);
  inverse::ProjectedNewtonQpSolver solver;
  const Eigen::VectorXd am = solver.solve(qm).a, amm = solver.solve(qmm).a;
  const double d = (am - amm).lpNorm<Eigen::Infinity>();
  std::printf("real QP in m and in mm: max activation difference %.2e (activations up to %.3f)\n", d, am.maxCoeff());
  EXPECT_LT(d, 1e-8);
  EXPECT_GT(am.maxCoeff(), 0.01);
}
