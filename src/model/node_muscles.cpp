#include "src/model/node_muscles.h"

#include <Eigen/Core>
#include <algorithm>

#include "src/core/error.h"

namespace orosim::model {

namespace {
SimTK::Vec3 toSimTK(const fem::Vec3& v) { return {v[0], v[1], v[2]}; }

SimTK::Vec3 pathPoint(const muscles::PathPoint& p, const SimTK::State& s) {
  return p.external ? p.external->position : p.body.findStationLocationInGround(s, p.station);
}
}  // namespace

NodeMuscles::NodeMuscles(const RigidCoupling& coupling, const SimTK::MultibodySystem& system, SimTK::State& state,
                         std::vector<End> ends)
    : coupling_(coupling), system_(system), s_(state), ends_(std::move(ends)), tension_(ends_.size(), 0.0) {
  for (const End& e : ends_) {
    const auto& path = e.muscle->path();
    if (path.size() < 2 || (path.front().external != e.point && path.back().external != e.point))
      throw InputError("muscle '" + e.muscle->params().name + "': its FE node end must be the first or last point of its path");
  }
}

void NodeMuscles::beginStep(double h, bool trapezoidal, const fem::Vector& xn, const fem::Vector& vn) {
  h_ = h;
  trap_ = trapezoidal && h > 0;
  xn_ = xn;
  vn_ = h > 0 ? vn : fem::Vector::Zero(vn.size());  // a static solve is at rest
  place(xn);  // at the start: the start velocity
}

void NodeMuscles::sync(const fem::Vector& x, const fem::Vector& v) {
  h_ = 0;
  trap_ = false;
  xn_ = x;
  vn_ = v;
  place(x);
}

fem::Vec3 NodeMuscles::endOf(const End& e, const fem::Vector& x) const {
  fem::Vec3 p = fem::Vec3::Zero();
  for (const auto& [n, w] : e.weights) p += w * x.segment<3>(3 * n);
  return p;
}

void NodeMuscles::place(const fem::Vector& x) const {
  for (const End& e : ends_) {
    const fem::Vec3 p = endOf(e, x);
    fem::Vec3 v = vn_.size() == x.size() ? endOf(e, vn_) : fem::Vec3::Zero();
    // Inside a step the end's velocity is the rule's at the trial position; at the step's
    // start itself (the start-of-step force of the trapezoidal rule) it is the start velocity.
    if (h_ > 0 && xn_.size() == x.size() && p != endOf(e, xn_)) {
      const fem::Vec3 d = p - endOf(e, xn_);
      v = trap_ ? fem::Vec3(2.0 * d / h_ - v) : fem::Vec3(d / h_);
    }
    e.point->position = toSimTK(p);
    e.point->velocity = toSimTK(v);
  }
}

NodeMuscles::Local NodeMuscles::evaluate(std::size_t k, const fem::Vector& x) const {
  const End& e = ends_[k];
  const muscles::PointMuscle& m = *e.muscle;
  const auto& path = m.path();
  system_.realize(s_, SimTK::Stage::Velocity);
  Local o;
  o.neighbour = path.front().external == e.point ? 1 : static_cast<int>(path.size()) - 2;
  const SimTK::Vec3 d = pathPoint(path[o.neighbour], s_) - toSimTK(endOf(e, x));
  o.l1 = d.norm();
  if (!(o.l1 > 1e-9))
    throw NumericalError("muscle '" + m.params().name + "': its end on the tongue reached the next point of its path (zero length)");
  o.u = d / o.l1;
  const double l = m.getLength(s_), ldot = m.getLengtheningSpeed(s_), a = m.getActivation(s_);
  o.T = m.tension(l, ldot, a);
  // Partial derivatives of the tension curve by central differences (it is piecewise smooth;
  // exact for the linear damping), combined as dT/dl along the rule: T_l + T_v c.
  const double dl = 1e-7 * std::max(l, 1e-3), dv = 1e-6;
  const double Tl = (m.tension(l + dl, ldot, a) - m.tension(l - dl, ldot, a)) / (2 * dl);
  const double Tv = (m.tension(l, ldot + dv, a) - m.tension(l, ldot - dv, a)) / (2 * dv);
  const double c = h_ > 0 ? (trap_ ? 2 / h_ : 1 / h_) : 0.0;
  o.dTdl = Tl + Tv * c;
  tension_[k] = o.T;
  return o;
}

double NodeMuscles::add(const fem::Vector& x, fem::Vector& f, fem::SparseMatrix* K) {
  place(x);
  for (std::size_t k = 0; k < ends_.size(); ++k) {
    const Local o = evaluate(k, x);
    const auto& W = ends_[k].weights;
    for (const auto& [n, w] : W)
      for (int i = 0; i < 3; ++i) f[3 * n + i] -= w * o.T * o.u[i];  // the pull on the end enters f with a minus
    if (!K) continue;
    Eigen::Matrix3d Km;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Km(i, j) = o.dTdl * o.u[i] * o.u[j] + o.T / o.l1 * ((i == j ? 1.0 : 0.0) - o.u[i] * o.u[j]);
    for (const auto& [a, wa] : W)
      for (const auto& [b, wb] : W)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) K->coeffRef(3 * a + i, 3 * b + j) += wa * wb * Km(i, j);
  }
  return 0;  // not conservative (activation, damping; the body end's work is not the FE's)
}

void NodeMuscles::couplingDerivative(const fem::Vector& x, std::vector<fem::CouplingRow>* rows) const {
  place(x);
  const int nz = coupling_.numUnknowns();
  for (std::size_t k = 0; k < ends_.size(); ++k) {
    const End& e = ends_[k];
    const Local o = evaluate(k, x);
    const auto& path = e.muscle->path();
    // dl/dz over the whole path (points on bodies move with z; the node and ground do not).
    std::vector<Eigen::MatrixXd> J(path.size());
    for (std::size_t p = 0; p < path.size(); ++p)
      J[p] = path[p].external ? Eigen::MatrixXd::Zero(3, nz) : coupling_.stationJacobian(path[p].body, path[p].station);
    Eigen::RowVectorXd dl = Eigen::RowVectorXd::Zero(nz);
    for (std::size_t p = 0; p + 1 < path.size(); ++p) {
      const SimTK::Vec3 d = pathPoint(path[p + 1], s_) - pathPoint(path[p], s_);
      const SimTK::Vec3 w = d / d.norm();
      const Eigen::RowVector3d wr(w[0], w[1], w[2]);
      dl += wr * (J[p + 1] - J[p]);
    }
    const Eigen::Vector3d u(o.u[0], o.u[1], o.u[2]);
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - u * u.transpose();
    // f holds -g at the node: d f / dz = -(u dT/dz + T / l_1 P J_1).
    const Eigen::MatrixXd D = -(u * (o.dTdl * dl) + o.T / o.l1 * P * J[o.neighbour]);
    for (const auto& [n, w] : e.weights)
      for (int i = 0; i < 3; ++i) rows->push_back({3 * n + i, w * D.row(i)});
  }
}

}  // namespace orosim::model
