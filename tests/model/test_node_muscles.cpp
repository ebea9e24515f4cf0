// Point-to-point muscles that end on a tongue node (body-to-FE-node, issue 4): the model
// file's node ends, the monolithic step's linearisation with the muscle's cross-coupling
// between the node and the bodies, action and reaction, and the energy balance of the
// trapezoidal rule with the muscle's potential.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <set>
#include <fstream>

#include "src/core/element_shape.h"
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
  // A point 20 mm above the dorsum (neither on a node nor in the mesh), an index beyond the mesh, a node on the mandible's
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
  refused("far", [&](core::ModelSpec& s) { s.muscles.push_back(nodeMuscleSpec(s, above)); }, "nor inside its mesh");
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
  ASSERT_EQ(nm->ends()[0].weights.size(), 1u);
  const int node = nm->ends()[0].weights[0].first;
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
namespace {
// The term's tangent blocks and coupling rows against central differences of its own force,
// and the bodies' residual's derivative with respect to the end's nodes against the rows'
// transpose; returns the worst relative errors (K, rows, transpose).
std::array<double, 3> tangentErrors(const core::LoadedModel& L) {
  model::CoupledModel m(L);
  const auto a = activation(m, {{"HN", 0.4}, {"AD", 0.1}});
  for (int i = 0; i < 2; ++i) m.step(0.01, a);
  model::NodeMuscles& nm = *m.nodeMuscles();
  const auto& W = nm.ends()[0].weights;
  const int nx = m.tongue().numDofs(), nz = m.coupling().numUnknowns();
  fem::Vector x = m.solver().positions();
  // At a step's start (the trapezoidal rule's start-of-step force) the end moves with the
  // start velocity, not with the rule's end-of-step formula (which would give -v_n there).
  {
    const fem::Vector& v = m.solver().velocities();
    nm.beginStep(0.01, true, x, v);
    fem::Vector g = fem::Vector::Zero(nx);
    nm.add(x, g, nullptr);
    fem::Vec3 vEnd = fem::Vec3::Zero();
    for (const auto& [n, w] : W) vEnd += w * v.segment<3>(3 * n);
    const SimTK::Vec3 got = nm.ends()[0].point->velocity;
    EXPECT_GT(vEnd.norm(), 1e-6);
    EXPECT_LT((fem::Vec3(got[0], got[1], got[2]) - vEnd).norm(), 1e-12 * vEnd.norm());
  }
  // A trial configuration inside a step: the bodies at a small increment, the end moved.
  nm.beginStep(0.01, false, x, m.solver().velocities());
  m.coupling().beginStep(0.01, false);
  Eigen::VectorXd z = m.coupling().predictor() + Eigen::VectorXd::Constant(nz, 1e-4);
  m.coupling().setIncrement(z);
  for (const auto& [n, w] : W) x.segment<3>(3 * n) += fem::Vec3(0.3e-3, -0.2e-3, 0.5e-3);
  auto force = [&](const fem::Vector& xx) {
    fem::Vector f = fem::Vector::Zero(nx);
    nm.add(xx, f, nullptr);
    return f;
  };
  fem::SparseMatrix K = m.tongue().pattern();
  for (int k = 0; k < K.nonZeros(); ++k) K.valuePtr()[k] = 0;
  fem::Vector f0 = fem::Vector::Zero(nx);
  nm.add(x, f0, &K);
  std::vector<fem::CouplingRow> rows;
  nm.couplingDerivative(x, &rows);
  EXPECT_EQ(rows.size(), 3 * W.size());
  const double h = 1e-7;
  double errK = 0, scaleK = 0, errZ = 0, scaleZ = 0, errT = 0, scaleT = 0;
  for (const auto& [b, wb] : W)
    for (int j = 0; j < 3; ++j) {
      fem::Vector xp = x, xm = x;
      xp[3 * b + j] += h;
      xm[3 * b + j] -= h;
      const fem::Vector fd = (force(xp) - force(xm)) / (2 * h);
      for (const auto& [a2, wa] : W)
        for (int i = 0; i < 3; ++i) {
          errK = std::max(errK, std::abs(K.coeff(3 * a2 + i, 3 * b + j) - fd[3 * a2 + i]));
          scaleK = std::max(scaleK, std::abs(fd[3 * a2 + i]));
        }
    }
  for (int j = 0; j < nz; ++j) {
    Eigen::VectorXd zp = z, zm = z;
    zp[j] += h;
    zm[j] -= h;
    m.coupling().setIncrement(zp);
    const fem::Vector fp = force(x);
    m.coupling().setIncrement(zm);
    const fem::Vector fd = (fp - force(x)) / (2 * h);
    for (const fem::CouplingRow& r : rows) {
      errZ = std::max(errZ, std::abs(r.d[j] - fd[r.dof]));
      scaleZ = std::max(scaleZ, std::abs(fd[r.dof]));
    }
  }
  m.coupling().setIncrement(z);
  // The bodies' side: d r / d x (the muscle's Simbody force moves with the end) is the
  // transpose of the rows, as the bordered system assumes.
  const Eigen::VectorXd Rc = m.coupling().reactions(), lam = m.coupling().multipliers();
  for (const fem::CouplingRow& row : rows) {
    fem::Vector xp = x, xm = x;
    xp[row.dof] += h;
    xm[row.dof] -= h;
    Eigen::VectorXd rp, rm;
    force(xp);
    m.coupling().residual(Rc, lam, &rp, nullptr);
    force(xm);
    m.coupling().residual(Rc, lam, &rm, nullptr);
    const Eigen::VectorXd fd = (rp - rm) / (2 * h);
    for (int i = 0; i < nz; ++i) {
      errT = std::max(errT, std::abs(row.d[i] - fd[i]));
      scaleT = std::max(scaleT, std::abs(fd[i]));
    }
  }
  force(x);
  std::printf("end on %zu node(s): max |K - FD| %.3g of %.3g N/m; coupling rows %.3g of %.3g; bodies' residual per end "
              "position %.3g of %.3g\n",
              W.size(), errK, scaleK, errZ, scaleZ, errT, scaleT);
  EXPECT_GT(scaleK, 1e-3);
  EXPECT_GT(scaleZ, 1e-3);
  EXPECT_GT(scaleT, 1e-3);
  return {errK / scaleK, errZ / scaleZ, errT / scaleT};
}

// The centroid of an element next to `node` whose nodes are all free (for an embedded end).
core::Vec3 freeElementCentroid(const core::LoadedModel& L, int node) {
  const core::VolumeMesh& T = L.components.begin()->second;
  std::set<int> attached;
  for (const auto& [name, set] : T.nodeSets)
    if (name.rfind("attach_", 0) == 0) attached.insert(set.begin(), set.end());
  for (int e = 0; e < static_cast<int>(T.cells.size()); ++e) {
    const core::Cell& c = T.cells[e];
    bool has = false, free = true;
    for (int k = 0; k < c.size(); ++k) has = has || c.v[k] == node, free = free && !attached.count(c.v[k]);
    if (has && free) return core::cellCentroid(T, e);
  }
  ADD_FAILURE() << "no free element at node " << node;
  return T.nodes[node];
}
}  // namespace

TEST(NodeMuscles, TangentAndCouplingDerivativeMatchFiniteDifferences) {
  // The term's K blocks and coupling rows against central differences of its own force,
  // after two steps with HN and a jaw opener on, for an end on a node and an end embedded in
  // an element (its pull spread by the shape functions: K couples the element's nodes). The
  // muscle has no damping here: with damping the tangent leaves out the rank-one part
  // T_v u w' / l_1 (w the relative velocity across the line; not symmetric), which the
  // response test (damped) shows costs nothing measurable.
  const core::LoadedModel onNode = withNodeMuscle(1, 0.0);
  core::LoadedModel embedded = onNode;
  core::MuscleEndpoint& end = embedded.spec.muscles.back().insertion;
  end.point = freeElementCentroid(embedded, end.node);
  end.node = -1;
  for (const core::LoadedModel* L : std::array<const core::LoadedModel*, 2>{&onNode, &embedded})
    for (double e : tangentErrors(*L)) EXPECT_LT(e, 1e-4);
}

TEST(NodeMuscles, AnEmbeddedEndSpreadsItsPullOverItsElement) {
  // A muscle end inside an element: 8 nodes with the shape functions' weights (summing to 1),
  // the end where they put it, and H's column for the muscle within 1 % of rerun steps.
  core::LoadedModel L = withNodeMuscle(2, 0.1);
  core::MuscleEndpoint& end = L.spec.muscles.back().insertion;
  const core::Vec3 at = freeElementCentroid(L, end.node);
  end.point = at;
  end.node = -1;
  model::CoupledModel m(L);
  m.initialize();
  const auto& W = m.nodeMuscles()->ends()[0].weights;
  double sum = 0;
  core::Vec3 p = core::Vec3::Zero();
  for (const auto& [n, w] : W) sum += w, p += w * m.tongue().mesh().nodes[n];
  std::printf("embedded end: %zu nodes, weights sum %.15f, end %.3g mm from the point\n", W.size(), sum, (p - at).norm() * 1e3);
  EXPECT_GE(W.size(), 4u);
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_LT((p - at).norm(), 1e-9);
  const auto a = activation(m, {{"HN", 0.3}, {"GGP", 0.2}});
  for (int i = 0; i < 3; ++i) m.step(0.01, a);
  const model::CoupledModel::Snapshot s0 = m.snapshot();
  m.step(0.01, a);
  const Eigen::MatrixXd H = m.excitationResponse();
  const Eigen::VectorXd v0 = allVelocities(m);
  const int k = m.exciters().index("HN");
  m.restore(s0);
  std::vector<double> ak = a;
  ak[k] += 0.002;
  m.step(0.01, ak);
  const Eigen::VectorXd fd = (allVelocities(m) - v0) / 0.002;
  const double err = (H.col(k) - fd).norm() / fd.norm();
  std::printf("embedded end: H column HN |H| = %.4g, |FD| = %.4g, relative difference %.3g\n", H.col(k).norm(), fd.norm(), err);
  EXPECT_GT(fd.norm(), 1e-3);
  EXPECT_LT(err, 0.01);
}
