#include "src/model/coupled_model.h"

#include <algorithm>
#include <chrono>
#include <map>

#include "fem/component_builder.h"
#include "fem/embedded_point.h"
#include "muscles/model_muscles.h"
#include "src/core/error.h"
#include "src/model/contact.h"
#include "src/model/node_muscles.h"

namespace orosim::model {

namespace {
core::ModelSpec withGravity(core::ModelSpec s, const std::optional<core::Vec3>& g) {
  if (g) s.gravity = *g;
  return s;
}
}  // namespace

std::optional<core::Vec3> gravityForPosture(const std::string& posture, const core::Vec3& modelGravity) {
  if (posture == "upright") return std::nullopt;
  if (posture == "off") return core::Vec3::Zero();
  if (posture == "supine") return core::Vec3(-modelGravity.norm(), 0, 0);
  throw InputError("gravity '" + posture + "' (expected upright, supine or off)");
}

CoupledModel::CoupledModel(const core::LoadedModel& L, const CoupledOptions& o)
    : spec_(withGravity(L.spec, o.gravity)), options_(o) {
  if (spec_.components.empty()) throw InputError(L.path + ": the model has no FE component");
  if (spec_.components.size() > 1)
    throw InputError(L.path + ": the coupled step handles one FE component (the tongue); the model has " +
                     std::to_string(spec_.components.size()));
  const core::FeComponentSpec& cs = spec_.components.front();
  feName_ = cs.name;
  const core::VolumeMesh& mesh = L.components.at(cs.name);
  rigid_ = std::make_unique<bodies::RigidSystem>(spec_);
  muscles_ = muscles::addModelMuscles(*rigid_, spec_, [&](const core::PointMuscleSpec& mu, const core::MuscleEndpoint& e) {
    std::vector<std::pair<int, double>> weights;
    if (e.node >= static_cast<int>(mesh.nodes.size()))
      throw InputError(L.path + ": muscle '" + mu.name + "': its end on '" + e.body + "' names no node of the mesh");
    if (e.node >= 0) {
      weights = {{e.node, 1.0}};
    } else {
      try {
        const fem::EmbeddedPoint ep = fem::EmbeddedPoint::atReferencePosition(mesh, e.point);
        for (const auto& [n, w] : ep.weights())
          if (w != 0) weights.push_back({n, w});
      } catch (const InputError&) {
        throw InputError(L.path + ": muscle '" + mu.name + "': its end (" + std::to_string(e.point[0] * 1e3) + ", " +
                         std::to_string(e.point[1] * 1e3) + ", " + std::to_string(e.point[2] * 1e3) +
                         ") mm is neither within 1 mm of a node of '" + e.body + "' nor inside its mesh");
      }
    }
    muscles::ExternalPoint& p = nodePoints_.emplace_back();
    core::Vec3 at = core::Vec3::Zero();
    for (const auto& [n, w] : weights) at += w * mesh.nodes[n];
    p.position = SimTK::Vec3(at[0], at[1], at[2]);
    nodeEnds_.push_back({mu.name, weights, &p});
    return &p;
  });
  fe_ = fem::buildComponent(cs, mesh, spec_.gravity, L.path);
  exciters_ = std::make_unique<muscles::ExciterSet>(spec_, fe_.get(), muscles_);
  activations_.assign(exciters_->size(), 0.0);
  // Attachments: nodes on movable bodies ride on them; nodes on fixed bodies are held.
  std::map<int, std::string> owner;
  for (const core::AttachmentSpec& a : spec_.attachments) {
    if (a.component != cs.name) continue;
    auto it = mesh.nodeSets.find(a.nodeSet);
    if (it == mesh.nodeSets.end())
      throw InputError(L.path + ": attachment '" + a.name + "': node set '" + a.nodeSet + "' is not in component '" +
                       cs.name + "'");
    const core::BodySpec* b = spec_.body(a.body);
    const bool fixed = a.body == "ground" || (b && b->fixed);
    for (int n : it->second) {
      auto [pos, fresh] = owner.emplace(n, a.body);
      if (!fresh && pos->second != a.body)
        throw InputError(L.path + ": attachment '" + a.name + "': node " + std::to_string(n) + " is attached to both '" +
                         pos->second + "' and '" + a.body + "'");
      if (!fresh) continue;
      if (fixed)
        fixedNodes_.push_back(n);
      else
        attachments_.push_back({n, rigid_->body(a.body), rigid_->stationOf(a.body, mesh.nodes[n])});
    }
  }
  for (const NodeEnd& e : nodeEnds_)
    for (const auto& [n, w] : e.weights)
      if (owner.count(n))
        throw InputError(L.path + ": muscle '" + e.muscle + "': node " + std::to_string(n) + " of '" + cs.name +
                         "' is attached to '" + owner.at(n) + "'; a muscle on the tongue must end on a free node (or inside an "
                         "element of free nodes)");
  if (o.contact) {
    auto it = L.surfaces.end();
    for (const core::SurfaceSpec& s : spec_.surfaces)
      if (s.role == "contact" && (s.body == "ground" || (spec_.body(s.body) && spec_.body(s.body)->fixed)))
        it = L.surfaces.find(s.name);
    if (it == L.surfaces.end())
      throw InputError(L.path + ": contact is on but the model has no fixed surface with role 'contact' (the palate)");
    palate_ = it->second;
  }
}

CoupledModel::~CoupledModel() = default;

void CoupledModel::initialize() {
  if (initialized_) return;
  state_ = rigid_->system.realizeTopology();
  if (options_.eulerAngles) rigid_->matter.setUseEulerAngles(state_, true);
  rigid_->system.realizeModel(state_);
  rigid_->system.realize(state_, SimTK::Stage::Position);
  coupling_ = std::make_unique<RigidCoupling>(rigid_->system, state_, attachments_);
  solver_ = std::make_unique<fem::FeSolver>(*fe_, options_.solver);
  solver_->fixNodes(fixedNodes_);
  solver_->setCoupling(coupling_.get());
  if (options_.contact) {
    contact_ = std::make_unique<PalateContact>(*fe_, palate_, options_.contactStiffness);
    solver_->addForceTerm(contact_.get());
  }
  if (!nodeEnds_.empty()) {
    std::vector<NodeMuscles::End> ends;
    for (const NodeEnd& e : nodeEnds_) {
      const auto m = std::find_if(muscles_.begin(), muscles_.end(), [&](const auto& p) { return p->params().name == e.muscle; });
      ends.push_back({m->get(), e.weights, e.point});
    }
    nodeMuscles_ = std::make_unique<NodeMuscles>(*coupling_, rigid_->system, state_, std::move(ends));
    nodeMuscles_->sync(solver_->positions(), solver_->velocities());
    solver_->addForceTerm(nodeMuscles_.get());
  }
  initialized_ = true;
}

void CoupledModel::setActivations(const std::vector<double>& a) {
  if (a.size() != exciters_->size())
    throw InputError("coupled model: " + std::to_string(a.size()) + " activations for " +
                     std::to_string(exciters_->size()) + " exciters");
  initialize();
  exciters_->apply(a, fe_.get(), &state_, muscles_);
  activations_ = a;
}

void CoupledModel::advanceAuxiliaryStates(double h) {
  // Continuous state variables of Simbody forces (activation dynamics of muscles, a user's
  // force states) by linearly implicit Euler with the diagonal of dzdot/dz from finite
  // differences: exact backward Euler for first-order activation dynamics, stable for any
  // decaying state. Evaluated at the start-of-step mechanical state (a staggered update:
  // the mechanical step then sees z at the end of the step).
  const int nz = state_.getNZ();
  if (nz == 0) return;
  auto zdot = [&]() {
    rigid_->system.realize(state_, SimTK::Stage::Acceleration);
    return SimTK::Vector(state_.getZDot());
  };
  const SimTK::Vector z0 = state_.getZ();
  const SimTK::Vector f0 = zdot();
  SimTK::Vector z1 = z0;
  for (int i = 0; i < nz; ++i) {
    const double eps = 1e-7 * std::max(1.0, std::abs(z0[i]));
    state_.updZ()[i] = z0[i] + eps;
    const double dfdz = (zdot()[i] - f0[i]) / eps;
    state_.updZ()[i] = z0[i];
    const double denom = 1 - h * std::min(dfdz, 0.0);  // only the decaying part implicitly
    z1[i] = z0[i] + h * f0[i] / denom;
  }
  state_.updZ() = z1;
}

StepStats CoupledModel::step(double h, const std::vector<double>& activations) {
  const auto start = std::chrono::steady_clock::now();
  setActivations(activations);
  advanceAuxiliaryStates(h);
  const fem::SolveStats s = solver_->step(h);
  lastStep_ = h;
  // The last reactions at the driven DOFs are the FE's forces on the attached nodes.
  coupling_->setReactions(solver_->drivenReactions());  // driven nodes = attachments, same order
  StepStats out;
  out.newtonIterations = s.newtonIterations;
  out.factorizations = s.factorizations;
  out.retries = s.retries;
  out.augmentedIterations = s.augmentedIterations;
  out.residual = s.residual;
  out.volumeError = s.volumeError;
  out.constraintError = constraintError();
  out.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

SimTK::Vec3 CoupledModel::markerPosition(const std::string& name) const {
  rigid_->system.realize(state_, SimTK::Stage::Position);
  return rigid_->markerPosition(state_, name);
}

SimTK::Vec3 CoupledModel::markerVelocity(const std::string& name) const {
  rigid_->system.realize(state_, SimTK::Stage::Velocity);
  auto it = rigid_->markers().find(name);
  if (it == rigid_->markers().end()) throw InputError("model: '" + name + "' is not a marker");
  return it->second.body.findStationVelocityInGround(state_, it->second.station);
}

SimTK::Transform CoupledModel::bodyPose(const std::string& name) const {
  rigid_->system.realize(state_, SimTK::Stage::Position);
  return rigid_->body(name).getBodyTransform(state_);
}

SimTK::SpatialVec CoupledModel::reactionOn(const std::string& body) const { return coupling_->reactionOn(rigid_->body(body)); }

CoupledModel::Snapshot CoupledModel::snapshot() const {
  Snapshot s;
  s.x = solver_->positions();
  s.v = solver_->velocities();
  s.t = solver_->time();
  s.pressure = fe_->pressureMultipliers();
  s.bodies = coupling_->saveState();
  s.activations = activations_;
  s.cache = solver_->cache();
  s.couplingMultipliers = solver_->couplingMultipliers();
  for (int i = 0; i < state_.getNZ(); ++i) s.auxiliary.push_back(state_.getZ()[i]);
  return s;
}

void CoupledModel::restore(const Snapshot& s) {
  solver_->setState(s.x, s.v);
  if (nodeMuscles_) nodeMuscles_->sync(s.x, s.v);
  solver_->setTime(s.t);
  fe_->setPressureMultipliers(s.pressure);
  coupling_->restoreState(s.bodies);
  setActivations(s.activations);
  solver_->setCache(s.cache);
  solver_->setCouplingMultipliers(s.couplingMultipliers);
  for (int i = 0; i < state_.getNZ() && i < static_cast<int>(s.auxiliary.size()); ++i) state_.updZ()[i] = s.auxiliary[i];
}

void CoupledModel::prepareResponse() {
  // Hard incompressibility: the step's multipliers made its response isochoric; a stiff
  // penalty in the linearisation does the same for the response (measured: within 3 % of
  // finite differences of whole steps, against ~25 % with the step's own penalty).
  // Modified Newton may have kept an older factorisation than the step's last iteration's:
  // then the step's own system is factorised again at the converged state.
  if (fe_->settings().incompressibility == fem::Incompressibility::Hard)
    solver_->relinearize(responsePenaltyScale_);
  else if (solver_->settings().reuseFactorization)
    solver_->relinearize(1.0);
}

double CoupledModel::responseStep(const std::string& what, const char* trapezoidalReason) {
  initialize();
  if (!(lastStep_ > 0)) throw InputError(what + ": take a step first (it linearises the last step)");
  if (trapezoidalReason && options_.solver.integrator == fem::Integrator::Trapezoidal)
    throw InputError(what + ": only for backward Euler steps (" + trapezoidalReason + ")");
  return lastStep_;
}

Eigen::MatrixXd CoupledModel::velocityResponse(const Eigen::MatrixXd& dRf, const Eigen::MatrixXd& dRz) const {
  // One bordered solve for all columns (a multi-column back-solve with the factorisation);
  // z is h times the mean velocity of the step (backward Euler: the end velocity), so the
  // end-of-step velocities change by dz / h, or 2 dz / h with the trapezoidal rule.
  Eigen::MatrixXd dx, dz;
  solver_->solveLastSystem(dRf, dRz, &dx, &dz);
  const double c = (options_.solver.integrator == fem::Integrator::Trapezoidal ? 2.0 : 1.0) / lastStep_;
  Eigen::MatrixXd out(dx.rows() + dz.rows(), dx.cols());
  out.topRows(dx.rows()) = c * dx;
  out.bottomRows(dz.rows()) = c * dz;
  return out;
}

void CoupledModel::setGravity(const core::Vec3& g) {
  initialize();
  fe_->setGravity(g);
  rigid_->gravity.setGravityVector(state_, bodies::toSimTK(g));
  spec_.gravity = g;
}

Eigen::VectorXd CoupledModel::gravityResponse(const core::Vec3& direction) {
  responseStep("gravity response", "the trapezoidal rule's start-of-step body forces hold the old gravity");
  if (!(direction.norm() > 0) || !direction.allFinite()) throw InputError("gravity response: the direction must be a non-zero vector");
  const core::Vec3 d = direction.normalized();
  prepareResponse();
  const int nx = fe_->numDofs(), nu = state_.getNU();
  // The back-solve takes minus the residuals' derivatives (as for the exciters). FE: the
  // residual holds -M g (linear in g: exact). Bodies: the residual's change when Simbody's
  // gravity changes, from the coupling's residual at the converged state (also linear).
  Eigen::MatrixXd dRf(nx, 1), dRz(nu, 1);
  dRf.col(0) = fe_->uniformLoad(d);
  Eigen::VectorXd r0, r1;
  const core::Vec3 g0 = spec_.gravity;
  rigid_->gravity.setGravityVector(state_, bodies::toSimTK(g0 + d));
  coupling_->residual(coupling_->reactions(), coupling_->multipliers(), &r1, nullptr);
  rigid_->gravity.setGravityVector(state_, bodies::toSimTK(g0));
  coupling_->residual(coupling_->reactions(), coupling_->multipliers(), &r0, nullptr);  // and the state is realised at g0 again
  dRz.col(0) = -(r1 - r0);
  return velocityResponse(dRf, dRz).col(0);
}

void CoupledModel::setMatrixScale(double s) {
  initialize();
  fe_->setMatrixScale(s);
  solver_->setCache({});  // the stored start-of-step force and tangent hold the old stiffness
}

Eigen::VectorXd CoupledModel::stiffnessResponse() {
  responseStep("stiffness response", "a trapezoidal step's start-of-step force holds the old stiffness");
  prepareResponse();
  const fem::Vector x = solver_->positions();
  // The matrix's force is linear in its scale: a one-sided difference is exact to round-off.
  const double s0 = fe_->matrixScale(), delta = 1e-3;
  fem::Vector f0, f1;
  fe_->assemble(x, &f0, nullptr);
  {
    struct Restore {  // the scale goes back even when the assembly throws
      fem::FeModel& m;
      double s;
      ~Restore() { m.setMatrixScale(s); }
    } restore{*fe_, s0};
    fe_->setMatrixScale(s0 * (1 + delta));
    fe_->assemble(x, &f1, nullptr);
  }
  // Per unit of log(scale); the bodies' residual does not depend on it.
  const Eigen::MatrixXd dRf = -(f1 - f0) / delta;
  return velocityResponse(dRf, Eigen::MatrixXd::Zero(state_.getNU(), 1)).col(0);
}

Eigen::MatrixXd CoupledModel::excitationResponse() {
  responseStep("excitation response", nullptr);
  const bool trap = options_.solver.integrator == fem::Integrator::Trapezoidal;
  const int nx = fe_->numDofs(), nu = state_.getNU(), ne = static_cast<int>(exciters_->size());
  prepareResponse();
  const fem::Vector x = solver_->positions();
  const std::vector<double> a0 = activations_;
  // The elements each exciter's bundles cover: only their forces depend on its activation
  // (fibre stress and the matrix's activation stiffening), so dR/da_k is the change of
  // their summed force alone; the other elements' contributions cancel exactly.
  if (exciterElements_.size() != exciters_->size()) {
    exciterElements_.assign(exciters_->size(), {});
    for (std::size_t k = 0; k < exciters_->size(); ++k) {
      std::vector<int>& els = exciterElements_[k];
      for (int b : exciters_->exciters()[k].bundles)
        els.insert(els.end(), fe_->bundles()[b].elements.begin(), fe_->bundles()[b].elements.end());
      std::sort(els.begin(), els.end());
      els.erase(std::unique(els.begin(), els.end()), els.end());
    }
  }
  Eigen::VectorXd r0;
  coupling_->residual(coupling_->reactions(), coupling_->multipliers(), &r0, nullptr);
  Eigen::MatrixXd dRf = Eigen::MatrixXd::Zero(nx, ne), dRz = Eigen::MatrixXd::Zero(nu, ne);
  const double delta = 1e-3;
  fem::Vector f0, f1;
  // Muscles ending on tongue nodes: their pull on the nodes (the FE side of the point muscles).
  const auto nodePull = [&]() {
    fem::Vector g = fem::Vector::Zero(nx);
    if (nodeMuscles_) nodeMuscles_->add(x, g, nullptr);
    return g;
  };
  const fem::Vector g0 = nodePull();
  for (int k = 0; k < ne; ++k) {
    // Forces are affine in each activation (active fibre stress and activation stiffening
    // scale with it), so a one-sided difference is exact up to round-off; step away from
    // the bound.
    const muscles::ExciterTargets& ex = exciters_->exciters()[k];
    std::vector<double> a = a0;
    const double d = a0[k] + delta <= 1.0 ? delta : -delta;
    a[k] += d;
    const std::vector<int>& els = exciterElements_[k];
    if (!els.empty()) fe_->assembleElements(x, els, &f0);
    exciters_->apply(a, fe_.get(), &state_, muscles_);
    if (!els.empty()) {
      fe_->assembleElements(x, els, &f1);
      // dR/da: the FE residual holds f (backward Euler) or f/2 (trapezoidal).
      dRf.col(k) = -(trap ? 0.5 : 1.0) * (f1 - f0) / d;
    }
    if (!ex.muscles.empty()) {  // the bodies' residual depends on the point muscles only
      Eigen::VectorXd r1;
      coupling_->residual(coupling_->reactions(), coupling_->multipliers(), &r1, nullptr);
      dRz.col(k) = -(r1 - r0) / d;
      if (nodeMuscles_) dRf.col(k) -= (trap ? 0.5 : 1.0) * (nodePull() - g0) / d;
    }
    exciters_->apply(a0, fe_.get(), &state_, muscles_);
  }
  coupling_->residual(coupling_->reactions(), coupling_->multipliers(), &r0, nullptr);  // leaves the state as it was
  return velocityResponse(dRf, dRz);
}

double CoupledModel::energy() const {
  rigid_->system.realize(state_, SimTK::Stage::Dynamics);
  return solver_->totalEnergy() + rigid_->system.calcEnergy(state_);
}

double CoupledModel::constraintError() const {
  rigid_->system.realize(state_, SimTK::Stage::Position);
  const int mp = state_.getNQErr() - rigid_->matter.getNumQuaternionsInUse(state_);
  double e = 0;
  for (int i = 0; i < mp; ++i) e = std::max(e, std::abs(state_.getQErr()[i]));
  return e;
}

}  // namespace orosim::model
