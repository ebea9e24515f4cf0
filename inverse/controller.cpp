#include "inverse/controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "inverse/qp_backend.h"
#include "src/core/error.h"
#include "src/core/log.h"

namespace orosim::inverse {

const char* targetInterpolationName(TargetInterpolation kind) {
  return kind == TargetInterpolation::Linear ? "linear" : "cubic";
}

TargetInterpolation parseTargetInterpolation(const std::string& name, const std::string& where) {
  if (name == "linear") return TargetInterpolation::Linear;
  if (name == "cubic") return TargetInterpolation::Cubic;
  throw InputError(where + ": target interpolation '" + name + "' (expected linear or cubic)");
}

namespace {

// Bessel tangent of target k at sample i: the slope there of the parabola through samples
// i-1, i, i+1 (at the ends, through the first or last three).
Vec3 besselTangent(const Trajectories& tr, std::size_t k, std::size_t i) {
  const std::size_t n = tr.times.size();
  if (n == 2) return (tr.positions[1].at(k) - tr.positions[0].at(k)) / (tr.times[1] - tr.times[0]);
  const std::size_t c = std::clamp<std::size_t>(i, 1, n - 2);  // the parabola's middle sample
  const double h0 = tr.times[c] - tr.times[c - 1], h1 = tr.times[c + 1] - tr.times[c];
  const Vec3 d0 = (tr.positions[c].at(k) - tr.positions[c - 1].at(k)) / h0;
  const Vec3 d1 = (tr.positions[c + 1].at(k) - tr.positions[c].at(k)) / h1;
  const Vec3 mid = (h1 * d0 + h0 * d1) / (h0 + h1);  // slope at the middle sample
  const Vec3 curv = 2 * (d1 - d0) / (h0 + h1);        // the parabola's second derivative
  return mid + curv * (tr.times[i] - tr.times[c]);
}

// The segment [times[i], times[i+1]] containing t (t inside the span) and its parameter.
std::size_t segmentOf(const Trajectories& tr, double t) {
  const std::size_t i = std::upper_bound(tr.times.begin(), tr.times.end(), t) - tr.times.begin();
  return std::clamp<std::size_t>(i, 1, tr.times.size() - 1) - 1;
}

}  // namespace

Vec3 Trajectories::position(std::size_t k, double t) const {
  if (times.empty()) throw InputError("trajectories: no samples");
  if (t <= times.front()) return positions.front().at(k);
  if (t >= times.back()) return positions.back().at(k);
  const std::size_t i = segmentOf(*this, t);
  const double h = times[i + 1] - times[i], s = (t - times[i]) / h;
  const Vec3 &p0 = positions[i].at(k), &p1 = positions[i + 1].at(k);
  if (interpolation == TargetInterpolation::Linear) return (1 - s) * p0 + s * p1;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * besselTangent(*this, k, i) + (-2 * s3 + 3 * s2) * p1 +
         (s3 - s2) * h * besselTangent(*this, k, i + 1);
}

Vec3 Trajectories::velocity(std::size_t k, double t) const {
  if (times.size() < 2) return Vec3::Zero();
  if (interpolation == TargetInterpolation::Linear) {
    const std::size_t i = segmentOf(*this, t);
    return (positions[i + 1].at(k) - positions[i].at(k)) / (times[i + 1] - times[i]);
  }
  if (t < times.front() || t > times.back()) return Vec3::Zero();
  const std::size_t i = segmentOf(*this, t);
  const double h = times[i + 1] - times[i], s = (t - times[i]) / h, s2 = s * s;
  const Vec3 &p0 = positions[i].at(k), &p1 = positions[i + 1].at(k);
  return (6 * s2 - 6 * s) / h * (p0 - p1) + (3 * s2 - 4 * s + 1) * besselTangent(*this, k, i) +
         (3 * s2 - 2 * s) * besselTangent(*this, k, i + 1);
}

struct InverseController::Solvers {
  QpBackend backend;
};

InverseController::InverseController(model::CoupledModel& m, std::vector<Target> targets, Trajectories traj,
                                     ControllerSettings settings)
    : m_(m), targets_(std::move(targets)), traj_(std::move(traj)), s_(settings), solvers_(std::make_unique<Solvers>()) {
  m_.initialize();
  if (targets_.empty()) throw InputError("inverse: no targets");
  for (std::size_t t = 0; t < traj_.positions.size(); ++t)
    if (traj_.positions[t].size() != targets_.size())
      throw InputError("inverse: trajectory sample " + std::to_string(t) + " has " +
                       std::to_string(traj_.positions[t].size()) + " positions for " + std::to_string(targets_.size()) +
                       " targets");
  for (std::size_t t = 1; t < traj_.times.size(); ++t)
    if (!(traj_.times[t] > traj_.times[t - 1])) throw InputError("inverse: trajectory times must increase");
  for (const Target& g : targets_) {
    if (g.kind == Target::Kind::Tissue && !g.point) throw InputError("inverse: tissue target '" + g.name + "' has no point");
    if (g.kind == Target::Kind::Marker) m_.markerPosition(g.marker);  // throws for unknown markers
    if (!(g.weight >= 0)) throw InputError("inverse: target '" + g.name + "': weight must be non-negative");
  }
  if (!s_.exciterWeights.empty() && s_.exciterWeights.size() != m_.exciters().size())
    throw InputError("inverse: " + std::to_string(s_.exciterWeights.size()) + " per-exciter weights for " +
                     std::to_string(m_.exciters().size()) + " exciters");
  for (std::size_t k = 0; k < s_.exciterWeights.size(); ++k)
    if (!(s_.exciterWeights[k] >= 0) || !std::isfinite(s_.exciterWeights[k]))
      throw InputError("inverse: weight of exciter '" + m_.exciters().exciters()[k].name + "' must be finite and >= 0");
  aPrev_ = m_.activations();
  solvers_->backend.solver = s_.solver;
  solvers_->backend.trustRadius = s_.trustRadius;
}

InverseController::~InverseController() = default;

void InverseController::restoreState(const ControllerState& st) {
  if (st.aPrev.size() != m_.exciters().size())
    throw InputError("inverse: restored controller state has " + std::to_string(st.aPrev.size()) + " activations for " +
                     std::to_string(m_.exciters().size()) + " exciters");
  aPrev_ = st.aPrev;
  steps_ = st.steps;
}

std::vector<Vec3> InverseController::targetPositions() const {
  std::vector<Vec3> out;
  for (const Target& g : targets_) {
    if (g.kind == Target::Kind::Tissue) {
      out.push_back(g.point->position(m_.solver().positions()));
    } else {
      const SimTK::Vec3 p = m_.markerPosition(g.marker);
      out.emplace_back(p[0], p[1], p[2]);
    }
  }
  return out;
}

Eigen::MatrixXd InverseController::targetJacobian() const {
  const int nx = m_.tongue().numDofs(), nv = m_.numVelocities();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3 * targets_.size(), nv);
  m_.rigid().system.realize(m_.state(), SimTK::Stage::Position);
  for (std::size_t k = 0; k < targets_.size(); ++k) {
    const Target& g = targets_[k];
    if (g.kind == Target::Kind::Tissue) {
      for (const auto& [node, w] : g.point->weights())
        for (int i = 0; i < 3; ++i) J(3 * k + i, 3 * node + i) += w;
    } else {
      const bodies::Marker& mk = m_.rigid().markers().at(g.marker);
      SimTK::Matrix JS;
      m_.rigid().matter.calcStationJacobian(m_.state(), mk.body.getMobilizedBodyIndex(), mk.station, JS);
      for (int i = 0; i < 3; ++i)
        for (int c = 0; c < JS.ncol(); ++c) J(3 * k + i, nx + c) = JS(i, c);
    }
  }
  return J;
}

Eigen::VectorXd InverseController::targetVelocities(const Eigen::MatrixXd& J) const {
  Eigen::VectorXd v(m_.numVelocities());
  const int nx = m_.tongue().numDofs();
  v.head(nx) = m_.solver().velocities();
  for (int i = 0; i < m_.state().getNU(); ++i) v[nx + i] = m_.state().getU()[i];
  return J * v;
}

ControllerStep InverseController::step(double h) {
  const double t0 = m_.time(), t1 = t0 + h;
  const int nt = static_cast<int>(targets_.size()), ne = static_cast<int>(m_.exciters().size());
  // Desired target velocities over the step (chase control from the current positions).
  const std::vector<Vec3> x0 = targetPositions();
  Eigen::VectorXd vstar(3 * nt), w(3 * nt);
  for (int k = 0; k < nt; ++k) {
    // The target's own motion over the step (the secant of its interpolant: exact for any
    // interpolation, where a mid-step derivative is off by O(h^3)), plus the chase term.
    const Vec3 v = (traj_.position(k, t1) - traj_.position(k, t0)) / h + (traj_.position(k, t0) - x0[k]) / s_.chaseTime;
    vstar.segment<3>(3 * k) = v;
    w.segment<3>(3 * k).setConstant(targets_[k].weight);
  }
  const model::CoupledModel::Snapshot start = m_.snapshot();
  std::vector<double> a = aPrev_;
  ControllerStep out;
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  // A forward step with `act`; when it fails, the step is retried from the start with the
  // change from `safe` (activations known to step) halved. Returns the activations used.
  auto forward = [&](std::vector<double> act, const std::vector<double>& safe) {
    const auto t = Clock::now();
    for (int k = 0;; ++k) {
      try {
        out.factorizations += m_.step(h, act).factorizations;
        break;
      } catch (const NumericalError&) {
        if (k > s_.maxBacktracks || act == safe) throw;
        m_.restore(start);
        if (k == s_.maxBacktracks)
          act = safe;  // last resort: the activations known to step from this start
        else
          for (std::size_t i = 0; i < act.size(); ++i) act[i] = 0.5 * (act[i] + safe[i]);
        ++out.backtracks;
      }
    }
    out.forwardSeconds += since(t);
    return act;
  };
  std::vector<double> safe = aPrev_;  // the previous step's activations stepped
  TrackingQpParams qp;
  qp.wm = s_.trackingWeight;
  qp.wa = s_.activationWeight;
  qp.wd = s_.dampingWeight;
  qp.h = h;
  if (!s_.exciterWeights.empty())
    qp.activationWeights = Eigen::Map<const Eigen::VectorXd>(s_.exciterWeights.data(), ne);
  const Eigen::VectorXd ap = Eigen::Map<const Eigen::VectorXd>(aPrev_.data(), ne);
  // The step's true objective at activations `act` with the forward step's target
  // velocities v: the QP's f with v(act) in place of its linear prediction. The tracking
  // term is normalised once per step (by the first response), so that the values of
  // different iterates compare.
  double trackingScale = 0;
  auto merit = [&](const std::vector<double>& act, const Eigen::VectorXd& v) {
    const Eigen::VectorXd av = Eigen::Map<const Eigen::VectorXd>(act.data(), ne);
    double reg = 0;
    for (int i = 0; i < ne; ++i) reg += (qp.activationWeights.size() ? qp.activationWeights[i] : 1.0) * av[i] * av[i];
    const double rate = qp.wd > 0 ? qp.wd / (h * h) * (av - ap).squaredNorm() : 0.0;
    return 0.5 * (qp.wm * trackingScale * w.cwiseProduct(vstar - v).squaredNorm() + qp.wa * reg + rate);
  };
  Eigen::MatrixXd A, J;
  // The first forward step, from the previous step's activations.
  a = forward(a, safe);
  safe = a;
  ++out.iterations;
  auto t = Clock::now();
  J = targetJacobian();
  Eigen::VectorXd va = targetVelocities(J);
  out.linearisationSeconds += since(t);
  // Iterate QP and forward step. Each new iterate must lower the true objective; a QP answer
  // that does not (its linear prediction missed the nonlinear step) is halved towards the
  // best iterate up to `lineSearchSteps` times, and when none helps the best iterate stays.
  // The model always ends in the state of the best iterate stepped.
  std::vector<double> bestA = a;
  double best = std::numeric_limits<double>::infinity();
  bool stateIsBest = true;
  model::CoupledModel::Snapshot bestState;
  // When every point of a QP answer's line search is rejected, the linear model misled the
  // QP (typically a unilateral contact, such as the bite, that the linearisation sees as a
  // spring both ways), so the QP is solved again about the same iterate with a
  // Levenberg-Marquardt term mu/2 ||a - a_it||^2 added, mu raised tenfold each time, up to
  // `dampingRetries` times: the directions the targets barely see (where such swaps live)
  // are damped first. mu only shapes the proposals; the objective is the QP's f.
  double mu = 0;
  int retries = 0;
  bool fresh = true;  // the model is in the best iterate's state, so its response is current
  for (int it = 0; it + 1 < s_.maxIterations;) {
    // Linear model of the target velocities around the current (best) iterate:
    // v(a') = v(a) + A (a' - a). With reuseResponse, later iterations keep the first A (a
    // chord iteration) and take only v(a) from the forward step just made.
    t = Clock::now();
    if (fresh && (it == 0 || !s_.reuseResponse)) {
      A = J * m_.excitationResponse();
      ++out.linearisations;
    }
    fresh = false;
    out.linearisationSeconds += since(t);
    if (best == std::numeric_limits<double>::infinity()) {  // the step's first QP
      trackingScale = trackingNormalisationFactor(A, w);
      best = merit(a, va);
    }
    t = Clock::now();
    const Eigen::VectorXd a0 = Eigen::Map<const Eigen::VectorXd>(a.data(), ne);
    const Eigen::VectorXd b = vstar - va + A * a0;
    TrackingQpParams q = qp;
    Eigen::VectorXd centre = ap;
    if (mu > 0) {
      // wd/h^2 ||a - a_prev||^2 + mu ||a - a0||^2 = (wd/h^2 + mu) ||a - c||^2 + const.
      const double r = qp.wd / (h * h);
      centre = (r * ap + mu * a0) / (r + mu);
      q.wd = (r + mu) * h * h;
    }
    const QpSolve sol = solvers_->backend.solve(A, b, w, q, centre, a0);
    out.qpSeconds += since(t);
    ++out.qpSolves;
    out.qpIterations += sol.result.iterations;
    out.qpRelativeKkt =
        std::max(out.qpRelativeKkt, sol.result.kktResidual / std::max(sol.gradientAtZero, std::numeric_limits<double>::min()));
    const Eigen::VectorXd& an = sol.result.a;
    const double change = (an - a0).lpNorm<Eigen::Infinity>();
    // Settled: keep the forward step just taken with a (what is reported is what was
    // applied; the QP's next answer differs from it by at most the tolerance).
    if (change <= s_.tolerance) break;
    std::vector<double> trial(an.data(), an.data() + ne);
    for (double& v : trial) v = std::clamp(v, 0.0, 1.0);  // round-off of the bounds only
    bool accepted = false;
    for (int ls = 0; ls <= s_.lineSearchSteps; ++ls) {
      if (stateIsBest) bestState = m_.snapshot();
      m_.restore(start);
      trial = forward(trial, safe);
      ++out.iterations;
      t = Clock::now();
      const Eigen::MatrixXd Jt = targetJacobian();
      const Eigen::VectorXd vt = targetVelocities(Jt);
      out.linearisationSeconds += since(t);
      const double mt = merit(trial, vt);
      core::logDebug() << "inverse t " << t1 << " iteration " << it << " (mu " << mu << ") line search " << ls
                       << ": objective " << mt << ", best " << best << ", change " << change;
      if (std::isfinite(mt) && mt < best) {
        best = mt, a = bestA = trial, J = Jt, va = vt, safe = trial;
        stateIsBest = accepted = fresh = true;
        break;
      }
      stateIsBest = false;
      ++out.rejected;
      for (int i = 0; i < ne; ++i) trial[i] = 0.5 * (trial[i] + bestA[i]);
    }
    if (accepted) {
      ++it;
      mu = 0;
      continue;
    }
    if (retries == s_.dampingRetries) break;
    ++retries;
    ++out.dampingRetries;
    mu = mu > 0 ? 10 * mu : s_.dampingStart;
  }
  if (!stateIsBest) m_.restore(bestState);
  a = bestA;
  aPrev_ = a;
  ++steps_;
  out.time = m_.time();
  out.activations = a;
  const std::vector<Vec3> x1 = targetPositions();
  double sum = 0;
  for (int k = 0; k < nt; ++k) {
    const double e = (x1[k] - traj_.position(k, t1)).norm();
    sum += e * e;
    out.maxError = std::max(out.maxError, e);
  }
  out.trackingError = std::sqrt(sum / nt);
  return out;
}

}  // namespace orosim::inverse
