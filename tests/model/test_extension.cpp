// The extension point of the coupled model: a user adds a body, a joint and muscles through
// the plain Simbody API (and orosim's PointMuscle) before initialize(), and the implicit
// tongue + jaw + hyoid step carries them. The example between the BEGIN/END markers is the
// one shown in docs/extending.md (a test below checks the two are identical).
#include <gtest/gtest.h>

#include "tests/model/model_test_util.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "src/core/error.h"
#include "src/core/model_loader.h"
#include "src/model/coupled_model.h"

// BEGIN docs/extending.md example
// A Hill-type point-to-point muscle written against the plain Simbody API. Tension (N)
//   F = Fmax (a fl(l) fv(ldot) + fp(l)) >= 0
// along the straight line between a station on the origin body and one on the insertion
// body; a (in [0, 1]) is a discrete variable of the State, set with setActivation().
class HillMuscle : public SimTK::Force::Custom::Implementation {
 public:
  HillMuscle(SimTK::GeneralForceSubsystem& forces, const SimTK::MobilizedBody& origin, const SimTK::Vec3& originStation,
             const SimTK::MobilizedBody& insertion, const SimTK::Vec3& insertionStation, double maxForce,
             double optLength, double maxSpeed)
      : forces_(forces), origin_(origin), insertion_(insertion), so_(originStation), si_(insertionStation),
        fmax_(maxForce), l0_(optLength), vmax_(maxSpeed) {}

  void setActivation(SimTK::State& s, double a) const {
    SimTK::Value<double>::updDowncast(forces_.updDiscreteVariable(s, activation_)) = std::clamp(a, 0.0, 1.0);
  }
  double activation(const SimTK::State& s) const {
    return SimTK::Value<double>::downcast(forces_.getDiscreteVariable(s, activation_));
  }
  // Tension at length l (m), lengthening speed ldot (m/s) and activation a.
  double tension(double l, double ldot, double a) const {
    const double lhat = l / l0_, x = (lhat - 1) / 0.45;
    const double fl = std::exp(-x * x);                              // active force-length
    const double fp = lhat > 1 ? 4 * (lhat - 1) * (lhat - 1) : 0.0;  // passive: 4 % Fmax at 1.1 l0
    const double v = ldot / (vmax_ * l0_);                           // in units of vmax
    const double fv = v < 0 ? std::max(0.0, (1 + v) / (1 - 4 * v))   // Hill, shortening
                            : 1 + 0.5 * v / (v + 0.1);               // lengthening, up to 1.5
    return std::max(0.0, fmax_ * (a * fl * fv + fp));
  }

  // Simbody calls these.
  void realizeTopology(SimTK::State& s) const override {
    activation_ = forces_.allocateDiscreteVariable(s, SimTK::Stage::Dynamics, new SimTK::Value<double>(0.0));
  }
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                 SimTK::Vector_<SimTK::Vec3>& /*particleForces*/, SimTK::Vector& /*mobilityForces*/) const override {
    const SimTK::Vec3 po = origin_.findStationLocationInGround(s, so_);
    const SimTK::Vec3 pi = insertion_.findStationLocationInGround(s, si_);
    const SimTK::Vec3 vo = origin_.findStationVelocityInGround(s, so_);
    const SimTK::Vec3 vi = insertion_.findStationVelocityInGround(s, si_);
    const SimTK::Vec3 e = (po - pi).normalize();  // from the insertion towards the origin
    const double F = tension((po - pi).norm(), -SimTK::dot(vi - vo, e), activation(s));
    insertion_.applyForceToBodyPoint(s, si_, F * e, bodyForces);
    origin_.applyForceToBodyPoint(s, so_, -F * e, bodyForces);
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }

 private:
  SimTK::GeneralForceSubsystem& forces_;
  SimTK::MobilizedBody origin_, insertion_;
  SimTK::Vec3 so_, si_;
  double fmax_, l0_, vmax_;
  mutable SimTK::DiscreteVariableIndex activation_;
};

// The larynx below the template's hyoid: the thyroid cartilage as a new free body held on
// the hyoid by a ball-joint constraint, a bilateral sternothyroid (HillMuscle, sternum to
// thyroid) and a bilateral thyrohyoid (orosim's PointMuscle, thyroid to hyoid).
struct Larynx {
  SimTK::MobilizedBody thyroid;
  SimTK::Vec3 pivotOnHyoid, pivotOnThyroid;         // the ball joint's stations (body frames)
  std::vector<const HillMuscle*> sternothyroid;     // L, R; owned by the force subsystem
  std::vector<orosim::muscles::PointMuscle> thyrohyoid;  // L, R
};

// Call after constructing the CoupledModel and before initialize(). SI units throughout;
// the template's frame: x anterior, y left, z up.
Larynx addLarynx(orosim::model::CoupledModel& m) {
  using SimTK::Vec3;
  orosim::bodies::RigidSystem& rs = m.rigid();
  SimTK::MobilizedBody& hyoid = rs.updBody("hyoid");
  // Every model body frame sits at its centre of mass, world-aligned in the rest posture.
  const orosim::core::Vec3 h = m.spec().body("hyoid")->com;
  const Vec3 H(h[0], h[1], h[2]);
  const Vec3 pivot = H + Vec3(0, 0, -0.012);  // thyrohyoid membrane, 12 mm below the hyoid
  const Vec3 T = H + Vec3(0, 0, -0.030);      // thyroid centre of mass, right below the pivot

  Larynx L;
  // (a) A new body on a new mobiliser: 20 g, the inertia of a 20 x 40 x 30 mm box, free in
  // space (6 mobilities, Euler angles like the model's bodies) ...
  const SimTK::Body::Rigid cartilage(SimTK::MassProperties(0.020, Vec3(0), SimTK::UnitInertia::brick(0.010, 0.020, 0.015)));
  SimTK::MobilizedBody::Free thyroid(rs.matter.Ground(), SimTK::Transform(T), cartilage, SimTK::Transform());
  L.thyroid = thyroid;
  // ... and a new joint as a constraint: a thyroid point stays on a hyoid point (3 holonomic
  // equations; the stations coincide in the rest posture, so the model starts assembled).
  L.pivotOnHyoid = pivot - H;
  L.pivotOnThyroid = pivot - T;
  SimTK::Constraint::Ball membrane(hyoid, L.pivotOnHyoid, thyroid, L.pivotOnThyroid);

  for (const double side : {1.0, -1.0}) {  // left, right
    const Vec3 lamina(0.008, 0.015 * side, -0.008);       // oblique line, in the thyroid frame
    const Vec3 sternum = T + Vec3(0.010, 0.015 * side, -0.070);  // manubrium, on Ground
    // (b) A new muscle through the plain Simbody API: 10 N, optimal at its rest length.
    auto* st = new HillMuscle(rs.forces, rs.matter.Ground(), sternum, thyroid, lamina, 10.0,
                              (sternum - (T + lamina)).norm(), 10.0);
    const SimTK::Force::Custom sternothyroid(rs.forces, st);  // the subsystem owns st
    L.sternothyroid.push_back(st);
    // The same kind of muscle with orosim's PointMuscle (Peck model, see point_muscle.h).
    const Vec3 greaterHorn(0.004, 0.015 * side, 0.0);  // in the hyoid frame
    orosim::muscles::MuscleParams p;
    p.name = side > 0 ? "thyrohyoid_L" : "thyrohyoid_R";
    p.maxForce = 5.0;
    p.optLength = ((H + greaterHorn) - (T + lamina)).norm();
    p.maxLength = 1.5 * p.optLength;
    L.thyrohyoid.emplace_back(rs.forces, std::vector<orosim::muscles::PathPoint>{{thyroid, lamina}, {hyoid, greaterHorn}}, p);
  }
  return L;
}
// END docs/extending.md example

using namespace orosim;
using SimTK::Vec3;

namespace {
using modeltest::templateModel;

Vec3 inGround(const SimTK::MobilizedBody& b, const SimTK::State& s, const Vec3& station) {
  const SimTK::Transform X = b.getBodyTransform(s);  // body frame in Ground
  return X.p() + X.R() * station;
}

struct Trial {
  Vec3 insertion;             // left sternothyroid insertion, world, m
  Vec3 sternum;               // left sternothyroid origin, world, m
  Vec3 insertion0;            // the same at rest
  Vec3 hyoid, hyoid0;         // hyoid origin at the end and at rest
  double thyrohyoidLength = 0, thyrohyoidLength0 = 0;  // left, geometric
  double maxBallGap = 0;      // max |hyoid pivot - thyroid pivot| over the steps, m
  double maxNodeGap = 0;      // max |FE node - its body station| over the steps, m
  double maxThyroidSpeed = 0;
  double maxStepConstraintError = 0;
  bool finite = true;
  int steps = 0, newtonIterations = 0;
  double seconds = 0;
};

// The template with the larynx, `steps` steps of h = 0.01 s with the user muscles at the
// given activations and the model's exciters off.
Trial run(double sternothyroid, double thyrohyoid, int steps) {
  model::CoupledModel m(templateModel());
  const Larynx L = addLarynx(m);
  m.initialize();
  for (const HillMuscle* st : L.sternothyroid) st->setActivation(m.state(), sternothyroid);
  for (const muscles::PointMuscle& th : L.thyrohyoid) th.setActivation(m.state(), thyrohyoid);

  const SimTK::MobilizedBody& hyoid = m.rigid().body("hyoid");
  const core::Vec3 h = m.spec().body("hyoid")->com;
  const Vec3 H(h[0], h[1], h[2]), T = H + Vec3(0, 0, -0.030);
  const Vec3 lamina(0.008, 0.015, -0.008), greaterHorn(0.004, 0.015, 0.0);
  Trial r;
  r.sternum = T + Vec3(0.010, 0.015, -0.070);
  m.rigid().system.realize(m.state(), SimTK::Stage::Position);
  r.insertion0 = inGround(L.thyroid, m.state(), lamina);
  r.hyoid0 = inGround(hyoid, m.state(), Vec3(0));
  r.thyrohyoidLength0 = (inGround(hyoid, m.state(), greaterHorn) - r.insertion0).norm();
  r.maxBallGap = (inGround(hyoid, m.state(), L.pivotOnHyoid) - inGround(L.thyroid, m.state(), L.pivotOnThyroid)).norm();

  for (int i = 0; i < steps; ++i) {
    const model::StepStats s = m.step(0.01);
    r.seconds += s.wallSeconds;
    r.newtonIterations += s.newtonIterations;
    r.maxStepConstraintError = std::max(r.maxStepConstraintError, s.constraintError);
    const SimTK::State& st = m.state();
    m.rigid().system.realize(st, SimTK::Stage::Velocity);
    r.maxBallGap = std::max(
        r.maxBallGap, (inGround(hyoid, st, L.pivotOnHyoid) - inGround(L.thyroid, st, L.pivotOnThyroid)).norm());
    for (const model::NodeAttachment& a : m.coupling().attachments()) {
      const Vec3 p = inGround(a.body, st, a.station);
      const fem::Vec3 x = m.solver().position(a.node);
      r.maxNodeGap = std::max(r.maxNodeGap, (x - fem::Vec3(p[0], p[1], p[2])).norm());
    }
    r.maxThyroidSpeed = std::max(r.maxThyroidSpeed, L.thyroid.getBodyOriginVelocity(st).norm());
    for (int k = 0; k < st.getNQ(); ++k) r.finite = r.finite && std::isfinite(st.getQ()[k]);
    for (int k = 0; k < st.getNU(); ++k) r.finite = r.finite && std::isfinite(st.getU()[k]);
    r.finite = r.finite && m.solver().positions().allFinite() && m.solver().velocities().allFinite();
    ++r.steps;
  }
  r.insertion = inGround(L.thyroid, m.state(), lamina);
  r.hyoid = inGround(hyoid, m.state(), Vec3(0));
  r.thyrohyoidLength = (inGround(hyoid, m.state(), greaterHorn) - r.insertion).norm();
  return r;
}

constexpr int kSteps = 8;

const Trial& passiveRun() {
  static const Trial r = run(0.0, 0.0, kSteps);
  return r;
}

void expectHealthy(const Trial& r, const char* what) {
  EXPECT_EQ(r.steps, kSteps) << what;
  EXPECT_TRUE(r.finite) << what;
  EXPECT_LT(r.maxBallGap, 1e-9) << what;   // the user's ball joint holds
  EXPECT_LT(r.maxNodeGap, 1e-9) << what;   // tongue nodes stay on the mandible and hyoid
  EXPECT_LT(r.maxStepConstraintError, 1e-9) << what;
  EXPECT_LT(r.maxThyroidSpeed, 1.0) << what;  // m/s: no blow-up
}
}  // namespace

TEST(Extension, LarynxWithoutActivationStaysAssembledAndStable) {
  const Trial& r = passiveRun();
  std::printf("larynx passive: %d steps (%d Newton iterations) in %.2f s, ball gap %.2e m, node gap %.2e m, thyroid speed <= %.3g m/s, "
              "hyoid moved (%.3g, %.3g, %.3g) mm\n",
              r.steps, r.newtonIterations, r.seconds, r.maxBallGap, r.maxNodeGap, r.maxThyroidSpeed, 1e3 * (r.hyoid - r.hyoid0)[0],
              1e3 * (r.hyoid - r.hyoid0)[1], 1e3 * (r.hyoid - r.hyoid0)[2]);
  expectHealthy(r, "passive");
}

TEST(Extension, SternothyroidPullsTheThyroidAlongItsLineOfAction) {
  const Trial& off = passiveRun();
  const Trial on = run(0.5, 0.0, kSteps);
  expectHealthy(on, "sternothyroid");
  // Line of action at rest: from the insertion on the thyroid towards the sternum.
  const Vec3 e = (on.sternum - on.insertion0).normalize();
  const Vec3 d = on.insertion - off.insertion;  // what the muscle changed
  const double along = SimTK::dot(d, e), across = (d - along * e).norm();
  std::printf("sternothyroid a = 0.5 (%d Newton iterations, %.2f s): insertion moved %.3g mm along its line of "
              "action, %.3g mm across; hyoid %.3g mm lower\n",
              on.newtonIterations, on.seconds, 1e3 * along, 1e3 * across, 1e3 * (off.hyoid[2] - on.hyoid[2]));
  EXPECT_GT(along, 5e-4);          // at least 0.5 mm towards the sternum
  EXPECT_GT(along, 2 * across);    // mostly along the line (within ~27 degrees)
  EXPECT_LT(on.hyoid[2], off.hyoid[2] - 1e-4);  // the thyroid drags the hyoid down through the joint
}

TEST(Extension, ThyrohyoidPointMuscleShortensItsPath) {
  const Trial& off = passiveRun();
  const Trial on = run(0.0, 0.1, kSteps);
  expectHealthy(on, "thyrohyoid");
  std::printf("thyrohyoid a = 0.1 (%d Newton iterations, %.2f s): length %.4g mm (rest %.4g, passive run %.4g)\n",
              on.newtonIterations, on.seconds, 1e3 * on.thyrohyoidLength,
              1e3 * on.thyrohyoidLength0, 1e3 * off.thyrohyoidLength);
  EXPECT_LT(on.thyrohyoidLength, off.thyrohyoidLength - 2e-4);  // at least 0.2 mm shorter
}

TEST(Extension, HillMuscleForceLawMatchesHandValues) {
  // The example's force law at points worked out by hand (Fmax 10 N, l0 50 mm, vmax 10 l0/s).
  SimTK::MultibodySystem sys;
  SimTK::SimbodyMatterSubsystem matter(sys);
  SimTK::GeneralForceSubsystem forces(sys);
  const HillMuscle mu(forces, matter.Ground(), Vec3(0), matter.Ground(), Vec3(0, 0, -0.05), 10.0, 0.05, 10.0);
  EXPECT_NEAR(mu.tension(0.05, 0, 1), 10.0, 1e-12);             // isometric at l0
  EXPECT_NEAR(mu.tension(0.05, 0, 0.5), 5.0, 1e-12);
  EXPECT_NEAR(mu.tension(0.04, 0, 0), 0.0, 1e-12);              // slack: no passive force
  EXPECT_NEAR(mu.tension(0.0725, 0, 0), 10 * 4 * 0.45 * 0.45, 1e-12);  // passive at 1.45 l0: 8.1 N
  EXPECT_NEAR(mu.tension(0.0725, 0, 1), 10 * (std::exp(-1.0) + 0.81), 1e-12);
  EXPECT_NEAR(mu.tension(0.05, -0.25, 1), 10.0 / 6, 1e-12);     // shortening at vmax/2: (1 - 1/2)/(1 + 2)
  EXPECT_NEAR(mu.tension(0.05, -0.5, 1), 0.0, 1e-12);           // at vmax
  EXPECT_NEAR(mu.tension(0.05, 0.05, 1), 12.5, 1e-12);          // lengthening at vmax/10: 1 + 0.5 * 0.5
}

TEST(Extension, NonHolonomicUserConstraintIsRejected) {
  model::CoupledModel m(templateModel());
  const Larynx L = addLarynx(m);
  SimTK::MobilizedBody thyroid = L.thyroid;
  SimTK::Constraint::ConstantSpeed spin(thyroid, SimTK::MobilizerUIndex(0), 0.0);  // a velocity-level constraint
  EXPECT_THROW(m.initialize(), InputError);
}

TEST(Extension, TheDocumentedExampleIsThisTestsCode) {
  auto slurp = [](const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const std::string src = slurp(std::string(OROSIM_SOURCE_DIR) + "/tests/model/test_extension.cpp");
  const std::string doc = slurp(std::string(OROSIM_SOURCE_DIR) + "/docs/extending.md");
  const std::string begin = "// BEGIN docs/extending.md example\n", end = "// END docs/extending.md example";
  const std::size_t b = src.find(begin), e = src.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  const std::string example = src.substr(b + begin.size(), e - b - begin.size());
  ASSERT_GT(example.size(), 1000u);
  EXPECT_NE(doc.find(example), std::string::npos) << "docs/extending.md does not show the example of this test verbatim";
}
