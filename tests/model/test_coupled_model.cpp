// The coupled tongue + jaw + hyoid step on the template model: attachments, reactions,
// constraint accuracy, stiff user forces, time accuracy and energy.
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <set>

#include "src/core/error.h"
#include "src/core/model_loader.h"
#include "src/model/contact.h"
#include "src/model/coupled_model.h"
#include "tests/model/model_test_util.h"

using namespace orosim;
using SimTK::Vec3;

namespace {
using modeltest::activation;
using modeltest::templateModel;

double maxDrivenError(model::CoupledModel& m) {
  double err = 0;
  for (const model::NodeAttachment& a : m.coupling().attachments()) {
    const Vec3 p = a.body.findStationLocationInGround(m.state(), a.station);
    const fem::Vec3 x = m.solver().position(a.node);
    err = std::max(err, (x - fem::Vec3(p[0], p[1], p[2])).norm());
  }
  return err;
}
}  // namespace

TEST(CoupledModel, AttachedNodesRideOnTheirBodiesAndReactionsBalance) {
  model::CoupledModel m(templateModel());
  const auto a = activation(m, {{"GGP", 0.2}, {"GH", 0.1}, {"AT", 0.02}});
  for (int i = 0; i < 5; ++i) {
    const model::StepStats s = m.step(0.01, a);
    EXPECT_LT(s.constraintError, 1e-9);
  }
  EXPECT_LT(maxDrivenError(m), 1e-9);
  // The reaction on each body equals the sum of the nodal forces on its attached nodes
  // (recomputed here from the solver's reactions and the node positions).
  const fem::Vector R = m.solver().reactionForces();
  const std::vector<int>& dofs = m.solver().constrainedDofs();
  for (const std::string body : {"mandible", "hyoid"}) {
    const SimTK::MobilizedBody& b = m.rigid().body(body);
    const Vec3 o = b.getBodyOriginLocation(m.state());
    Vec3 F(0), Mo(0);
    for (std::size_t k = 0; k < dofs.size(); k += 3) {
      const int node = dofs[k] / 3;
      bool onBody = false;
      for (const auto& at : m.coupling().attachments())
        onBody = onBody || (at.node == node && at.body.getMobilizedBodyIndex() == b.getMobilizedBodyIndex());
      if (!onBody) continue;
      const Vec3 f(-R[k], -R[k + 1], -R[k + 2]);
      const fem::Vec3 x = m.solver().position(node);
      F += f;
      Mo += SimTK::cross(Vec3(x[0], x[1], x[2]) - o, f);
    }
    const SimTK::SpatialVec w = m.reactionOn(body);
    EXPECT_GT(F.norm(), 1e-4) << body;
    EXPECT_LT((w[1] - F).norm(), 1e-12 + 1e-9 * F.norm()) << body;
    EXPECT_LT((w[0] - Mo).norm(), 1e-12 + 1e-9 * Mo.norm()) << body;
  }
}

TEST(CoupledModel, StiffUserSpringOnTheHyoidIsStableAtTenMilliseconds) {
  // A user's 10 kN/m spring from the hyoid to a ground point 2 mm below, through the plain
  // Simbody API: with the 10 g hyoid its period is 6 ms, shorter than the step.
  model::CoupledModel m(templateModel());
  const SimTK::MobilizedBody& hyoid = m.rigid().body("hyoid");
  const core::BodySpec* hs = m.spec().body("hyoid");
  SimTK::Force::TwoPointLinearSpring spring(m.rigid().forces, m.rigid().matter.Ground(),
                                            Vec3(hs->com[0], hs->com[1], hs->com[2] - 0.002), hyoid, Vec3(0), 1e4, 0.0);
  m.initialize();
  const Vec3 p0 = hyoid.getBodyOriginLocation(m.state());
  double maxSpeed = 0;
  for (int i = 0; i < 50; ++i) {
    m.step(0.01);
    m.rigid().system.realize(m.state(), SimTK::Stage::Velocity);
    maxSpeed = std::max(maxSpeed, hyoid.getBodyOriginVelocity(m.state()).norm());
  }
  const Vec3 p = hyoid.getBodyOriginLocation(m.state());
  // Pulled towards the anchor, it settles (backward Euler damps the unresolved spring mode)
  // between its rest position and the anchor, without oscillating away.
  EXPECT_LT(p[2], p0[2] - 1e-4);
  EXPECT_GT(p[2], p0[2] - 2.5e-3);
  EXPECT_LT(maxSpeed, 0.5);
  m.rigid().system.realize(m.state(), SimTK::Stage::Velocity);
  EXPECT_LT(hyoid.getBodyOriginVelocity(m.state()).norm(), 1e-3);
}

namespace {
// The template without point muscles (their passive forces store no potential energy) and
// without damping: a conservative tongue + jaw + hyoid.
core::LoadedModel conservativeModel() {
  core::LoadedModel L = templateModel();
  L.spec.muscles.clear();
  L.spec.exciters.clear();
  for (core::FeComponentSpec& c : L.spec.components) c.massDamping = c.stiffnessDamping = 0;
  return L;
}

// Starts the jaw opening at `rate` rad/s about the lateral axis with the attached nodes
// moving with it (the rest of the tongue at rest).
void kickJaw(model::CoupledModel& m, double rate) {
  m.initialize();
  const SimTK::MobilizedBody& jaw = m.rigid().body("mandible");
  jaw.setUToFitAngularVelocity(m.state(), Vec3(0, rate, 0));
  // A velocity the TMJ constraints allow (the trapezoidal rule would carry a violation
  // along forever: u_n+1 = 2 z / h - u_n).
  m.rigid().system.projectU(m.state(), 1e-12);
  m.rigid().system.realize(m.state(), SimTK::Stage::Velocity);
  fem::Vector v = fem::Vector::Zero(m.tongue().numDofs());
  for (const model::NodeAttachment& a : m.coupling().attachments()) {
    const Vec3 w = a.body.findStationVelocityInGround(m.state(), a.station);
    v.segment<3>(3 * a.node) = fem::Vec3(w[0], w[1], w[2]);
  }
  m.solver().setState(m.solver().positions(), v);
}
}  // namespace

TEST(CoupledModel, BackwardEulerIsFirstOrderOnTheCoupledSystem) {
  // Incisor position after 40 ms under gravity from a kicked start, with h, h/2, h/4:
  // the differences shrink by 2^p, p >= 0.9.
  const core::LoadedModel L = conservativeModel();
  auto run = [&](double h) {
    model::CoupledModel m(L);
    kickJaw(m, 2.0);
    const int n = static_cast<int>(std::lround(0.04 / h));
    for (int i = 0; i < n; ++i) m.step(h);
    const fem::Vector x = m.solver().positions();
    const Vec3 p = m.markerPosition("lower_incisor");
    fem::Vector out(x.size() + 3);
    out << x, p[0], p[1], p[2];
    return out;
  };
  const fem::Vector a = run(0.01), b = run(0.005), c = run(0.0025);
  const double e1 = (a - b).lpNorm<Eigen::Infinity>(), e2 = (b - c).lpNorm<Eigen::Infinity>();
  const double order = std::log2(e1 / e2);
  std::printf("coupled BE: |x_h - x_h/2| = %.3g m, |x_h/2 - x_h/4| = %.3g m, order %.2f\n", e1, e2, order);
  EXPECT_GT(e1, 1e-6);  // the motion resolves the step size at all
  EXPECT_GE(order, 0.9);
}

namespace {
// Relative energy error max |E - E0| / E0 over `seconds` of the conservative template (no
// gravity, damping or muscles; soft incompressibility: the hard mode's augmented-Lagrangian
// multipliers are updated to a volume tolerance, and that tolerance-limited pressure does
// work) with the trapezoidal rule at h = 10 ms, started by `kick`.
double trapezoidalEnergyError(bool energyConsistent, double seconds, const std::function<void(model::CoupledModel&)>& kick,
                              double* e0 = nullptr) {
  core::LoadedModel L = conservativeModel();
  for (core::FeComponentSpec& c : L.spec.components) c.material.incompressibility = "soft";
  model::CoupledOptions o;
  o.gravity = core::Vec3::Zero();
  o.solver.integrator = fem::Integrator::Trapezoidal;
  o.solver.energyConsistentTrapezoid = energyConsistent;
  model::CoupledModel m(L, o);
  kick(m);
  const double E0 = m.energy();
  double worst = 0;
  for (int i = 0; i < std::lround(seconds / 0.01); ++i) {
    m.step(0.01);
    worst = std::max(worst, std::abs(m.energy() - E0));
  }
  if (e0) *e0 = E0;
  return worst / E0;
}

// The tongue at rest on resting bodies, its free nodes given a vertical velocity that
// changes sign every 16 mm front to back (short waves: the stiff, nonlinear part of the
// tissue, where the passive fibres stretch).
void kickTongue(model::CoupledModel& m) {
  m.initialize();
  const fem::Vector& x = m.solver().positions();
  fem::Vector v = fem::Vector::Zero(x.size());
  std::set<int> attached;
  for (const model::NodeAttachment& a : m.coupling().attachments()) attached.insert(a.node);
  for (int k = 0; k < static_cast<int>(x.size() / 3); ++k)
    if (!attached.count(k)) v[3 * k + 2] = 0.05 * std::sin(200 * x[3 * k]);
  m.solver().setState(x, v);
}
}  // namespace

TEST(CoupledModel, TrapezoidalConservesTheCoupledEnergy) {
  // The check: undamped coupled energy within 1 % over 1 s. Two starts: the jaw
  // kicked open (0.5 rad/s) swinging against the tongue, and the tongue kicked in short
  // waves. The plain trapezoidal rule (the average of the end forces) gains the rule's
  // quadrature error of the stored energy every step: with the template's exponential
  // passive fibres it is positive, and the tongue's energy grows (+98 % in 0.3 s); the
  // discrete-gradient average (FeSolver's default for the trapezoidal rule) keeps it.
  double e0jaw = 0, e0tongue = 0;
  const double jaw = trapezoidalEnergyError(true, 1.0, [](model::CoupledModel& m) { kickJaw(m, 0.5); }, &e0jaw);
  const double tongue = trapezoidalEnergyError(true, 1.0, kickTongue, &e0tongue);
  const double plain = trapezoidalEnergyError(false, 0.3, kickTongue);
  std::printf("coupled trapezoidal, max |E - E0| / E0 over 1 s: jaw kick (E0 = %.3g J) %.3g, tongue kick (E0 = %.3g J) %.3g; "
              "the plain trapezoidal average on the tongue kick: %.3g over 0.3 s\n",
              e0jaw, jaw, e0tongue, tongue, plain);
  EXPECT_GT(e0jaw, 0);
  EXPECT_LT(jaw, 0.01);
  EXPECT_LT(tongue, 0.01);
  EXPECT_GT(plain, 0.05);  // the check sees the quadrature error when it is there
}

namespace {
// The end-of-step velocities in the order of the responses' rows: FE DOFs, then mobilities.
Eigen::VectorXd allVelocities(const model::CoupledModel& m) {
  Eigen::VectorXd v(m.numVelocities());
  v.head(m.tongue().numDofs()) = m.solver().velocities();
  for (int i = 0; i < m.state().getNU(); ++i) v[m.tongue().numDofs() + i] = m.state().getU()[i];
  return v;
}

// Column-wise relative difference between H from the factorised step system and finite
// differences of whole nonlinear steps rerun from the same state with one exciter raised.
std::map<std::string, double> responseErrors(const std::string& incompressibility) {
  core::LoadedModel L = templateModel();
  for (auto& c : L.spec.components) c.material.incompressibility = incompressibility;
  model::CoupledModel m(L);
  const auto a = activation(m, {{"GGP", 0.2}, {"SL", 0.1}, {"AT", 0.05}, {"AD", 0.05}});
  for (int i = 0; i < 2; ++i) m.step(0.01, a);
  const model::CoupledModel::Snapshot s0 = m.snapshot();
  m.step(0.01, a);
  const Eigen::MatrixXd H = m.excitationResponse();
  auto velocities = [&]() { return allVelocities(m); };
  const Eigen::VectorXd v0 = velocities();
  const double d = 0.002;
  std::map<std::string, double> out;
  for (const char* name : {"GGP", "HG", "SL", "AD", "AT"}) {
    const int k = m.exciters().index(name);
    m.restore(s0);
    std::vector<double> ak = a;
    ak[k] += d;
    m.step(0.01, ak);
    const Eigen::VectorXd fd = (velocities() - v0) / d;
    out[name] = (H.col(k) - fd).norm() / fd.norm();
    std::printf("%s incompressibility: H column %-4s |H| = %.4g, |FD| = %.4g, relative difference %.3g\n",
                incompressibility.c_str(), name, H.col(k).norm(), fd.norm(), out[name]);
    EXPECT_GT(fd.norm(), 1e-3) << name;
  }
  return out;
}
}  // namespace

TEST(CoupledModel, ExcitationResponseIsTheLinearisationOfTheStep) {
  // Soft incompressibility: H is the exact linearisation (differences are FD truncation).
  for (const auto& [name, err] : responseErrors("soft")) EXPECT_LT(err, 0.02) << name;
}

TEST(CoupledModel, ExcitationResponseWithHardIncompressibility) {
  // Hard incompressibility: the step's augmented-Lagrangian multiplier updates are not in
  // the linearisation, which holds them. With the old damping beta K(x_n) (whose pressure
  // term made it indefinite) tongue columns differed by 10-29 %; with the viscous damping
  // matrix they agree within ~1 % (measured 0.3-1.2 %, FD step 0.002 included).
  for (const auto& [name, err] : responseErrors("element")) EXPECT_LT(err, 0.025) << name;
}

TEST(CoupledModel, ExcitationResponseEqualsItsColumnByColumnDefinition) {
  // excitationResponse() takes each exciter's force change over its bundles' elements only and
  // solves for all exciters at once; here every column by its definition: the whole model's
  // force and the bodies' residual with the activation raised by d, one bordered solve each.
  model::CoupledModel m(templateModel());
  const auto a = activation(m, {{"GGP", 0.2}, {"SL", 0.1}, {"AT", 0.05}, {"AD", 0.05}, {"HG", 1.0}});
  for (int i = 0; i < 2; ++i) m.step(0.01, a);
  const Eigen::MatrixXd H = m.excitationResponse();  // leaves the relinearised system factorised
  const fem::Vector x = m.solver().positions();
  fem::Vector f0, f1;
  m.tongue().assemble(x, &f0, nullptr);
  Eigen::VectorXd r0, r1;
  m.coupling().residual(m.coupling().reactions(), m.coupling().multipliers(), &r0, nullptr);
  double worst = 0;
  for (int k = 0; k < static_cast<int>(m.exciters().size()); ++k) {
    std::vector<double> ak = a;
    const double d = a[k] + 1e-3 <= 1.0 ? 1e-3 : -1e-3;  // HG at its bound steps down
    ak[k] += d;
    m.exciters().apply(ak, &m.tongue(), &m.state(), m.muscles());
    m.tongue().assemble(x, &f1, nullptr);
    m.coupling().residual(m.coupling().reactions(), m.coupling().multipliers(), &r1, nullptr);
    m.exciters().apply(a, &m.tongue(), &m.state(), m.muscles());
    fem::Vector dx, dz;
    m.solver().solveLastSystem(-(f1 - f0) / d, -(r1 - r0) / d, &dx, &dz);
    Eigen::VectorXd col(H.rows());
    col << dx / 0.01, dz / 0.01;
    const double e = (H.col(k) - col).norm() / std::max(col.norm(), 1e-300);
    worst = std::max(worst, e);
    EXPECT_LT(e, 1e-7) << m.exciters().exciters()[k].name << ": |H| " << H.col(k).norm() << ", |definition| " << col.norm();
    EXPECT_GT(col.norm(), 0) << m.exciters().exciters()[k].name;
  }
  std::printf("H against its column-by-column definition, %zu exciters: worst relative difference %.3g\n", m.exciters().size(),
              worst);
}

TEST(CoupledModel, PalateContactKeepsTheTongueOutWhenOnAndReportsPenetrationWhenOff) {
  // The palate lowered 12.5 mm, its rim 0.73 mm into the dorsum (4 nodes beside it, in the
  // penalty's fade, src/model/contact.h): with contact on, the step pushes the tongue out
  // (no node deeper than 0.1 mm after 0.1 s); with it off, the penetration stays and is
  // reported by the same measure.
  core::LoadedModel L = templateModel();
  for (core::Vec3& v : L.surfaces.at("palate").vertices) v[2] -= 0.0125;
  // No gravity: without contact the tongue stays where it is.
  model::CoupledOptions on, offOpt;
  on.contact = true;
  on.gravity = offOpt.gravity = core::Vec3::Zero();
  model::CoupledModel mOn(L, on);
  const auto a = activation(mOn, {{"AT", 0.03}, {"SM", 0.03}});
  for (int i = 0; i < 10; ++i) mOn.step(0.01, a);
  const model::ContactReport r = mOn.contact()->measure(mOn.solver().positions());
  model::CoupledModel mOff(L, offOpt);
  for (int i = 0; i < 10; ++i) mOff.step(0.01, a);
  const model::ContactReport off = mOn.contact()->measure(mOff.solver().positions());
  const model::ContactReport start = mOn.contact()->measure(mOn.tongue().restPositions());
  std::printf("lowered palate: %d surface nodes, rest penetration %.2f mm at %d nodes; after 0.1 s on: %.4f mm at %d "
              "nodes (%.3g N), off: %.2f mm\n",
              static_cast<int>(mOn.contact()->surfaceNodes().size()), start.maxPenetration * 1e3, start.activeNodes,
              r.maxPenetration * 1e3, r.activeNodes, mOn.contact()->lastReport().totalForce, off.maxPenetration * 1e3);
  EXPECT_GT(mOn.contact()->surfaceNodes().size(), 300u);  // every boundary node of the hex tongue
  EXPECT_GT(start.maxPenetration, 3e-4);
  EXPECT_LT(r.maxPenetration, 1e-4);
  EXPECT_GT(off.maxPenetration, 3e-4);
}

TEST(CoupledModel, MuscleActivationDynamicsAdvanceWithTheStep) {
  // A user's point muscle with first-order activation dynamics (tau_act = 15 ms): under a
  // unit excitation from rest the activation after n steps is backward Euler's closed form
  // 1 - (1 + h / tau)^-n, and it decays with tau_deact once the excitation is removed.
  model::CoupledModel m(templateModel());
  muscles::MuscleParams p;
  p.name = "test";
  p.maxForce = 1.0;
  p.optLength = 0.03;
  p.maxLength = 0.05;
  p.activationDynamics = true;
  const core::BodySpec* hy = m.spec().body("hyoid");
  muscles::PointMuscle mu(m.rigid().forces,
                          {{m.rigid().matter.Ground(), Vec3(hy->com[0], hy->com[1], hy->com[2] - 0.03)},
                           {m.rigid().body("hyoid"), Vec3(0)}},
                          p);
  m.initialize();
  const double h = 0.01;
  mu.setActivation(m.state(), 1.0);
  for (int n = 1; n <= 4; ++n) {
    m.step(h);
    m.rigid().system.realize(m.state(), SimTK::Stage::Velocity);
    EXPECT_NEAR(mu.getActivation(m.state()), 1 - std::pow(1 + h / p.tauActivation, -n), 1e-6) << n;
  }
  const double a4 = mu.getActivation(m.state());
  mu.setActivation(m.state(), 0.0);
  m.step(h);
  EXPECT_NEAR(mu.getActivation(m.state()), a4 / (1 + h / p.tauDeactivation), 1e-6);
}


TEST(CoupledModel, GravityResponseIsTheLinearisationOfTheStep) {
  // The diagnosis's "gravity missing" signature: the end-of-step velocities' response to a
  // change of gravity along a direction, from the step's factorised system, against whole
  // steps rerun from the same state with gravity changed by 0.05 m/s^2 (soft
  // incompressibility: the linearisation is exact up to the FD's truncation).
  core::LoadedModel L = templateModel();
  for (auto& c : L.spec.components) c.material.incompressibility = "soft";
  model::CoupledModel m(L);
  const auto a = activation(m, {{"GGP", 0.2}, {"SL", 0.1}, {"AT", 0.05}});
  for (int i = 0; i < 2; ++i) m.step(0.01, a);
  const model::CoupledModel::Snapshot s0 = m.snapshot();
  m.step(0.01, a);
  auto velocities = [&]() { return allVelocities(m); };
  const Eigen::VectorXd v0 = velocities();
  const core::Vec3 g0 = m.gravity();
  for (const core::Vec3& dir : {core::Vec3(-1, 0, 0), core::Vec3(0, 0, -1)}) {
    const Eigen::VectorXd G = m.gravityResponse(dir);
    const double d = 0.05;
    m.restore(s0);
    m.setGravity(g0 + d * dir);
    m.step(0.01, a);
    const Eigen::VectorXd fd = (velocities() - v0) / d;
    m.setGravity(g0);
    m.restore(s0);
    m.step(0.01, a);  // back where the response was taken, for the next direction
    const double err = (G - fd).norm() / fd.norm();
    // The tongue's share and the bodies' share separately (the bodies feel gravity through
    // Simbody, the tongue through its mass matrix).
    const int nx = m.tongue().numDofs();
    const double errBodies = (G.tail(G.size() - nx) - fd.tail(fd.size() - nx)).norm() / fd.tail(fd.size() - nx).norm();
    std::printf("gravity response along (%g, %g, %g): |G| = %.4g s, |FD| = %.4g s, relative difference %.3g (bodies %.3g)\n",
                dir[0], dir[1], dir[2], G.norm(), fd.norm(), err, errBodies);
    EXPECT_GT(fd.norm(), 1e-4);
    EXPECT_LT(err, 0.01);
    EXPECT_LT(errBodies, 0.01);
  }
  EXPECT_THROW(m.gravityResponse(core::Vec3::Zero()), orosim::InputError);
}

TEST(CoupledModel, StiffnessResponseIsTheLinearisationOfTheStep) {
  // The diagnosis's "passive stiffness wrong" signature: the end-of-step velocities' response
  // to log(matrix stiffness scale), against whole steps rerun from the same state with the
  // scale 1 +- 1 % (central difference; soft incompressibility, where the linearisation is
  // exact up to the difference's truncation). With GGP on the tongue is deformed, so its
  // elastic force, and the response, are not zero.
  core::LoadedModel L = templateModel();
  for (auto& c : L.spec.components) c.material.incompressibility = "soft";
  model::CoupledModel m(L);
  const auto a = activation(m, {{"GGP", 0.3}, {"SL", 0.1}, {"AT", 0.05}});
  for (int i = 0; i < 3; ++i) m.step(0.01, a);
  const model::CoupledModel::Snapshot s0 = m.snapshot();
  m.step(0.01, a);
  const Eigen::VectorXd S = m.stiffnessResponse();
  const double d = 0.01;
  auto rerun = [&](double scale) {
    m.restore(s0);
    m.setMatrixScale(scale);
    m.step(0.01, a);
    m.setMatrixScale(1.0);
    return allVelocities(m);
  };
  const Eigen::VectorXd fd = (rerun(std::exp(d)) - rerun(std::exp(-d))) / (2 * d);
  const double err = (S - fd).norm() / fd.norm();
  std::printf("stiffness response: |S| = %.4g m/s, |FD| = %.4g m/s, relative difference %.3g\n", S.norm(), fd.norm(), err);
  EXPECT_GT(fd.norm(), 1e-4);
  EXPECT_LT(err, 0.01);
  EXPECT_THROW(m.setMatrixScale(0.0), orosim::InputError);
}
