// Skinning: FE attachments (exact at rest, exact under translations and rigid motions of
// the nodes, through the polar rotation), frame blending (exact rigidity, the candy-wrapper
// collapse of linear blending against dual quaternions), weights (sum 1, overrides, CSV),
// and the two-way coupling checked against finite differences of the virtual work.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <random>

#include "src/airway/fe_attachment.h"
#include "src/airway/rigid_math.h"
#include "src/airway/skinning.h"
#include "src/core/error.h"
#include "src/core/surface_ops.h"
#include "tests/airway/skin_test_util.h"

using namespace orosim;
using airway::SkinMesh;
using core::Vec3;

namespace {

bool print() { return std::getenv("OROSIM_PRINT") != nullptr; }

// Points inside, on and around a block [0,0.03]x[0,0.02]x[0,0.01] m (up to 6 mm outside).
std::vector<Vec3> probePoints(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> x(-0.006, 0.036), y(-0.006, 0.026), z(-0.006, 0.016);
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) p.push_back(Vec3(x(rng), y(rng), z(rng)));
  return p;
}

std::vector<Vec3> transformed(const std::vector<Vec3>& x, const Eigen::Isometry3d& T) {
  std::vector<Vec3> y;
  for (const Vec3& p : x) y.push_back(T * p);
  return y;
}

}  // namespace

TEST(RigidMath, PolarDecompositionAndItsVariation) {
  std::mt19937 rng(3);
  const Eigen::Isometry3d T = testutil::randomRigid(rng, 2.5, 0);
  Eigen::Matrix3d S;
  S << 1.2, 0.1, -0.05, 0.1, 0.9, 0.2, -0.05, 0.2, 1.1;
  const Eigen::Matrix3d F = T.linear() * S;
  const airway::PolarDecomposition p = airway::polarDecomposition(F);
  EXPECT_LT((p.R - T.linear()).norm(), 1e-14);
  EXPECT_LT((p.U - S).norm(), 1e-14);
  // dR = R [w]x against central differences.
  Eigen::Matrix3d dF;
  dF << 0.3, -0.2, 0.1, 0.05, 0.4, -0.3, 0.2, 0.1, -0.1;
  const double h = 1e-6;
  const Eigen::Matrix3d dRfd = (airway::polarDecomposition(F + h * dF).R - airway::polarDecomposition(F - h * dF).R) / (2 * h);
  const Eigen::Matrix3d dR = p.R * airway::skew(airway::polarRotationVariation(p, dF));
  EXPECT_LT((dR - dRfd).norm() / dR.norm(), 1e-8);
}

TEST(FeAttachment, RestPositionsAreExactInsideAndOutside) {
  std::mt19937 rng(5);
  for (bool tets : {false, true}) {
    const core::VolumeMesh mesh = testutil::block(3, 2, 2, Vec3(0.03, 0.02, 0.01), 0.2, tets);
    const airway::FeEmbedding fe(mesh);
    int inside = 0;
    double maxOffsetInside = 0;
    for (const Vec3& X : probePoints(rng, 300)) {
      const airway::FeAttachment a = fe.attach(X);
      ASSERT_GE(a.element, 0);
      EXPECT_TRUE(core::insideReference(mesh.cells[a.element].type, a.xi, 1e-12));
      EXPECT_LT((fe.position(a, mesh.nodes) - X).norm(), 1e-15);
      const bool in = X.x() > 0.001 && X.x() < 0.029 && X.y() > 0.001 && X.y() < 0.019 && X.z() > 0.001 && X.z() < 0.009;
      if (in) {
        EXPECT_TRUE(a.inside);
        maxOffsetInside = std::max(maxOffsetInside, a.offset.norm());
      }
      inside += a.inside;
      // Outside the block the offset is the distance to the (nearest) element, which is the
      // distance to the box here.
      const Eigen::AlignedBox3d box(Vec3::Zero(), Vec3(0.03, 0.02, 0.01));
      if (!a.inside) {
        EXPECT_NEAR(a.offset.norm(), box.exteriorDistance(X), 2e-4) << X.transpose();
      }
    }
    EXPECT_LT(maxOffsetInside, 1e-15);
    EXPECT_GT(inside, 30);
  }
}

TEST(FeAttachment, ConstantTranslationTranslatesExactly) {
  std::mt19937 rng(7);
  const core::VolumeMesh mesh = testutil::block(3, 2, 2, Vec3(0.03, 0.02, 0.01), 0.2, false);
  SkinMesh skin(core::TriMesh{probePoints(rng, 200), {}});
  const int fe = skin.addFeMaster("tongue", mesh);
  skin.computeWeights();
  for (std::size_t v = 0; v < skin.numVertices(); ++v) ASSERT_EQ(skin.vertexWeights(v).front().master, fe);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Vec3(0.013, -0.021, 0.0071);
  skin.setFeNodes(fe, transformed(mesh.nodes, T));
  skin.update();
  double err = 0;
  for (std::size_t v = 0; v < skin.numVertices(); ++v)
    err = std::max(err, (skin.surface().vertices[v] - T * skin.restSurface().vertices[v]).norm() / T.translation().norm());
  if (print()) std::printf("FE translation: max relative error %.2e\n", err);
  EXPECT_LT(err, 1e-12);
}

TEST(FeAttachment, RigidMotionOfTheNodesMovesPointsRigidly) {
  std::mt19937 rng(11);
  for (bool tets : {false, true})
    for (airway::FeRotation rot : {airway::FeRotation::AtPoint, airway::FeRotation::AtElementCentre}) {
      const core::VolumeMesh mesh = testutil::block(3, 2, 2, Vec3(0.03, 0.02, 0.01), 0.2, tets);
      SkinMesh skin(core::TriMesh{probePoints(rng, 200), {}});
      const int fe = skin.addFeMaster("tongue", mesh, rot);
      skin.computeWeights();
      for (int trial = 0; trial < 3; ++trial) {
        const Eigen::Isometry3d T = testutil::randomRigid(rng, 3.0, 0.05);
        skin.setFeNodes(fe, transformed(mesh.nodes, T));
        skin.update();
        double err = 0, pairErr = 0;
        const auto& P = skin.surface().vertices;
        const auto& P0 = skin.restSurface().vertices;
        for (std::size_t v = 0; v < P.size(); ++v) {
          err = std::max(err, (P[v] - T * P0[v]).norm() / 0.05);
          const std::size_t w = (v + 17) % P.size();
          pairErr = std::max(pairErr, std::abs((P[v] - P[w]).norm() - (P0[v] - P0[w]).norm()) / 0.05);
        }
        if (print() && trial == 0) std::printf("FE rigid (%s, %s): max relative error %.2e\n", tets ? "tet4" : "hex8",
                                               rot == airway::FeRotation::AtPoint ? "F at point" : "F at centre", err);
        EXPECT_LT(err, 1e-12);
        EXPECT_LT(pairErr, 1e-12);
      }
    }
}

TEST(FeAttachment, OutsidePointsFollowTheElementRotationUnderBending) {
  // A bent block (each node rotated about the y axis by an angle growing with x): a point
  // above the top face keeps its height above the deformed surface, as the element rotates.
  const core::VolumeMesh mesh = testutil::block(6, 1, 1, Vec3(0.06, 0.01, 0.01), 0.0, false);
  SkinMesh skin(core::TriMesh{{Vec3(0.055, 0.005, 0.014)}, {}});
  const int fe = skin.addFeMaster("tongue", mesh);
  skin.computeWeights();
  std::vector<Vec3> x;
  const double kappa = 10;  // 1/m: the arc x -> angle kappa x about (0, ., -1/kappa)
  for (const Vec3& X : mesh.nodes) {
    const double a = kappa * X.x(), rr = 1 / kappa + X.z();
    x.push_back(Vec3(rr * std::sin(a), X.y(), rr * std::cos(a) - 1 / kappa));
  }
  skin.setFeNodes(fe, x);
  const Vec3 p = skin.vertexPosition(0);
  // Exact bending of the continuum: height 0.014 above the neutral axis -> radius 1/k + 0.014.
  const double a = kappa * 0.055, rr = 1 / kappa + 0.014;
  const Vec3 truth(rr * std::sin(a), 0.005, rr * std::cos(a) - 1 / kappa);
  // The same point with its offset left unrotated.
  const airway::FeEmbedding emb(mesh);
  const airway::FeAttachment att = emb.attach(Vec3(0.055, 0.005, 0.014));
  const Vec3 unrotated = p - airway::polarDecomposition(emb.deformationGradient(att, x)).R * att.offset + att.offset;
  if (print())
    std::printf("bent block: outside point off the exact bending by %.3f mm (element sagitta %.3f mm; unrotated offset %.3f mm)\n",
                (p - truth).norm() * 1e3, 0.01 * 0.01 * kappa / 8 * 1e3, (unrotated - truth).norm() * 1e3);
  EXPECT_LT((p - truth).norm(), 2e-4);  // the element's own discretisation error (1.25e-4 m sagitta)
  EXPECT_GT((unrotated - truth).norm(), 1e-3);
}

TEST(FrameSkinning, RigidMotionOfAFrameMovesItsVerticesExactly) {
  std::mt19937 rng(13);
  const core::TriMesh tube = testutil::cylinder(0.05, 0.01, 16, 11);
  for (airway::FrameBlending b : {airway::FrameBlending::Linear, airway::FrameBlending::DualQuaternion}) {
    SkinMesh skin(tube);
    Eigen::Isometry3d rest = Eigen::Isometry3d::Identity();
    rest.translation() = Vec3(0.02, 0.003, -0.004);
    const int jaw = skin.addFrameMaster("mandible", rest);
    const int hy = skin.addFrameMaster("hyoid", Eigen::Isometry3d::Identity());
    skin.setBlending(b);
    // Half the vertices wholly on the jaw, the others shared.
    for (std::size_t v = 0; v < skin.numVertices(); ++v)
      skin.setVertexWeights(v, v % 2 ? std::vector<airway::VertexWeight>{{jaw, 1.0}}
                                     : std::vector<airway::VertexWeight>{{jaw, 0.6}, {hy, 0.3}, {0, 0.1}});
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::Isometry3d M = testutil::randomRigid(rng, 3.0, 0.05);
      skin.setFramePose(jaw, M * rest);
      skin.setFramePose(hy, testutil::randomRigid(rng, 1.0, 0.01));
      skin.update();
      double err = 0;
      for (std::size_t v = 1; v < skin.numVertices(); v += 2)
        err = std::max(err, (skin.surface().vertices[v] - M * skin.restSurface().vertices[v]).norm() / 0.05);
      EXPECT_LT(err, 1e-12) << (b == airway::FrameBlending::Linear ? "linear" : "dual quaternion");
    }
  }
}

TEST(FrameSkinning, CandyWrapperCollapsesUnderLinearBlendingButNotDualQuaternions) {
  // A tube along x from frame A (x = 0, fixed) to frame B (x = L) twisted 90 degrees about
  // the axis, weights linear in x. Linear blending shrinks the section at weight w by
  // |(1 - w) + w e^{i 90}| = sqrt(1 - 2w + 2w^2) (0.7071 mid-way; volume 2/3); dual
  // quaternions rotate it by 90 w and keep the radius.
  const double L = 0.06, r = 0.01;
  const core::TriMesh tube = testutil::cylinder(L, r, 48, 61);
  const double v0 = core::enclosedVolume(tube);
  double radiusMid[2], volume[2];
  for (int mode = 0; mode < 2; ++mode) {
    SkinMesh skin(tube);
    const int A = skin.addFrameMaster("A", Eigen::Isometry3d::Identity());
    Eigen::Isometry3d restB = Eigen::Isometry3d::Identity();
    restB.translation() = Vec3(L, 0, 0);
    const int B = skin.addFrameMaster("B", restB);
    skin.setBlending(mode == 0 ? airway::FrameBlending::Linear : airway::FrameBlending::DualQuaternion);
    for (std::size_t v = 0; v < skin.numVertices(); ++v) {
      const double w = std::clamp(tube.vertices[v].x() / L, 0.0, 1.0);
      skin.setVertexWeights(v, {{A, 1 - w}, {B, w}});
    }
    Eigen::Isometry3d poseB = restB;
    poseB.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();
    skin.setFramePose(B, poseB);
    skin.update();
    const Vec3 p = skin.surface().vertices[30 * 48 + 5];  // ring 30 of 61: w = 0.5
    radiusMid[mode] = std::hypot(p.y(), p.z()) / r;
    volume[mode] = core::enclosedVolume(skin.surface()) / v0;
  }
  if (print())
    std::printf("candy wrapper 90 deg: mid radius LBS %.4f DQS %.6f; volume LBS %.4f DQS %.6f\n", radiusMid[0], radiusMid[1], volume[0],
                volume[1]);
  EXPECT_NEAR(radiusMid[0], std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(radiusMid[1], 1.0, 1e-12);
  EXPECT_NEAR(volume[0], 2.0 / 3.0, 0.01);
  EXPECT_NEAR(volume[1], 1.0, 1e-3);
}

TEST(Weights, SumToOneFollowTheNearestMasterAndAreOverridable) {
  const core::TriMesh tube = testutil::cylinder(0.05, 0.01, 16, 11);
  SkinMesh skin(tube);
  const core::VolumeMesh blockMesh = testutil::block(2, 2, 1, Vec3(0.02, 0.02, 0.005), 0, false);
  core::VolumeMesh fem = blockMesh;
  for (Vec3& p : fem.nodes) p += Vec3(-0.005, -0.01, -0.016);  // below the tube's start
  const int fe = skin.addFeMaster("tongue", fem);
  Eigen::Isometry3d rest = Eigen::Isometry3d::Identity();
  rest.translation() = Vec3(0.05, 0, 0.02);
  const int jaw = skin.addFrameMaster("mandible", rest);
  core::TriMesh wall = testutil::cylinder(0.05, 0.012, 16, 3);
  for (Vec3& p : wall.vertices) p.x() += 0.06;
  const int fixedWall = skin.addFixedMaster("pharynx_wall", wall);
  for (airway::WeightFunction f : {airway::WeightFunction::InverseDistance, airway::WeightFunction::Gaussian}) {
    airway::WeightOptions o;
    o.function = f;
    skin.computeWeights(o);
    for (std::size_t v = 0; v < skin.numVertices(); ++v) {
      double sum = 0;
      for (const auto& w : skin.vertexWeights(v)) sum += w.weight;
      EXPECT_NEAR(sum, 1.0, 1e-14);
      // The largest weight is the nearest master's.
      const std::vector<double> d = skin.masterDistances(tube.vertices[v]);
      int nearest = 1;
      for (int m = 1; m < skin.numMasters(); ++m)
        if (d[m] < d[nearest]) nearest = m;
      auto best = std::max_element(skin.vertexWeights(v).begin(), skin.vertexWeights(v).end(),
                                   [](const auto& a, const auto& b) { return a.weight < b.weight; });
      EXPECT_EQ(best->master, nearest) << "vertex " << v;
    }
  }
  // nearest-k and cut-off.
  airway::WeightOptions o;
  o.nearest = 1;
  skin.computeWeights(o);
  for (std::size_t v = 0; v < skin.numVertices(); ++v) EXPECT_EQ(skin.vertexWeights(v).size(), 1u);
  // Overrides: in code (normalised) and from CSV.
  skin.setVertexWeights(3, {{jaw, 2.0}, {fe, 6.0}});
  ASSERT_EQ(skin.vertexWeights(3).size(), 2u);
  EXPECT_DOUBLE_EQ(skin.vertexWeights(3)[0].weight, 0.75);  // sorted by master: tongue first
  EXPECT_EQ(skin.applyWeightOverrides("# test\nvertex,master,weight\n5,mandible,1\n5, ground ,1\n7,pharynx_wall,0.2\n", "w.csv"), 2);
  EXPECT_EQ(skin.vertexWeights(5).size(), 2u);
  EXPECT_DOUBLE_EQ(skin.vertexWeights(5)[0].weight, 0.5);
  EXPECT_EQ(skin.vertexWeights(7).size(), 1u);
  EXPECT_EQ(skin.vertexWeights(7)[0].master, fixedWall);
  EXPECT_DOUBLE_EQ(skin.vertexWeights(7)[0].weight, 1.0);
  // The written weights read back identically.
  SkinMesh copy(tube);
  copy.addFeMaster("tongue", fem);
  copy.addFrameMaster("mandible", rest);
  copy.addFixedMaster("pharynx_wall", wall);
  copy.applyWeightOverrides(skin.formatWeights(), "round-trip");
  for (std::size_t v = 0; v < skin.numVertices(); ++v) {
    ASSERT_EQ(copy.vertexWeights(v).size(), skin.vertexWeights(v).size());
    for (std::size_t i = 0; i < copy.vertexWeights(v).size(); ++i) {
      EXPECT_EQ(copy.vertexWeights(v)[i].master, skin.vertexWeights(v)[i].master);
      EXPECT_EQ(copy.vertexWeights(v)[i].weight, skin.vertexWeights(v)[i].weight);
    }
  }
  // Errors name the file and line.
  auto message = [&](const std::string& text) {
    try {
      skin.applyWeightOverrides(text, "w.csv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("vertex,master,weight\n1,maxilla,1\n").find("w.csv:2"), std::string::npos);
  EXPECT_NE(message("vertex,master,weight\n1,maxilla,1\n").find("no master named 'maxilla'"), std::string::npos);
  EXPECT_NE(message("vertex,master,weight\n1,ground,-1\n").find("w.csv:2"), std::string::npos);
  EXPECT_NE(message("vertex,master,weight\n\n100000,ground,1\n").find("w.csv:3"), std::string::npos);
  EXPECT_NE(message("vertex,master,weight\n1,ground,0\n").find("all zero"), std::string::npos);
  EXPECT_NE(message("v,m\n").find("w.csv:1"), std::string::npos);
  EXPECT_NE(message("vertex,master,weight\n1,ground,1\n1,ground,2\n").find("twice"), std::string::npos);
}

namespace {

// A mixed skin for the coupling checks: points around an FE block and two frames, every
// vertex shared by the FE, both frames and the ground.
struct CouplingRig {
  core::VolumeMesh mesh = testutil::block(3, 2, 2, Vec3(0.03, 0.02, 0.01), 0.2, false);
  std::vector<Vec3> points;
  std::vector<Vec3> nodes;  // a deformed, rotated state
  Eigen::Isometry3d restA = Eigen::Isometry3d::Identity(), restB = Eigen::Isometry3d::Identity(), poseA, poseB;
  CouplingRig() {
    std::mt19937 rng(17);
    points = probePoints(rng, 120);
    restA.translation() = Vec3(0.04, 0.01, 0.0);
    restB.translation() = Vec3(-0.01, 0.01, 0.02);
    const Eigen::Isometry3d T = testutil::randomRigid(rng, 1.0, 0.01);
    std::uniform_real_distribution<double> u(-1, 1);
    for (const Vec3& X : mesh.nodes) nodes.push_back(T * (X + 0.002 * Vec3(u(rng), u(rng), u(rng)) + 0.2 * X.x() * Vec3(0, 0, X.x())));
    poseA = testutil::randomRigid(rng, 0.8, 0.01) * restA;
    poseB = testutil::randomRigid(rng, 2.5, 0.01) * restB;
  }
  SkinMesh make(airway::FrameBlending b) const {
    SkinMesh s(core::TriMesh{points, {}});
    const int fe = s.addFeMaster("tongue", mesh);
    const int a = s.addFrameMaster("mandible", restA), c = s.addFrameMaster("hyoid", restB);
    s.setBlending(b);
    std::mt19937 rng(19);
    std::uniform_real_distribution<double> u(0.1, 1);
    for (std::size_t v = 0; v < points.size(); ++v) s.setVertexWeights(v, {{fe, u(rng)}, {a, u(rng)}, {c, u(rng)}, {0, 0.2 * u(rng)}});
    s.setFeNodes(fe, nodes);
    s.setFramePose(a, poseA);
    s.setFramePose(c, poseB);
    return s;
  }
};

Eigen::Isometry3d perturbed(const Eigen::Isometry3d& T, const Vec3& dtheta, const Vec3& dorigin, double h) {
  Eigen::Isometry3d P = T;
  const Vec3 w = h * dtheta;
  if (w.norm() > 0) P.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * T.linear();
  P.translation() = T.translation() + h * dorigin;
  return P;
}

}  // namespace

TEST(TwoWayCoupling, MasterLoadsMatchTheVirtualWorkOfTheVertexForces) {
  const CouplingRig rig;
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> f(rig.points.size());
  for (Vec3& x : f) x = Vec3(u(rng), u(rng), u(rng));
  std::vector<Vec3> dx(rig.nodes.size());
  for (Vec3& x : dx) x = Vec3(u(rng), u(rng), u(rng));
  const Vec3 thA(u(rng), u(rng), u(rng)), oA(u(rng), u(rng), u(rng)), thB(u(rng), u(rng), u(rng)), oB(u(rng), u(rng), u(rng));
  for (airway::FrameBlending b : {airway::FrameBlending::Linear, airway::FrameBlending::DualQuaternion}) {
    SkinMesh s = rig.make(b);
    const int fe = s.master("tongue"), A = s.master("mandible"), B = s.master("hyoid");
    // Finite differences of the vertices' virtual work along the master motion.
    auto work = [&](double h) {
      std::vector<Vec3> x = rig.nodes;
      for (std::size_t i = 0; i < x.size(); ++i) x[i] += h * 1e-3 * dx[i];
      s.setFeNodes(fe, x);
      s.setFramePose(A, perturbed(rig.poseA, thA, 1e-3 * oA, h));
      s.setFramePose(B, perturbed(rig.poseB, thB, 1e-3 * oB, h));
      double W = 0;
      for (std::size_t v = 0; v < f.size(); ++v) W += f[v].dot(s.vertexPosition(v));
      return W;
    };
    const double h = 1e-5;
    const double fd = (work(h) - work(-h)) / (2 * h);
    s.setFeNodes(fe, rig.nodes);
    s.setFramePose(A, rig.poseA);
    s.setFramePose(B, rig.poseB);
    for (bool rotationTerm : {true, false}) {
      const std::vector<airway::MasterLoad> L = s.masterLoads(f, rotationTerm);
      double W = 0;
      for (std::size_t i = 0; i < dx.size(); ++i) W += L[fe].nodeForces[i].dot(1e-3 * dx[i]);
      W += L[A].force.dot(1e-3 * oA) + L[A].moment.dot(thA) + L[B].force.dot(1e-3 * oB) + L[B].moment.dot(thB);
      const double rel = std::abs(W - fd) / std::abs(fd);
      if (print())
        std::printf("virtual work (%s, rotation term %s): loads %.9e, finite differences %.9e, relative %.2e\n",
                    b == airway::FrameBlending::Linear ? "LBS" : "DQS", rotationTerm ? "on" : "off", W, fd, rel);
      if (rotationTerm) {
        EXPECT_LT(rel, 1e-7);
      }
    }
    // Forces are balanced: the resultant over all masters equals the applied resultant.
    const std::vector<airway::MasterLoad> L = s.masterLoads(f);
    Vec3 total = Vec3::Zero(), applied = Vec3::Zero();
    for (const Vec3& x : f) applied += x;
    for (const Vec3& x : L[fe].nodeForces) total += x;
    for (int m : {0, A, B}) total += L[m].force;
    EXPECT_LT((total - applied).norm(), 1e-12 * applied.norm() + 1e-12);
  }
}

TEST(TwoWayCoupling, PressureForcesDoTheWorkOfAVolumeChange) {
  const core::TriMesh tube = testutil::cylinder(0.05, 0.01, 24, 11);
  const double p = 800.0;  // Pa
  const std::vector<Vec3> f = airway::pressureForces(tube, p);
  Vec3 sum = Vec3::Zero();
  double work = 0;
  for (std::size_t v = 0; v < f.size(); ++v) {
    sum += f[v];
    work += f[v].dot(tube.vertices[v]);  // uniform dilation x -> (1 + e) x: dV = 3 V e
  }
  EXPECT_LT(sum.norm(), 1e-12);
  EXPECT_NEAR(work / (3 * p * core::enclosedVolume(tube)), 1.0, 1e-12);
}
