// The curved TMJ (bodies/curved_eminence.h): its velocity and acceleration errors are the
// time derivatives of its position error (central differences along a motion; Simbody's
// explicit integrators depend on them), and a protruding jaw keeps each condyle on its
// cylinder while the condylar path steepens beyond the plane's slope.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "bodies/rigid_system.h"
#include "muscles/model_muscles.h"
#include "src/core/error.h"
#include "src/template/generator.h"

using namespace orosim;
using namespace SimTK;

namespace {
core::ModelSpec curvedSpec(double radius) {
  core::ModelSpec spec = tmpl::generateTemplate(tmpl::TemplateParams{}).model;
  for (core::JointSpec& j : spec.joints)
    if (j.type == "tmj") {
      j.surface = "curved";
      j.eminenceRadius = radius;
    }
  return spec;
}

// Distance of a world point from the cylinder of a TMJ spec, minus its radius.
double cylinderError(const core::JointSpec& j, const Vec3& p) {
  const Vec3 n = bodies::toSimTK(j.eminenceNormal), y(0, 1, 0);
  const Vec3 axis = (y - dot(y, n) * n).normalize();
  const Vec3 d = p - (bodies::toSimTK(j.condyle) - j.eminenceRadius * n);
  return (d - dot(d, axis) * axis).norm() - j.eminenceRadius;
}
}  // namespace

TEST(CurvedTmj, VelocityAndAccelerationErrorsAreTheTimeDerivativesOfThePositionError) {
  const core::ModelSpec spec = curvedSpec(0.02);
  bodies::RigidSystem rs(spec);
  auto muscles = muscles::addModelMuscles(rs, spec);
  for (auto& m : muscles) (void)m;
  State s = rs.system.realizeTopology();
  ASSERT_EQ(rs.joints().size(), 2u);
  const Constraint& c = rs.joints()[0];
  // A configuration off the rest pose and off the constraint, and a velocity.
  Random::Uniform u(-1, 1);
  u.setSeed(7);
  const MobilizedBody& jaw = rs.body("mandible");
  jaw.setQToFitTransform(s, Transform(Rotation(0.15, UnitVec3(0.2, 1, 0.1)), bodies::toSimTK(spec.body("mandible")->com) + Vec3(0.003, 0.0005, -0.002)));
  jaw.setUToFitVelocity(s, SpatialVec(Vec3(0.4 * u.getValue(), 1.5, 0.3 * u.getValue()), Vec3(0.05, 0.01, -0.08)));
  rs.system.realize(s, Stage::Acceleration);
  const double perr = c.getPositionErrorsAsVector(s)[0], pverr = c.getVelocityErrorsAsVector(s)[0];
  const double paerr = c.getAccelerationErrorsAsVector(s)[0];
  const Vector qdot = s.getQDot(), udot = s.getUDot();
  const Vector q0 = s.getQ(), u0 = s.getU();
  auto at = [&](double eps, double& p, double& v) {
    State t = s;
    t.updQ() = q0 + eps * qdot;
    t.updU() = u0 + eps * udot;
    rs.system.realize(t, Stage::Velocity);
    p = c.getPositionErrorsAsVector(t)[0];
    v = c.getVelocityErrorsAsVector(t)[0];
  };
  const double eps = 1e-6;
  double pp, vp, pm, vm;
  at(eps, pp, vp);
  at(-eps, pm, vm);
  const double dp = (pp - pm) / (2 * eps), dv = (vp - vm) / (2 * eps);
  std::printf("curved TMJ at a general state: perr %.3e m, pverr %.6e vs d/dt perr %.6e; paerr %.6e vs d/dt pverr %.6e\n", perr, pverr,
              dp, paerr, dv);
  EXPECT_GT(std::abs(perr), 1e-4);  // really off the constraint
  EXPECT_NEAR(pverr, dp, 1e-7 * std::max(1.0, std::abs(pverr)));
  // Forward dynamics drives paerr to zero with this constraint's formula; the derivative of
  // pverr along the resulting motion must then vanish too (it would not if paerr were wrong).
  EXPECT_NEAR(paerr, dv, 1e-5 * std::max(1.0, std::abs(udot.norm())));
}

TEST(CurvedTmj, ProtrusionKeepsTheCondyleOnItsCylinderAndThePathSteepens) {
  const core::ModelSpec spec = curvedSpec(0.02);
  bodies::RigidSystem rs(spec);
  auto muscles = muscles::addModelMuscles(rs, spec);
  State s = rs.system.realizeTopology();
  for (auto& m : muscles) m->setActivation(s, m->params().name.rfind("IP_", 0) == 0 ? 0.3 : 0.0);
  rs.system.realize(s, Stage::Position);
  const core::JointSpec& tmj = spec.joints.at(0);
  const Vec3 st = rs.stationOf("mandible", tmj.condyle);
  const Vec3 c0 = rs.body("mandible").findStationLocationInGround(s, st);
  RungeKuttaMersonIntegrator integ(rs.system);
  integ.setAccuracy(1e-7);
  integ.setConstraintTolerance(1e-10);
  TimeStepper ts(rs.system, integ);
  ts.initialize(s);
  double maxErr = 0;
  for (int i = 1; i <= 15; ++i) {
    ts.stepTo(0.01 * i);
    maxErr = std::max(maxErr, std::abs(cylinderError(tmj, rs.body("mandible").findStationLocationInGround(ts.getState(), st))));
  }
  const Vec3 c = rs.body("mandible").findStationLocationInGround(ts.getState(), st);
  const Vec3 d = c - c0;
  const double slope = std::atan2(-d[2], d[0]) * 180 / M_PI;
  // On a circle of radius R, the chord from the tangent point at angle alpha over an arc
  // of angle theta is inclined alpha + theta / 2.
  const double chord = d.norm(), theta = 2 * std::asin(chord / (2 * tmj.eminenceRadius));
  std::printf("curved TMJ, IP = 0.3 for 0.15 s: condyle moved (%.3f, %.3f, %.3f) mm, chord slope %.2f deg (plane %.1f, circle "
              "predicts %.2f), max distance from the cylinder %.2e m\n",
              d[0] * 1e3, d[1] * 1e3, d[2] * 1e3, slope, tmj.eminenceAngleDeg, tmj.eminenceAngleDeg + theta * 90 / M_PI, maxErr);
  EXPECT_LT(maxErr, 1e-8);
  EXPECT_GT(d[0], 1e-3);                                   // forward
  EXPECT_GT(slope, tmj.eminenceAngleDeg + 1.0);            // steeper than the plane
  EXPECT_NEAR(slope, tmj.eminenceAngleDeg + theta * 90 / M_PI, 0.05);
}

TEST(CurvedTmj, BadCurvedJointsAreRejected) {
  core::ModelSpec spec = curvedSpec(0.02);
  spec.joints[0].unilateral = true;
  EXPECT_THROW(bodies::RigidSystem rs(spec), InputError);
}
