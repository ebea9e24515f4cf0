#include "inverse/controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "inverse/qp_backend.h"
#include "src/core/error.h"

namespace orosim::inverse {

Vec3 Trajectories::position(std::size_t k, double t) const {
  if (times.empty()) throw InputError("trajectories: no samples");
  if (t <= times.front()) return positions.front().at(k);
  if (t >= times.back()) return positions.back().at(k);
  const std::size_t i = std::upper_bound(times.begin(), times.end(), t) - times.begin();
  const double w = (t - times[i - 1]) / (times[i] - times[i - 1]);
  return (1 - w) * positions[i - 1].at(k) + w * positions[i].at(k);
}

Vec3 Trajectories::velocity(std::size_t k, double t) const {
  if (times.size() < 2) return Vec3::Zero();
  std::size_t i = std::upper_bound(times.begin(), times.end(), t) - times.begin();
  i = std::clamp<std::size_t>(i, 1, times.size() - 1);
  return (positions[i].at(k) - positions[i - 1].at(k)) / (times[i] - times[i - 1]);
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
    const Vec3 v = traj_.velocity(k, t0 + 0.5 * h) + (traj_.position(k, t0) - x0[k]) / s_.chaseTime;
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
  Eigen::MatrixXd A, J;
  for (int it = 0;; ++it) {
    if (it > 0) m_.restore(start);
    a = forward(a, safe);
    safe = a;
    ++out.iterations;
    if (it + 1 >= s_.maxIterations) break;
    // Linear model of the target velocities around a: v(a') = v(a) + A (a' - a). With
    // reuseResponse, later iterations keep the first A (a chord iteration) and take only
    // v(a) from the forward step just made.
    auto t = Clock::now();
    if (it == 0 || !s_.reuseResponse) {
      J = targetJacobian();
      A = J * m_.excitationResponse();
      ++out.linearisations;
    }
    const Eigen::VectorXd va = targetVelocities(J);
    out.linearisationSeconds += since(t);
    t = Clock::now();
    const Eigen::VectorXd a0 = Eigen::Map<const Eigen::VectorXd>(a.data(), ne);
    const Eigen::VectorXd b = vstar - va + A * a0;
    const QpSolve sol = solvers_->backend.solve(A, b, w, qp, ap, a0);
    out.qpSeconds += since(t);
    ++out.qpSolves;
    out.qpIterations += sol.result.iterations;
    out.qpRelativeKkt =
        std::max(out.qpRelativeKkt, sol.result.kktResidual / std::max(sol.gradientAtZero, std::numeric_limits<double>::min()));
    const Eigen::VectorXd& an = sol.result.a;
    const double change = (an - a0).lpNorm<Eigen::Infinity>();
    std::vector<double> next(an.data(), an.data() + ne);
    for (double& v : next) v = std::clamp(v, 0.0, 1.0);  // round-off of the bounds only
    // Settled: keep the forward step just taken with a (what is reported is what was
    // applied; the QP's next answer differs from it by at most the tolerance).
    if (change <= s_.tolerance) break;
    a = next;
  }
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
