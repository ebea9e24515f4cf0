// Point-to-point muscles that end on a tongue node (body-to-FE-node, issue 4): the model
// file's node ends, the monolithic step's linearisation with the muscle's cross-coupling
// between the node and the bodies, action and reaction, and the energy balance of the
// trapezoidal rule with the muscle's potential.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "src/core/error.h"
#include "src/core/model_loader.h"
#include "src/model/coupled_model.h"
#include "src/model/node_muscles.h"
#include "tests/model/model_test_util.h"

using namespace orosim;
using SimTK::Vec3;

namespace {
using modeltest::activation;
using modeltest::templateModel;

constexpr double kMm = 1e-3;

// A free dorsum node of the template: the one nearest the middle of the dorsum, not attached.
int freeDorsumNode(const core::LoadedModel& L) {
  const core::VolumeMesh& T = L.components.begin()->second;
  std::set<int> attached;
  for (const auto& [name, set] : T.nodeSets)
    if (name.rfind("attach_", 0) == 0) attached.insert(set.begin(), set.end());
  const std::vector<int>& dorsum = T.nodeSets.at("dorsum");
  core::Vec3 mean = core::Vec3::Zero();
  for (int n : dorsum) mean += T.nodes[n];
  mean /= static_cast<double>(dorsum.size());
  int best = -1;
  for (int n : dorsum)
    if (!attached.count(n) && (best < 0 || (T.nodes[n] - mean).norm() < (T.nodes[best] - mean).norm())) best = n;
  return best;
}

// The template with one more muscle, "HN", from the hyoid's centre of mass to a free dorsum
// node (like a hyoglossus strand), and its exciter. Its optimal length is the rest length.
core::LoadedModel withNodeMuscle(double maxForce, double damping, const std::string& incompressibility = "soft") {
  core::LoadedModel L = templateModel();
  const std::string tongue = L.spec.components.front().name;
  for (auto& c : L.spec.components) c.material.incompressibility = incompressibility;
  const int node = freeDorsumNode(L);
  core::PointMuscleSpec m;
  m.name = "HN";
  m.origin.body = "hyoid";
  m.origin.point = L.spec.body("hyoid")->com;
  m.insertion.body = tongue;
  m.insertion.node = node;
  m.insertion.point = L.components.at(tongue).nodes[node];
  const double l0 = (m.insertion.point - m.origin.point).norm();
  m.maxForce = maxForce;
  m.optLength = l0;
  m.maxLength = 1.5 * l0;
  m.damping = damping;
  L.spec.muscles.push_back(m);
  L.spec.exciters.push_back({"HN", {"HN"}});
  return L;
}

Eigen::VectorXd allVelocities(const model::CoupledModel& m) {
  Eigen::VectorXd v(m.numVelocities());
  v.head(m.tongue().numDofs()) = m.solver().velocities();
  for (int i = 0; i < m.state().getNU(); ++i) v[m.tongue().numDofs() + i] = m.state().getU()[i];
  return v;
}

// The template's model file with every file reference absolute, plus `edit`, written to a
// temporary directory: loadModel reads it as a lab's file would be read.
std::string writeVariant(const std::string& name, const std::function<void(core::ModelSpec&)>& edit) {
  const std::string dir = std::string(OROSIM_SOURCE_DIR) + "/data/template/";
  core::ModelSpec s = core::readModelFile(dir + "model.json");
  auto abs = [&](core::FileRef& f) {
    if (!std::filesystem::path(f.file).is_absolute()) f.file = dir + f.file;
  };
  for (auto& c : s.components) abs(c.mesh);
  for (auto& b : s.bodies)
    if (b.surface) abs(*b.surface);
  for (auto& f : s.surfaces) abs(f.file);
  if (s.airway) abs(s.airway->surface), abs(s.airway->centreline);
  edit(s);
  const std::string out = (std::filesystem::temp_directory_path() / ("orosim_node_muscle_" + name + ".json")).string();
  core::writeModelFile(out, s);
  return out;
}

core::PointMuscleSpec nodeMuscleSpec(const core::ModelSpec& s, const core::Vec3& at) {
  core::PointMuscleSpec m;
  m.name = "HN";
  m.origin.body = "hyoid";
  m.origin.point = s.body("hyoid")->com;
  m.insertion.body = s.components.front().name;
  m.insertion.point = at;
  m.maxForce = 2;
  m.optLength = (at - m.origin.point).norm();
  m.maxLength = 1.5 * m.optLength;
  return m;
}
}  // namespace

TEST(NodeMuscles, ModelFileEndsOnANodeByPointOrIndexWithClearErrors) {
  const core::LoadedModel& T = templateModel();
  const int node = freeDorsumNode(T);
  const core::Vec3 p = T.components.begin()->second.nodes[node];
  // By point: 0.4 mm off the node is that node; the loader sets the point onto it.
  const std::string byPoint = writeVariant("point", [&](core::ModelSpec& s) {
    s.muscles.push_back(nodeMuscleSpec(s, p + core::Vec3(0.4e-3, 0, 0)));
  });
  const core::LoadedModel L = core::loadModel(byPoint);
  const core::PointMuscleSpec& m = L.spec.muscles.back();
  EXPECT_EQ(m.insertion.node, node);
  EXPECT_LT((m.insertion.point - p).norm(), 1e-12);
  // The written file names the node: it reads back the same.
  const std::string json = core::modelToJson(L.spec);
  EXPECT_NE(json.find("\"node\": " + std::to_string(node)), std::string::npos);
  // A point 3 mm from every node, an index beyond the mesh, a node on the mandible's
  // attachment, a node end on a body and both ends on the tongue: each refused, naming it.
  auto refused = [&](const std::string& name, const std::function<void(core::ModelSpec&)>& edit, const std::string& expect) {
    try {
      core::LoadedModel bad = core::loadModel(writeVariant(name, edit));
      model::CoupledModel cm(bad);
      ADD_FAILURE() << name << ": accepted";
    } catch (const InputError& e) {
      std::printf("%s: %s\n", name.c_str(), e.what());
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("HN"), std::string::npos) << e.what();
    }
  };
  const core::Vec3 above = p + core::Vec3(0, 0, 0.02);
  refused("far", [&](core::ModelSpec& s) { s.muscles.push_back(nodeMuscleSpec(s, above)); }, "from the nearest node");
  refused("range", [&](core::ModelSpec& s) {
    auto mu = nodeMuscleSpec(s, p);
    mu.insertion.node = 1000000;
    s.muscles.push_back(mu);
  }, "is not in the mesh");
  const int glued = T.components.begin()->second.nodeSets.at("attach_mandible").front();
  refused("attached", [&](core::ModelSpec& s) {
    auto mu = nodeMuscleSpec(s, p);
    mu.insertion.node = glued;
    s.muscles.push_back(mu);
  }, "must end on a free node");
  refused("body", [&](core::ModelSpec& s) {
    auto mu = nodeMuscleSpec(s, p);
    mu.insertion.body = "mandible";
    mu.insertion.node = 3;
    s.muscles.push_back(mu);
  }, "is for an end on an FE component");
  refused("both", [&](core::ModelSpec& s) {
    auto mu = nodeMuscleSpec(s, p);
    mu.origin = mu.insertion;
    s.muscles.push_back(mu);
  }, "both ends are on FE components");
}

TEST(NodeMuscles, PullTheNodeAndTheBodyTowardsEachOther) {
  // HN (2 N) at a = 0.5 for 0.2 s: the node comes down towards the hyoid and the hyoid goes
  // up towards the node, by at least 1 mm of their distance; the muscle's Simbody force on
  // the hyoid and the FE term's pull on the node are one tension along one line.
  model::CoupledModel m(withNodeMuscle(2, 0.1));
  m.initialize();
  model::CoupledModel ref(withNodeMuscle(2, 0.1));  // the same model with HN off
  ref.initialize();
  const model::NodeMuscles* nm = m.nodeMuscles();
  ASSERT_NE(nm, nullptr);
  ASSERT_EQ(nm->ends().size(), 1u);
  const int node = nm->ends()[0].node;
  const auto a = activation(m, {{"HN", 0.5}});
  const std::vector<double> off(a.size(), 0.0);
  for (int i = 0; i < 20; ++i) {
    m.step(0.01, a);
    ref.step(0.01, off);
  }
  const Vec3 hy = m.markerPosition("hyoid_body"), hyRef = ref.markerPosition("hyoid_body");
  const fem::Vec3 xn = m.solver().position(node), xnRef = ref.solver().position(node);
  const muscles::PointMuscle& mus = *m.muscles().back();
  ASSERT_EQ(mus.params().name, "HN");
  const Vec3 station = mus.path().front().body.findStationLocationInGround(m.state(), mus.path().front().station);
  const Vec3 stationRef = ref.muscles().back()->path().front().body.findStationLocationInGround(ref.state(), mus.path().front().station);
  const double dist = (Vec3(xn[0], xn[1], xn[2]) - station).norm();
  const double distRef = (Vec3(xnRef[0], xnRef[1], xnRef[2]) - stationRef).norm();
  const Vec3 u = (station - Vec3(xn[0], xn[1], xn[2])) / dist;  // node to hyoid
  const double nodeMove = SimTK::dot(Vec3(xn[0] - xnRef[0], xn[1] - xnRef[1], xn[2] - xnRef[2]), u);
  const double hyoidMove = -SimTK::dot(hy - hyRef, u);
  std::printf("HN a=0.5, 0.2 s: node-hyoid distance %.3f mm (off: %.3f mm); node moved %.3f mm towards the hyoid, hyoid %.3f mm "
              "towards the node; tension %.3f N (Simbody %.3f N)\n",
              dist / kMm, distRef / kMm, nodeMove / kMm, hyoidMove / kMm, nm->tensions()[0], mus.getTension(m.state()));
  EXPECT_GT(distRef - dist, 1 * kMm);
  EXPECT_GT(nodeMove, 0.2 * kMm);
  EXPECT_GT(hyoidMove, 0.05 * kMm);
  // One tension: the FE term's (at the converged step) and the Simbody muscle's on the same state.
  EXPECT_NEAR(nm->tensions()[0], mus.getTension(m.state()), 1e-9 * std::max(1.0, mus.getTension(m.state())));
  EXPECT_GT(nm->tensions()[0], 0.3);
  // Action and reaction: the muscle's own Simbody force on the hyoid (calcForceContribution,
  // nothing else applied) is -T u, the node's pull reversed along the same line.
  m.rigid().system.realize(m.state(), SimTK::Stage::Dynamics);
  SimTK::Vector_<SimTK::SpatialVec> bodyForces(m.rigid().matter.getNumBodies(), SimTK::SpatialVec(Vec3(0), Vec3(0)));
  SimTK::Vector_<Vec3> particles;
  SimTK::Vector mobility(m.state().getNU(), 0.0);
  mus.calcForceContribution(m.state(), bodyForces, particles, mobility);
  const SimTK::SpatialVec F = bodyForces[mus.path().front().body.getMobilizedBodyIndex()];
  const Vec3 expected = -nm->tensions()[0] * u;
  EXPECT_LT((F[1] - expected).norm(), 1e-9 * nm->tensions()[0]) << F[1] << " vs " << expected;
}

TEST(NodeMuscles, ExcitationResponseIsTheLinearisationOfTheStep) {
  // The muscle couples a free node to the hyoid inside the bordered step system (the cross
  // block -dg/dz and its transpose in the bodies' rows): H's column for HN, and for a tongue
  // and a jaw exciter beside it, against whole nonlinear steps rerun with the activation
  // raised (soft incompressibility, where H is the exact linearisation).
  model::CoupledModel m(withNodeMuscle(10, 0.1));
  const auto a = activation(m, {{"HN", 0.3}, {"GGP", 0.2}, {"AD", 0.05}});
  for (int i = 0; i < 3; ++i) m.step(0.01, a);
  const model::CoupledModel::Snapshot s0 = m.snapshot();
  m.step(0.01, a);
  const Eigen::MatrixXd H = m.excitationResponse();
  const Eigen::VectorXd v0 = allVelocities(m);
  const double d = 0.002;
  for (const char* name : {"HN", "GGP", "AD"}) {
    const int k = m.exciters().index(name);
    m.restore(s0);
    std::vector<double> ak = a;
    ak[k] += d;
    m.step(0.01, ak);
    const Eigen::VectorXd fd = (allVelocities(m) - v0) / d;
    const double err = (H.col(k) - fd).norm() / fd.norm();
    std::printf("with HN: H column %-3s |H| = %.4g, |FD| = %.4g, relative difference %.3g\n", name, H.col(k).norm(), fd.norm(), err);
    EXPECT_GT(fd.norm(), 1e-3) << name;
    EXPECT_LT(err, 0.02) << name;
  }
}

TEST(NodeMuscles, TrapezoidalRuleKeepsEnergyPlusTheMusclesPotential) {
  // No damping or gravity, HN held at a = 0.3 without damping: its tension depends on its
  // length only, so the bodies' and tongue's energy plus U(l) = integral of T from the rest
  // length is conserved. The step's energy correction must leave the muscle's force (whose
  // work the FE energy does not see) out: within 1 % of the energy exchanged over 0.5 s.
  core::LoadedModel L = withNodeMuscle(0.3, 0.0);
  const std::string hn = "HN";
  L.spec.muscles = {L.spec.muscles.back()};
  L.spec.exciters = {L.spec.exciters.back()};
  ASSERT_EQ(L.spec.muscles[0].name, hn);
  // Without the jaw muscles the mandible rests exactly on the bite's penalty wall, whose
  // kink at zero depth stalls Newton (the test is about the muscle): the bite is left out.
  const std::size_t joints = L.spec.joints.size();
  L.spec.joints.erase(std::remove_if(L.spec.joints.begin(), L.spec.joints.end(), [](const core::JointSpec& j) { return j.type == "bite"; }),
                      L.spec.joints.end());
  ASSERT_EQ(L.spec.joints.size() + 1, joints);
  for (auto& c : L.spec.components) c.massDamping = c.stiffnessDamping = 0;
  model::CoupledOptions o;
  o.gravity = core::Vec3::Zero();
  o.solver.integrator = fem::Integrator::Trapezoidal;
  model::CoupledModel m(L, o);
  m.initialize();
  const muscles::PointMuscle& mus = *m.muscles().back();
  const double act = 0.3;
  auto U = [&](double l) {  // Simpson's rule on 200 panels from the rest length
    const double l0 = mus.params().optLength;
    const int n = 200;
    double s = 0;
    for (int i = 0; i <= n; ++i) {
      const double li = l0 + (l - l0) * i / n;
      s += (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2)) * mus.tension(li, 0, act);
    }
    return s * (l - l0) / (3 * n);
  };
  const std::vector<double> a(m.exciters().size(), act);
  m.setActivations(a);
  m.rigid().system.realize(m.state(), SimTK::Stage::Position);
  const double E0 = m.energy() + U(mus.getLength(m.state()));
  double worst = 0, exchanged = 0;
  for (int i = 0; i < 25; ++i) {
    m.step(0.01, a);
    m.rigid().system.realize(m.state(), SimTK::Stage::Position);
    const double u = U(mus.getLength(m.state()));
    exchanged = std::max(exchanged, std::abs(u));
    worst = std::max(worst, std::abs(m.energy() + u - E0));
  }
  std::printf("trapezoidal with HN at a = %.1f: muscle potential up to %.4g J, max |E + U - E0| = %.3g J (%.3g of it)\n", act,
              exchanged, worst, worst / exchanged);
  EXPECT_GT(exchanged, 1e-5);
  EXPECT_LT(worst, 0.01 * exchanged);
}
TEST(NodeMuscles, TangentAndCouplingDerivativeMatchFiniteDifferences) {
  // The term's K block (d f / d x at the node) and its coupling rows (d f / dz) against
  // central differences of its own force, after two steps with HN and a jaw opener on. The
  // muscle has no damping here: with damping the tangent leaves out the rank-one part
  // T_v u w' / l_1 (w the relative velocity across the line; not symmetric), which the
  // response test (damped) shows costs nothing measurable.
  model::CoupledModel m(withNodeMuscle(1, 0.0));
  const auto a = activation(m, {{"HN", 0.4}, {"AD", 0.1}});
  for (int i = 0; i < 2; ++i) m.step(0.01, a);
  model::NodeMuscles& nm = *m.nodeMuscles();
  const int node = nm.ends()[0].node, nx = m.tongue().numDofs(), nz = m.coupling().numUnknowns();
  fem::Vector x = m.solver().positions();
  // A trial configuration inside a step: the bodies at a small increment, the node moved.
  nm.beginStep(0.01, false, x, m.solver().velocities());
  m.coupling().beginStep(0.01, false);
  Eigen::VectorXd z = m.coupling().predictor() + Eigen::VectorXd::Constant(nz, 1e-4);
  m.coupling().setIncrement(z);
  x.segment<3>(3 * node) += fem::Vec3(0.3e-3, -0.2e-3, 0.5e-3);
  auto force = [&](const fem::Vector& xx) {
    fem::Vector f = fem::Vector::Zero(nx);
    nm.add(xx, f, nullptr);
    return Eigen::Vector3d(f.segment<3>(3 * node));
  };
  fem::SparseMatrix K = m.tongue().pattern();
  K.setZero();
  for (int k = 0; k < K.nonZeros(); ++k) K.valuePtr()[k] = 0;
  fem::Vector f0 = fem::Vector::Zero(nx);
  nm.add(x, f0, &K);
  std::vector<fem::CouplingRow> rows;
  nm.couplingDerivative(x, &rows);
  ASSERT_EQ(rows.size(), 3u);
  const double h = 1e-7;
  double errK = 0, scaleK = 0, errZ = 0, scaleZ = 0;
  for (int j = 0; j < 3; ++j) {
    fem::Vector xp = x, xm = x;
    xp[3 * node + j] += h;
    xm[3 * node + j] -= h;
    const Eigen::Vector3d fd = (force(xp) - force(xm)) / (2 * h);
    for (int i = 0; i < 3; ++i) {
      errK = std::max(errK, std::abs(K.coeff(3 * node + i, 3 * node + j) - fd[i]));
      scaleK = std::max(scaleK, std::abs(fd[i]));
    }
  }
  for (int j = 0; j < nz; ++j) {
    Eigen::VectorXd zp = z, zm = z;
    zp[j] += h;
    zm[j] -= h;
    m.coupling().setIncrement(zp);
    const Eigen::Vector3d fp = force(x);
    m.coupling().setIncrement(zm);
    const Eigen::Vector3d fm = force(x);
    const Eigen::Vector3d fd = (fp - fm) / (2 * h);
    for (int i = 0; i < 3; ++i) {
      errZ = std::max(errZ, std::abs(rows[i].d[j] - fd[i]));
      scaleZ = std::max(scaleZ, std::abs(fd[i]));
    }
  }
  m.coupling().setIncrement(z);
  // The bodies' side: d r / d x_node (the muscle's Simbody force on the hyoid moves with the
  // node) is the transpose of the rows, as the bordered system assumes.
  double errT = 0, scaleT = 0;
  const Eigen::VectorXd Rc = m.coupling().reactions(), lam = m.coupling().multipliers();
  for (int j = 0; j < 3; ++j) {
    fem::Vector xp = x, xm = x;
    xp[3 * node + j] += h;
    xm[3 * node + j] -= h;
    Eigen::VectorXd rp, rm;
    force(xp);
    m.coupling().residual(Rc, lam, &rp, nullptr);
    force(xm);
    m.coupling().residual(Rc, lam, &rm, nullptr);
    const Eigen::VectorXd fd = (rp - rm) / (2 * h);
    for (int i = 0; i < nz; ++i) {
      errT = std::max(errT, std::abs(rows[j].d[i] - fd[i]));
      scaleT = std::max(scaleT, std::abs(fd[i]));
    }
  }
  force(x);
  std::printf("bodies' residual per node position: max |D' - FD| %.3g of %.3g\n", errT, scaleT);
  EXPECT_LT(errT, 1e-4 * scaleT);
  std::printf("node muscle tangent: max |K - FD| %.3g of %.3g N/m; coupling rows: max |D - FD| %.3g of %.3g N per unit z\n", errK,
              scaleK, errZ, scaleZ);
  EXPECT_GT(scaleK, 1e-3);
  EXPECT_GT(scaleZ, 1e-3);
  EXPECT_LT(errK, 1e-4 * scaleK);
  EXPECT_LT(errZ, 1e-4 * scaleZ);
}
