// FE element kernels: consistent tangents against finite differences for every element type,
// material and incompressibility mode; the patch test; homogeneous uniaxial stretch against
// the analytic Mooney-Rivlin stress; hard incompressibility holding element volumes.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "fem/embedded_point.h"
#include "fem_test_util.h"
#include "src/core/element_shape.h"
#include "src/core/error.h"

using namespace orosim;
using namespace orosim::fem;
using namespace orosim::fem::testing;
using core::CellType;

namespace {

struct Case {
  const char* name;
  std::function<std::unique_ptr<Material>()> material;
  Incompressibility inc;
  Integration integ;
};

std::vector<Case> cases() {
  return {
      {"linear/none", [] { return std::make_unique<LinearElastic>(3000.0, 0.3); }, Incompressibility::None, Integration::Full},
      {"neo-hookean/none", [] { return std::make_unique<NeoHookean>(1000.0, 20000.0); }, Incompressibility::None, Integration::Full},
      {"neo-hookean/selective", [] { return std::make_unique<NeoHookean>(1000.0, 20000.0); }, Incompressibility::None,
       Integration::SelectiveReduced},
      {"mooney-rivlin/none", [] { return mooneyRivlin(); }, Incompressibility::None, Integration::Full},
      {"mooney-rivlin/soft", [] { return mooneyRivlin(); }, Incompressibility::Soft, Integration::Full},
      {"mooney-rivlin/hard", [] { return mooneyRivlin(); }, Incompressibility::Hard, Integration::Full},
  };
}

Vector randomConfiguration(const FeModel& m, double amp, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Vector x = m.restPositions();
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F << 1.1, 0.15, -0.05, 0.05, 0.92, 0.1, -0.08, 0.04, 1.05;
  for (int n = 0; n < m.numNodes(); ++n) x.segment<3>(3 * n) = F * x.segment<3>(3 * n) + amp * Vec3(u(rng), u(rng), u(rng));
  return x;
}

// One bundle over every element, all with the same oblique fibre.
void addUniformBundle(FeModel& m) {
  FeBundle b;
  b.name = "fibres";
  for (int e = 0; e < static_cast<int>(m.mesh().cells.size()); ++e) {
    b.elements.push_back(e);
    b.fibres.push_back(Vec3(1, 0.3, 0.2).normalized());
  }
  m.addBundle(b);
}

}  // namespace

TEST(FeTangent, MatchesFiniteDifferencesForEveryElementAndMaterial) {
  for (CellType t : {CellType::Hex8, CellType::Tet4, CellType::Wedge6, CellType::Pyramid5})
    for (const Case& c : cases()) {
      FeSettings s;
      s.incompressibility = c.inc;
      s.integration = c.integ;
      s.bulkModulus = 30000.0;
      core::VolumeMesh mesh = block(1, 1, 1, Vec3(0.01, 0.012, 0.009), t);
      mesh.nodes[0] += Vec3(0.001, -0.0005, 0.0007);  // distorted
      FeModel m(mesh, c.material(), std::make_unique<BlemkerMuscle>(), s);
      addUniformBundle(m);
      m.setActivation(0, 0.6);
      if (c.inc == Incompressibility::Hard) m.setPressureMultipliers(std::vector<double>(mesh.cells.size(), 250.0));
      const Vector x = randomConfiguration(m, 4e-4, 7);
      Vector f;
      SparseMatrix K;
      m.assemble(x, &f, &K);
      const Eigen::MatrixXd Kd = Eigen::MatrixXd(K);
      Eigen::MatrixXd Kfd(m.numDofs(), m.numDofs());
      const double h = 1e-8;
      for (int j = 0; j < m.numDofs(); ++j) {
        Vector xp = x, xm = x, fp, fm;
        xp[j] += h;
        xm[j] -= h;
        m.assemble(xp, &fp, nullptr);
        m.assemble(xm, &fm, nullptr);
        Kfd.col(j) = (fp - fm) / (2 * h);
      }
      const double rel = (Kd - Kfd).norm() / Kd.norm();
      EXPECT_LT(rel, 1e-6) << core::cellTypeName(t) << " " << c.name;
      // Internal force is the gradient of the stored energy (finite differences again).
      double maxErr = 0, fmax = f.lpNorm<Eigen::Infinity>();
      for (int j = 0; j < m.numDofs(); j += 5) {
        Vector xp = x, xm = x;
        xp[j] += 1e-7;
        xm[j] -= 1e-7;
        const double g = (m.assemble(xp, nullptr, nullptr) - m.assemble(xm, nullptr, nullptr)) / 2e-7;
        maxErr = std::max(maxErr, std::abs(g - f[j]));
      }
      EXPECT_LT(maxErr / fmax, 1e-6) << core::cellTypeName(t) << " " << c.name;
    }
}

TEST(FePatch, HomogeneousDeformationIsReproducedExactlyOnDistortedMeshes) {
  Eigen::Matrix3d F;
  F << 1.12, 0.07, 0.0, -0.03, 0.95, 0.05, 0.02, 0.0, 1.0;
  for (CellType t : {CellType::Hex8, CellType::Tet4, CellType::Wedge6})
    for (const Case& c : cases()) {
      if (c.inc == Incompressibility::Hard) continue;  // F is not isochoric
      core::VolumeMesh mesh = block(3, 3, 3, Vec3(0.03, 0.03, 0.03), t);
      // Distort the interior nodes.
      std::mt19937 rng(3);
      std::uniform_real_distribution<double> u(-1, 1);
      const std::vector<int> inner = nodesWhere(mesh, [](const Vec3& p) {
        return p.minCoeff() > 1e-9 && p.maxCoeff() < 0.03 - 1e-9;
      });
      for (int n : inner) mesh.nodes[n] += 0.002 * Vec3(u(rng), u(rng), u(rng));
      FeSettings s;
      s.incompressibility = c.inc;
      s.integration = c.integ;
      s.bulkModulus = 30000;
      FeModel m(mesh, c.material(), nullptr, s);
      FeSolver solver(m);
      const std::vector<int> boundary = nodesWhere(mesh, [](const Vec3& p) {
        return p.minCoeff() < 1e-9 || p.maxCoeff() > 0.03 - 1e-9;
      });
      solver.prescribeNodes(boundary);
      std::vector<Vec3> target;
      for (int n : boundary) target.push_back(F * mesh.nodes[n]);
      solver.setPrescribedPositions(boundary, target);
      solver.solveStatic();
      double err = 0;
      for (int n : inner) err = std::max(err, (solver.position(n) - F * mesh.nodes[n]).norm());
      EXPECT_LT(err, 1e-10) << core::cellTypeName(t) << " " << c.name;  // 3e-9 of the block size
    }
}

namespace {
// Unit cube of n^3 hexes stretched to lambda along x with symmetry planes x=0, y=0, z=0 and
// traction-free lateral faces; returns the axial force on the x = L face.
struct Uniaxial {
  double force, area0, maxVolumeError, lateralStretch;
};
Uniaxial uniaxial(double lambda, Incompressibility inc, int n = 2) {
  const double L = 0.01;
  core::VolumeMesh mesh = block(n, n, n, Vec3(L, L, L));
  FeSettings s;
  s.incompressibility = inc;
  s.volumeTolerance = 1e-6;
  FeModel m(mesh, mooneyRivlin(), nullptr, s);
  FeSolver solver(m);
  std::vector<int> sym, pulled;
  for (int k = 0; k < m.numNodes(); ++k) {
    const Vec3& p = mesh.nodes[k];
    for (int a = 0; a < 3; ++a)
      if (p[a] < 1e-12) sym.push_back(3 * k + a);
    if (p[0] > L - 1e-12) pulled.push_back(3 * k);
  }
  solver.fixDofs(sym);
  solver.fixDofs(pulled);
  // Ramp the stretch in a few static increments.
  const int steps = 6;
  for (int i = 1; i <= steps; ++i) {
    solver.setPrescribedDofs(pulled, std::vector<double>(pulled.size(), L * (1 + (lambda - 1) * i / steps)));
    solver.solveStatic();
  }
  Uniaxial u{0, L * L, 0, 0};
  const Vector r = solver.reactionForces();
  for (std::size_t k = 0; k < solver.constrainedDofs().size(); ++k) {
    const int d = solver.constrainedDofs()[k];
    if (d % 3 == 0 && mesh.nodes[d / 3][0] > L - 1e-12) u.force += r[k];
  }
  for (double j : m.volumeRatios(solver.positions())) u.maxVolumeError = std::max(u.maxVolumeError, std::abs(j - 1));
  const int corner = nodesWhere(mesh, [&](const Vec3& p) { return (p - Vec3(L, L, L)).norm() < 1e-12; })[0];
  u.lateralStretch = solver.position(corner)[1] / L;
  return u;
}
}  // namespace

TEST(FeUniaxial, IncompressibleMooneyRivlinMatchesTheAnalyticCauchyStress) {
  const double C10 = 1037, C20 = 486;
  for (double lambda : {1.3, 0.85}) {
    const Uniaxial u = uniaxial(lambda, Incompressibility::Hard);
    const double I1 = lambda * lambda + 2 / lambda;
    const double W1 = C10 + 2 * C20 * (I1 - 3);
    const double sigma = 2 * (lambda * lambda - 1 / lambda) * W1;  // Cauchy, incompressible
    const double cauchyFE = u.force / (u.area0 / lambda);            // current area A0 / lambda
    EXPECT_NEAR(cauchyFE / sigma, 1.0, 5e-3) << "lambda " << lambda;
    EXPECT_NEAR(u.lateralStretch, 1 / std::sqrt(lambda), 1e-4);
  }
}

TEST(FeIncompressibility, HardConstraintHoldsElementVolumesAtThirtyPercentStretch) {
  const Uniaxial hard = uniaxial(1.3, Incompressibility::Hard, 3);
  EXPECT_LT(hard.maxVolumeError, 1e-3);
  // The soft bulk term alone (K = 100 C10) lets the volume drift by more.
  const Uniaxial soft = uniaxial(1.3, Incompressibility::Soft, 3);
  EXPECT_GT(soft.maxVolumeError, hard.maxVolumeError);
}

TEST(FeEmbeddedPoint, LocatesAndInterpolates) {
  core::VolumeMesh mesh = block(2, 2, 2, Vec3(0.02, 0.02, 0.02));
  const Vec3 X(0.013, 0.004, 0.017);
  const EmbeddedPoint p = EmbeddedPoint::atReferencePosition(mesh, X);
  Vector x(3 * mesh.nodes.size());
  Eigen::Matrix3d F;
  F << 1.1, 0.2, 0, 0, 0.9, 0.1, 0.05, 0, 1.2;
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n) x.segment<3>(3 * n) = F * mesh.nodes[n] + Vec3(1, 2, 3);
  EXPECT_LT((p.position(x) - (F * X + Vec3(1, 2, 3))).norm(), 1e-14);
  double wsum = 0;
  for (const auto& [n, w] : p.weights()) wsum += w;
  EXPECT_NEAR(wsum, 1.0, 1e-14);
  EXPECT_THROW(EmbeddedPoint::atReferencePosition(mesh, Vec3(0.05, 0, 0)), InputError);
}

TEST(FeFailure, InversionIsRetriedThenReportedWithTheElementAndStateIsKept) {
  // Prescribe the top face of one hex through its bottom face: no step size can avoid the
  // inversion, so the solver must halve the step, then name the element.
  core::VolumeMesh mesh = block(1, 1, 1, Vec3(0.01, 0.01, 0.01));
  FeSettings s;
  s.incompressibility = Incompressibility::None;
  FeModel m(mesh, std::make_unique<NeoHookean>(1000.0, 1e4), nullptr, s);
  FeSolver solver(m);
  const std::vector<int> bottom = nodesWhere(mesh, [](const Vec3& p) { return p[2] < 1e-12; });
  const std::vector<int> top = nodesWhere(mesh, [](const Vec3& p) { return p[2] > 1e-12; });
  solver.fixNodes(bottom);
  solver.prescribeNodes(top);
  std::vector<Vec3> target;
  for (int n : top) target.push_back(mesh.nodes[n] - Vec3(0, 0, 0.015));
  solver.setPrescribedPositions(top, target);
  const Vector before = solver.positions();
  try {
    solver.step(0.01);
    FAIL() << "expected a NumericalError";
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("element 0 inverted"), std::string::npos) << what;
    EXPECT_NE(what.find("step reduced to"), std::string::npos) << what;
  }
  EXPECT_EQ((solver.positions() - before).norm(), 0.0);  // the failed step left the state as it was
  // The static solve too: load stepping cannot avoid the inversion either.
  try {
    solver.solveStatic();
    FAIL() << "expected a NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("inverted element 0"), std::string::npos) << e.what();
  }
  EXPECT_EQ((solver.positions() - before).norm(), 0.0);
}

TEST(FeCoupling, ReactionDerivativesFromTheStepMatrixMatchFiniteDifferences) {
  // A block held at its base and pulled at its top face: the sensitivity of the reactions to
  // a prescribed DOF, from the exposed matrices (Schur complement A_cc - A_cf A_ff^-1 A_fc),
  // equals finite differences of re-solved static equilibria.
  core::VolumeMesh mesh = block(2, 2, 2, Vec3(0.01, 0.01, 0.01));
  FeSettings s;
  s.incompressibility = Incompressibility::Soft;
  s.bulkModulus = 2e4;
  FeModel m(mesh, mooneyRivlin(), nullptr, s);
  FeSolver solver(m);
  solver.fixNodes(nodesWhere(mesh, [](const Vec3& p) { return p[2] < 1e-12; }));
  const std::vector<int> top = nodesWhere(mesh, [](const Vec3& p) { return p[2] > 0.01 - 1e-12; });
  solver.prescribeNodes(top);
  std::vector<Vec3> pos;
  for (int n : top) pos.push_back(mesh.nodes[n] + Vec3(0.0005, 0, 0.002));
  solver.setPrescribedPositions(top, pos);
  solver.solveStatic();
  const Vector r0 = solver.reactionForces();
  const auto& cd = solver.constrainedDofs();
  const auto& fd = solver.freeDofs();
  const int probe = 3 * top[2] + 2;  // z of one top node
  const int pc = static_cast<int>(std::find(cd.begin(), cd.end(), probe) - cd.begin());
  // Analytic: column `probe` of the Schur complement.
  const Eigen::MatrixXd A = Eigen::MatrixXd(solver.fullSystemMatrix());
  Vector afc(fd.size());
  for (std::size_t i = 0; i < fd.size(); ++i) afc[i] = A(fd[i], probe);
  const Vector y = solver.solveWithSystem(afc);
  Vector dr(cd.size());
  for (std::size_t k = 0; k < cd.size(); ++k) {
    double acf_y = 0;
    for (std::size_t i = 0; i < fd.size(); ++i) acf_y += A(cd[k], fd[i]) * y[i];
    dr[k] = A(cd[k], probe) - acf_y;
  }
  // Finite difference.
  const double h = 1e-8;
  pos[2][2] += h;
  solver.setPrescribedPositions(top, pos);
  solver.solveStatic();
  const Vector r1 = solver.reactionForces();
  const Vector drFd = (r1 - r0) / h;
  EXPECT_LT((dr - drFd).norm() / dr.norm(), 1e-5) << "probe DOF " << probe << " (" << pc << ")";
}

// The stiffness-damping matrix D(x) (FeModel::assembleViscous): at rest it equals the elastic
// tangent K of the matrix material (the Rayleigh beta K it replaces); at a deformed, strongly
// activated state, where K has negative eigenvalues (active fibre stress), D stays positive
// semi-definite; it gives no force for rigid velocities; and it is objective (rotating the
// configuration by R gives R D R^T).
TEST(FeViscousDamping, EqualsTheRestTangentStaysSemiDefiniteIgnoresRigidMotionAndIsObjective) {
  for (CellType t : {CellType::Hex8, CellType::Tet4, CellType::Wedge6, CellType::Pyramid5})
    for (const Case& c : cases()) {
      if (std::string(c.name).rfind("linear", 0) == 0) continue;  // small-strain material: no objectivity
      FeSettings s;
      s.incompressibility = c.inc;
      s.integration = c.integ;
      s.bulkModulus = 30000.0;
      core::VolumeMesh mesh = block(2, 1, 1, Vec3(0.02, 0.012, 0.009), t);
      mesh.nodes[0] += Vec3(0.001, -0.0005, 0.0007);
      FeModel m(mesh, c.material(), std::make_unique<BlemkerMuscle>(), s);
      addUniformBundle(m);
      const std::string what = std::string(core::cellTypeName(t)) + " " + c.name;
      // 1. At rest: D = K of the matrix material (a model without fibres: the Blemker passive
      // fibre tangent jumps at stretch 1, where round-off decides the side).
      const FeModel plain(mesh, c.material(), nullptr, s);
      const Vector x0 = m.restPositions();
      SparseMatrix K, D;
      Vector f;
      plain.assemble(x0, &f, &K);
      plain.assembleViscous(x0, &D);
      const Eigen::MatrixXd Kd(K), Dd(D);
      EXPECT_LT((Dd - Kd).norm(), 1e-10 * Kd.norm()) << what;
      // 2. Deformed and strongly active: K indefinite (checked), D semi-definite.
      m.setActivation(0, 1.0);
      const Vector x = randomConfiguration(m, 1.5e-3, 11);
      m.assemble(x, &f, &K);
      m.assembleViscous(x, &D);
      const Eigen::MatrixXd Dx(D);
      EXPECT_LT((Dx - Dx.transpose()).norm(), 1e-12 * Dx.norm()) << what;
      const Eigen::MatrixXd Kx(K);
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ed(Dx), ek(Kx);
      if (t == CellType::Hex8) EXPECT_LT(ek.eigenvalues().minCoeff(), 0.0) << what << ": the case should make K indefinite";
      EXPECT_GT(ed.eigenvalues().minCoeff(), -1e-10 * ed.eigenvalues().maxCoeff()) << what;
      // 3. Rigid velocities (translation + rotation about a point) give no damping force.
      const Vec3 w(0.3, -1.1, 0.7), u(0.02, 0.05, -0.01), p(0.004, 0.002, 0.001);
      Vector vr(m.numDofs());
      for (int n = 0; n < m.numNodes(); ++n) vr.segment<3>(3 * n) = u + w.cross(Vec3(x.segment<3>(3 * n)) - p);
      EXPECT_LT((Dx * vr).norm(), 1e-10 * Dx.norm() * vr.norm()) << what;
      // 4. Objectivity.
      const Eigen::Matrix3d R = Eigen::AngleAxisd(0.8, Vec3(0.2, 1.0, -0.4).normalized()).toRotationMatrix();
      Vector xr(m.numDofs());
      Eigen::MatrixXd Rb = Eigen::MatrixXd::Zero(m.numDofs(), m.numDofs());
      for (int n = 0; n < m.numNodes(); ++n) {
        xr.segment<3>(3 * n) = R * x.segment<3>(3 * n);
        Rb.block<3, 3>(3 * n, 3 * n) = R;
      }
      SparseMatrix Dr;
      m.assembleViscous(xr, &Dr);
      EXPECT_LT((Eigen::MatrixXd(Dr) - Rb * Dx * Rb.transpose()).norm(), 1e-10 * Dx.norm()) << what;
      if (t == CellType::Hex8 && c.inc == Incompressibility::Hard)
        std::printf("%s: smallest eigenvalue of K %.4g, of D %.4g (largest of D %.4g)\n", what.c_str(), ek.eigenvalues().minCoeff(),
                    ed.eigenvalues().minCoeff(), ed.eigenvalues().maxCoeff());
    }
}

TEST(FeAssembly, ElementSubsetsAddUpToTheWholeForceAndCarryTheActivationChange) {
  // assembleElements over every element is assemble()'s force; over a bundle's elements, its
  // change with that bundle's activation is the whole force's change (the other elements'
  // contributions do not depend on it).
  FeSettings st;
  st.incompressibility = Incompressibility::Hard;
  auto m = std::make_unique<FeModel>(block(4, 2, 1, Vec3(0.04, 0.02, 0.01)), mooneyRivlin(), std::make_unique<BlemkerMuscle>(), st);
  FeBundle b;
  b.name = "half";
  for (int e = 0; e < static_cast<int>(m->mesh().cells.size()); e += 2) {
    b.elements.push_back(e);
    b.fibres.push_back(Vec3(1, 0.2, 0).normalized());
  }
  m->addBundle(b);
  m->setActivation(0, 0.3);
  const Vector x = randomConfiguration(*m, 4e-4, 7);
  std::vector<int> all(m->mesh().cells.size());
  for (std::size_t e = 0; e < all.size(); ++e) all[e] = static_cast<int>(e);
  Vector f, fs;
  m->assemble(x, &f, nullptr);
  m->assembleElements(x, all, &fs);
  EXPECT_LE((f - fs).norm(), 1e-13 * f.norm());
  Vector g0, g1, h0, h1;
  m->assembleElements(x, b.elements, &h0);
  m->setActivation(0, 0.7);
  m->assemble(x, &g1, nullptr);
  m->assembleElements(x, b.elements, &h1);
  const Vector whole = g1 - f, part = h1 - h0;
  std::printf("bundle force change %.4g N: whole-model difference vs bundle elements %.3g\n", whole.norm(),
              (whole - part).norm());
  EXPECT_GT(whole.norm(), 1e-6);
  EXPECT_LE((whole - part).norm(), 1e-12 * f.norm());
  EXPECT_THROW(m->assembleElements(x, {static_cast<int>(all.size())}, &fs), InputError);
}

TEST(FeAssembly, ExtraVolumetricTangentOnItsOwnEqualsTheAssembledDifference) {
  // addExtraVolumetricTangent(k) is what setExtraVolumetricTangent(k) adds to the assembled
  // tangent (and the force does not change).
  for (CellType t : {CellType::Hex8, CellType::Tet4, CellType::Wedge6, CellType::Pyramid5}) {
    FeSettings st;
    st.incompressibility = Incompressibility::Hard;
    FeModel m(block(2, 1, 1, Vec3(0.02, 0.01, 0.01), t), mooneyRivlin(), nullptr, st);
    m.setPressureMultipliers(std::vector<double>(m.mesh().cells.size(), 120.0));
    const Vector x = randomConfiguration(m, 3e-4, 3);
    Vector f0, f1;
    SparseMatrix K0, K1;
    m.assemble(x, &f0, &K0);
    const double k = 7.5e5;
    m.setExtraVolumetricTangent(k);
    m.assemble(x, &f1, &K1);
    m.setExtraVolumetricTangent(0);
    SparseMatrix K2 = K0;
    m.addExtraVolumetricTangent(x, k, &K2);
    EXPECT_EQ((f1 - f0).norm(), 0.0);
    EXPECT_GT((K1 - K0).norm(), 1e-3 * K0.norm());
    EXPECT_LE(SparseMatrix(K2 - K1).norm(), 1e-13 * K1.norm()) << static_cast<int>(t);
  }
}
