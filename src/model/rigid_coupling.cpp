#include "src/model/rigid_coupling.h"

#include "src/core/error.h"

namespace orosim::model {

using SimTK::Stage;

namespace {
Eigen::VectorXd toEigen(const SimTK::Vector& v) {
  Eigen::VectorXd out(v.size());
  for (int i = 0; i < v.size(); ++i) out[i] = v[i];
  return out;
}
SimTK::Vector toSimTK(const Eigen::VectorXd& v) {
  SimTK::Vector out(static_cast<int>(v.size()));
  for (int i = 0; i < out.size(); ++i) out[i] = v[i];
  return out;
}
}  // namespace

RigidCoupling::RigidCoupling(const SimTK::MultibodySystem& system, SimTK::State& state, std::vector<NodeAttachment> nodes)
    : system_(system), matter_(system.getMatterSubsystem()), s_(state), nodes_(std::move(nodes)) {
  for (const NodeAttachment& a : nodes_) nodeIds_.push_back(a.node);
  system_.realize(s_, Stage::Position);
  nu_ = s_.getNU();
  nq_ = s_.getNQ();
  mp_ = s_.getNQErr() - matter_.getNumQuaternionsInUse(s_);
  if (s_.getNUDotErr() != mp_)
    throw InputError("coupled step: the Simbody system has " + std::to_string(s_.getNUDotErr() - mp_) +
                     " non-holonomic or acceleration-only constraint equations; the implicit FE-body step supports "
                     "holonomic constraints only");
  lambda_ = Eigen::VectorXd::Zero(mp_);
  lastRc_ = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(nodes_.size()));
  start_ = s_;
  q0_ = s_.getQ();
  u0_ = s_.getU();
  t0_ = s_.getTime();
  zTrial_ = Eigen::VectorXd::Zero(nu_);
}

SimTK::Vector RigidCoupling::generalisedForce(const SimTK::State& s) const {
  // F = applied - inertial (velocity) forces, from inverse dynamics with udot = 0.
  system_.realize(s, Stage::Dynamics);
  SimTK::Vector res;
  matter_.calcResidualForceIgnoringConstraints(s, system_.getMobilityForces(s, Stage::Dynamics),
                                               system_.getRigidBodyForces(s, Stage::Dynamics), SimTK::Vector(nu_, 0.0), res);
  return -res;
}

void RigidCoupling::beginStep(double h, bool trapezoidal) {
  h_ = h;
  trap_ = trapezoidal && h > 0;
  t0_ = s_.getTime();
  q0_ = s_.getQ();
  u0_ = s_.getU();
  start_ = s_;
  system_.realize(start_, Stage::Position);
  F0_ = trap_ ? generalisedForce(start_) : SimTK::Vector(nu_, 0.0);
  zTrial_ = Eigen::VectorXd::Zero(nu_);
  applyIncrement(zTrial_);
}

Eigen::VectorXd RigidCoupling::predictor() const { return h_ * toEigen(u0_); }

void RigidCoupling::applyIncrement(const Eigen::VectorXd& z) {
  SimTK::Vector dq;
  matter_.multiplyByN(start_, false, toSimTK(z), dq);
  s_.updQ() = q0_ + dq;
  SimTK::Vector u(nu_, 0.0);
  if (h_ > 0) {
    for (int i = 0; i < nu_; ++i) u[i] = trap_ ? 2 * z[i] / h_ - u0_[i] : z[i] / h_;
  }
  s_.updU() = u;
  s_.setTime(t0_ + h_);
}

void RigidCoupling::setIncrement(const Eigen::VectorXd& z) {
  if (z.size() != nu_) throw InputError("coupled step: increment of the wrong size");
  zTrial_ = z;
  applyIncrement(z);
}

Eigen::VectorXd RigidCoupling::drivenPositions() const {
  system_.realize(s_, Stage::Position);
  Eigen::VectorXd x(3 * nodes_.size());
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const SimTK::Vec3 p = nodes_[k].body.findStationLocationInGround(s_, nodes_[k].station);
    for (int i = 0; i < 3; ++i) x[3 * k + i] = p[i];
  }
  return x;
}

Eigen::VectorXd RigidCoupling::drivenVelocities() const {
  system_.realize(s_, Stage::Velocity);
  Eigen::VectorXd v(3 * nodes_.size());
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const SimTK::Vec3 w = nodes_[k].body.findStationVelocityInGround(s_, nodes_[k].station);
    for (int i = 0; i < 3; ++i) v[3 * k + i] = w[i];
  }
  return v;
}

Eigen::MatrixXd RigidCoupling::stationsJacobian(const SimTK::Array_<SimTK::MobilizedBodyIndex>& bodies,
                                                const SimTK::Array_<SimTK::Vec3>& stations) const {
  system_.realize(s_, Stage::Position);
  Eigen::MatrixXd J(3 * bodies.size(), nu_);
  if (bodies.empty()) return J;
  SimTK::Matrix JS;
  matter_.calcStationJacobian(s_, bodies, stations, JS);
  for (int r = 0; r < JS.nrow(); ++r)
    for (int c = 0; c < nu_; ++c) J(r, c) = JS(r, c);
  return J * incrementMap();
}

Eigen::MatrixXd RigidCoupling::drivenJacobian() const {
  SimTK::Array_<SimTK::MobilizedBodyIndex> bodies;
  SimTK::Array_<SimTK::Vec3> stations;
  for (const NodeAttachment& a : nodes_) {
    bodies.push_back(a.body.getMobilizedBodyIndex());
    stations.push_back(a.station);
  }
  return stationsJacobian(bodies, stations);
}

Eigen::MatrixXd RigidCoupling::stationJacobian(const SimTK::MobilizedBody& body, const SimTK::Vec3& station) const {
  return stationsJacobian({body.getMobilizedBodyIndex()}, {station});
}

Eigen::MatrixXd RigidCoupling::incrementMap() const {
  // du-like change per dz: q = q_n + N(q_n) z, so dq = N(q_n) dz = N(q) du, du = N(q)^-1 N(q_n) dz.
  Eigen::MatrixXd T(nu_, nu_);
  SimTK::Vector e(nu_, 0.0), dq, du;
  for (int j = 0; j < nu_; ++j) {
    e = 0;
    e[j] = 1;
    matter_.multiplyByN(start_, false, e, dq);
    matter_.multiplyByNInv(s_, false, dq, du);
    for (int i = 0; i < nu_; ++i) T(i, j) = du[i];
  }
  return T;
}

Eigen::VectorXd RigidCoupling::bodyResidual(const Eigen::VectorXd& z, const Eigen::VectorXd& Rc,
                                            const Eigen::VectorXd& lambda) {
  applyIncrement(z);
  system_.realize(s_, Stage::Dynamics);
  // The FE reactions act on the bodies as point forces -Rc at the attachment stations.
  SimTK::Vector_<SimTK::SpatialVec> bodyForces = system_.getRigidBodyForces(s_, Stage::Dynamics);
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const SimTK::Vec3 f(-Rc[3 * k], -Rc[3 * k + 1], -Rc[3 * k + 2]);
    nodes_[k].body.applyForceToBodyPoint(s_, nodes_[k].station, f, bodyForces);
  }
  SimTK::Vector udot(nu_, 0.0);
  if (h_ > 0)
    for (int i = 0; i < nu_; ++i) udot[i] = (s_.getU()[i] - u0_[i]) / h_;
  SimTK::Vector res;
  matter_.calcResidualForceIgnoringConstraints(s_, system_.getMobilityForces(s_, Stage::Dynamics), bodyForces, udot, res);
  if (trap_) {
    // M udot - (F0 + F)/2 with res = M udot - F: add F/2 - F0/2, F = -(inverse dynamics at udot = 0).
    SimTK::Vector res0;
    SimTK::Vector_<SimTK::SpatialVec> onlyForces = system_.getRigidBodyForces(s_, Stage::Dynamics);
    matter_.calcResidualForceIgnoringConstraints(s_, system_.getMobilityForces(s_, Stage::Dynamics), onlyForces,
                                                 SimTK::Vector(nu_, 0.0), res0);
    res += -0.5 * res0 - 0.5 * F0_;
  }
  if (lambda.size() == mp_ && mp_ > 0) {
    SimTK::Vector gl;
    matter_.multiplyByGTranspose(s_, toSimTK(lambda), gl);
    res += gl;
  }
  return toEigen(res);
}

void RigidCoupling::residual(const Eigen::VectorXd& Rc, const Eigen::VectorXd& lambda, Eigen::VectorXd* r,
                             Eigen::MatrixXd* B) {
  const Eigen::VectorXd z = zTrial_;
  *r = bodyResidual(z, Rc, lambda);
  if (B) {
    // Central differences over every mobility: linearises all Simbody forces (a user's too),
    // the inertia and the moments of the FE reactions.
    B->resize(nu_, nu_);
    for (int j = 0; j < nu_; ++j) {
      Eigen::VectorXd zp = z, zm = z;
      zp[j] += eps_;
      zm[j] -= eps_;
      B->col(j) = (bodyResidual(zp, Rc, lambda) - bodyResidual(zm, Rc, lambda)) / (2 * eps_);
    }
  }
  applyIncrement(z);
}

void RigidCoupling::constraints(Eigen::VectorXd* phi, Eigen::MatrixXd* G) const {
  system_.realize(s_, Stage::Position);
  phi->resize(mp_);
  for (int i = 0; i < mp_; ++i) (*phi)[i] = s_.getQErr()[i];
  G->resize(mp_, nu_);
  if (mp_ == 0) return;
  SimTK::Matrix Gs;
  matter_.calcG(s_, Gs);
  for (int i = 0; i < mp_; ++i)
    for (int j = 0; j < nu_; ++j) (*G)(i, j) = Gs(i, j);
  *G = *G * incrementMap();
}

void RigidCoupling::endStep(const Eigen::VectorXd& z, const Eigen::VectorXd& lambda) {
  setIncrement(z);
  lambda_ = lambda;
  if (matter_.getNumQuaternionsInUse(s_) > 0) {
    system_.realize(s_, Stage::Time);
    matter_.normalizeQuaternions(s_);
  }
  system_.realize(s_, Stage::Position);
}

std::vector<double> RigidCoupling::saveState() const {
  std::vector<double> out;
  out.push_back(s_.getTime());
  for (int i = 0; i < nq_; ++i) out.push_back(s_.getQ()[i]);
  for (int i = 0; i < nu_; ++i) out.push_back(s_.getU()[i]);
  return out;
}

void RigidCoupling::restoreState(const std::vector<double>& v) {
  if (static_cast<int>(v.size()) != 1 + nq_ + nu_) throw InputError("coupled step: snapshot of the wrong size");
  s_.setTime(v[0]);
  for (int i = 0; i < nq_; ++i) s_.updQ()[i] = v[1 + i];
  for (int i = 0; i < nu_; ++i) s_.updU()[i] = v[1 + nq_ + i];
  system_.realize(s_, Stage::Position);
}

SimTK::SpatialVec RigidCoupling::reactionOn(const SimTK::MobilizedBody& b) const {
  system_.realize(s_, Stage::Position);
  const SimTK::Vec3 origin = b.getBodyOriginLocation(s_);
  SimTK::Vec3 force(0), moment(0);
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    if (nodes_[k].body.getMobilizedBodyIndex() != b.getMobilizedBodyIndex()) continue;
    const SimTK::Vec3 f(-lastRc_[3 * k], -lastRc_[3 * k + 1], -lastRc_[3 * k + 2]);
    const SimTK::Vec3 p = nodes_[k].body.findStationLocationInGround(s_, nodes_[k].station);
    force += f;
    moment += SimTK::cross(p - origin, f);
  }
  return SimTK::SpatialVec(moment, force);
}

}  // namespace orosim::model
