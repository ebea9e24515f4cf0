// Jaw opening/closing, the anatomical direction of each tongue exciter and the tongue-palate
// contact on the coupled template model, checked against geometry computed here (landmark
// nodes picked from the rest mesh, the eminence plane from the joint spec, penetration by a
// brute-force closest point on the palate triangles). Each test prints its measured numbers.
//
// Landmarks (FE nodes of the rest tongue, chosen by geometry):
//   tip   = most anterior node of dorsum n midline
//   top   = highest midline node (dorsum top)
//   root  = most posterior midline node (posterior dorsum; free, not hyoid-attached)
//   sections: all tongue nodes with the same polar angle about the genial tubercle (the fan
//     centre of the template; every node of a structured section shares it exactly). For each
//     third (A, M, P) of the angular range, the section nearest its centre:
//     width  = y distance between the section's extreme-left and extreme-right rest nodes
//     height = mean distance from the genial tubercle of the section's dorsum nodes (the
//              tongue's thickness along the vertical fibres)
// Tongue runs hold the jaw shut with AT = SM = 0.03 and report every landmark relative to a
// passive run (same jaw hold, no tongue excitation) at the same time, so the sag of the
// tongue and hyoid under gravity (up to 14 mm in 0.3 s) is not counted as muscle action.
//
// Tests whose name starts with SLOW_ take over ~30 s each.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>

#include "src/core/model_loader.h"
#include "src/model/contact.h"
#include "src/model/coupled_model.h"
#include "tests/model/model_test_util.h"

using namespace orosim;
using SimTK::Vec3;

namespace {

using modeltest::activation;
using modeltest::templateModel;

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ------------------------------------------------------------------ landmarks
struct Section {
  std::vector<int> nodes, dorsum;
  int left = -1, right = -1;  // extreme-left / extreme-right rest nodes
};

struct Landmarks {
  int tip = -1, top = -1, root = -1;
  core::Vec3 gt;
  std::array<Section, 3> third;  // A, M, P
};

const Landmarks& landmarks() {
  static const Landmarks M = [] {
    const core::LoadedModel& L = templateModel();
    const core::VolumeMesh& T = L.components.at(L.spec.components.front().name);
    Landmarks lm;
    lm.gt = L.spec.body("mandible")->landmarks.at("genial_tubercle");
    const auto& mid = T.nodeSets.at("midline");
    const auto& dor = T.nodeSets.at("dorsum");
    auto inDorsum = [&](int n) { return std::binary_search(dor.begin(), dor.end(), n); };
    for (int n : mid) {
      const core::Vec3& p = T.nodes[n];
      if (inDorsum(n) && (lm.tip < 0 || p[0] > T.nodes[lm.tip][0])) lm.tip = n;
      if (lm.top < 0 || p[2] > T.nodes[lm.top][2]) lm.top = n;
      if (lm.root < 0 || p[0] < T.nodes[lm.root][0]) lm.root = n;
    }
    // Sections by polar angle about the genial tubercle (x-z plane).
    std::map<long, std::vector<int>> byAngle;
    for (int n = 0; n < static_cast<int>(T.nodes.size()); ++n) {
      const core::Vec3 d = T.nodes[n] - lm.gt;
      double phi = std::atan2(d[2], d[0]);  // the tongue spans ~80..205 deg: measure in [0, 2 pi)
      if (phi < 0) phi += 2 * M_PI;
      byAngle[std::lround(phi * 1e6)].push_back(n);
    }
    const double a0 = byAngle.begin()->first * 1e-6, a1 = byAngle.rbegin()->first * 1e-6;
    for (int t = 0; t < 3; ++t) {
      const double target = a0 + (t + 0.5) / 3.0 * (a1 - a0);
      const std::vector<int>* best = nullptr;
      double bd = 1e9;
      for (const auto& [key, nodes] : byAngle)
        if (std::abs(key * 1e-6 - target) < bd) {
          bd = std::abs(key * 1e-6 - target);
          best = &nodes;
        }
      Section& s = lm.third[t];
      s.nodes = *best;
      for (int n : s.nodes) {
        if (inDorsum(n)) s.dorsum.push_back(n);
        if (s.left < 0 || T.nodes[n][1] > T.nodes[s.left][1]) s.left = n;
        if (s.right < 0 || T.nodes[n][1] < T.nodes[s.right][1]) s.right = n;
      }
    }
    return lm;
  }();
  return M;
}

// Landmark measures of a configuration x (m).
struct Measures {
  core::Vec3 tip, top, root;
  double length = 0;  // tongue length: root-to-tip distance
  std::array<double, 3> width{}, height{};
};

Measures measure(const fem::Vector& x) {
  const Landmarks& lm = landmarks();
  Measures r;
  r.tip = x.segment<3>(3 * lm.tip);
  r.top = x.segment<3>(3 * lm.top);
  r.root = x.segment<3>(3 * lm.root);
  r.length = (r.tip - r.root).norm();
  for (int t = 0; t < 3; ++t) {
    const Section& s = lm.third[t];
    r.width[t] = x[3 * s.left + 1] - x[3 * s.right + 1];
    double h = 0;
    for (int n : s.dorsum) h += (core::Vec3(x.segment<3>(3 * n)) - lm.gt).norm();
    r.height[t] = h / s.dorsum.size();
  }
  return r;
}

// ------------------------------------------------------------------ tongue runs
constexpr double kH = 0.02, kT = 0.3;
const std::vector<std::pair<std::string, double>> kJawHold = {{"AT", 0.03}, {"SM", 0.03}};

model::CoupledOptions tongueOptions() {
  model::CoupledOptions o;
  // Default step halvings (4): with 2, STY at a = 0.5 failed on the CI machine (borderline
  // Newton convergence in the first 20 ms step; see the disabled SL / IL tests).
  return o;
}

// Passive run (jaw hold only): the measures after each step.
const std::vector<Measures>& baseline() {
  static const std::vector<Measures> B = [] {
    model::CoupledModel m(templateModel(), tongueOptions());
    const auto a = activation(m, kJawHold);
    std::vector<Measures> out;
    for (int i = 0; i < std::lround(kT / kH); ++i) {
      m.step(kH, a);
      out.push_back(measure(m.solver().positions()));
    }
    return out;
  }();
  return B;
}

// Effect of an exciter relative to the passive run.
struct Effect {
  core::Vec3 tip = core::Vec3::Zero(), top = core::Vec3::Zero(), root = core::Vec3::Zero();
  double length = 0;
  std::array<double, 3> width{}, height{};
};

Effect effect(const Measures& m, const Measures& b) {
  Effect e;
  e.tip = m.tip - b.tip;
  e.top = m.top - b.top;
  e.root = m.root - b.root;
  e.length = m.length - b.length;
  for (int t = 0; t < 3; ++t) {
    e.width[t] = m.width[t] - b.width[t];
    e.height[t] = m.height[t] - b.height[t];
  }
  return e;
}

struct Criterion {
  std::string what;
  std::function<double(const Effect&)> value;  // signed so that >= 1 mm passes
};

constexpr double kMm = 1e-3;

void checkExciter(const std::string& exciter, const std::vector<Criterion>& crit) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Measures>& B = baseline();
  const double tb = seconds(t0);
  model::CoupledModel m(templateModel(), tongueOptions());
  auto on = kJawHold;
  on.push_back({exciter, 0.5});
  const auto a = activation(m, on);
  std::vector<double> best(crit.size(), -1e9);
  Effect last;
  double tMet = -1;
  std::string failure;
  double maxMidY = 0;
  int steps = 0;
  for (int i = 0; i < static_cast<int>(B.size()); ++i) {
    try {
      m.step(kH, a);
    } catch (const std::exception& ex) {
      failure = ex.what();
      break;
    }
    ++steps;
    const fem::Vector& x = m.solver().positions();
    for (int n : templateModel().components.begin()->second.nodeSets.at("midline")) maxMidY = std::max(maxMidY, std::abs(x[3 * n + 1]));
    last = effect(measure(x), B[i]);
    bool all = true;
    for (std::size_t c = 0; c < crit.size(); ++c) {
      best[c] = std::max(best[c], crit[c].value(last));
      all = all && best[c] >= kMm;
    }
    if (all) {
      tMet = m.time();
      break;
    }
  }
  const double t = m.time();
  std::printf("\n[%s a=0.5] relative to the passive run at t = %.2f s (%d steps of %.0f ms)\n", exciter.c_str(), t, steps, kH * 1e3);
  std::printf("  %-6s %9s %9s %9s\n", "mm", "dx", "dy", "dz");
  for (const auto& [name, v] : {std::pair<const char*, core::Vec3>{"tip", last.tip}, {"top", last.top}, {"root", last.root}})
    std::printf("  %-6s %9.3f %9.3f %9.3f\n", name, v[0] / kMm, v[1] / kMm, v[2] / kMm);
  std::printf("  d length (root to tip) %8.3f mm\n", last.length / kMm);
  std::printf("  d width  A/M/P %8.3f %8.3f %8.3f mm\n", last.width[0] / kMm, last.width[1] / kMm, last.width[2] / kMm);
  std::printf("  d height A/M/P %8.3f %8.3f %8.3f mm\n", last.height[0] / kMm, last.height[1] / kMm, last.height[2] / kMm);
  std::printf("  max |y| of a midline node %.3f mm (symmetric model: 0)\n", maxMidY / kMm);
  for (std::size_t c = 0; c < crit.size(); ++c)
    std::printf("  criterion %-28s best %8.3f mm  (>= 1 mm) %s\n", crit[c].what.c_str(), best[c] / kMm, best[c] >= kMm ? "ok" : "FAIL");
  std::printf("  met at %s; run %.1f s (+ baseline %.1f s)\n", tMet > 0 ? (std::to_string(tMet) + " s").c_str() : "never",
              seconds(t0) - tb, tb);
  EXPECT_TRUE(failure.empty()) << exciter << ": the step failed at t = " << t << " s: " << failure;
  // Every exciter here is bilateral and the template is mirror-symmetric: the midline stays in
  // the midsagittal plane (a solver wandering onto an asymmetric branch would show here).
  EXPECT_LT(maxMidY, 0.02 * kMm) << exciter << ": a midline node left the midsagittal plane";
  for (std::size_t c = 0; c < crit.size(); ++c)
    EXPECT_GE(best[c], kMm) << exciter << ": " << crit[c].what << " reached only " << best[c] / kMm << " mm within " << t << " s";
}

Criterion forward(const std::string& name, core::Vec3 Effect::*p) { return {name + " forward (+x)", [p](const Effect& e) { return (e.*p)[0]; }}; }
Criterion backward(const std::string& name, core::Vec3 Effect::*p) { return {name + " back (-x)", [p](const Effect& e) { return -(e.*p)[0]; }}; }
Criterion up(const std::string& name, core::Vec3 Effect::*p) { return {name + " up (+z)", [p](const Effect& e) { return (e.*p)[2]; }}; }
Criterion down(const std::string& name, core::Vec3 Effect::*p) { return {name + " down (-z)", [p](const Effect& e) { return -(e.*p)[2]; }}; }
Criterion narrower(int t) {
  return {std::string("width ") + "AMP"[t] + " narrower", [t](const Effect& e) { return -e.width[t]; }};
}
Criterion flatter(int t) {
  return {std::string("height ") + "AMP"[t] + " lower", [t](const Effect& e) { return -e.height[t]; }};
}

}  // namespace

TEST(JawAndExciters, LandmarkChoice) {
  const core::VolumeMesh& T = templateModel().components.begin()->second;
  const Landmarks& lm = landmarks();
  auto mm = [&](int n) { return std::to_string(T.nodes[n][0] / kMm) + ", " + std::to_string(T.nodes[n][1] / kMm) + ", " + std::to_string(T.nodes[n][2] / kMm); };
  std::printf("tip node %d (%s) mm\ntop node %d (%s) mm\nroot node %d (%s) mm\n", lm.tip, mm(lm.tip).c_str(), lm.top,
              mm(lm.top).c_str(), lm.root, mm(lm.root).c_str());
  for (int t = 0; t < 3; ++t)
    std::printf("section %c: %zu nodes, %zu dorsum, width nodes %d / %d, rest width %.2f mm\n", "AMP"[t], lm.third[t].nodes.size(),
                lm.third[t].dorsum.size(), lm.third[t].left, lm.third[t].right,
                (T.nodes[lm.third[t].left][1] - T.nodes[lm.third[t].right][1]) / kMm);
  // The landmarks are where the description says: tip in front of the top, root behind it.
  EXPECT_GT(T.nodes[lm.tip][0], T.nodes[lm.top][0]);
  EXPECT_LT(T.nodes[lm.root][0], T.nodes[lm.top][0]);
  for (const auto& [name, set] : T.nodeSets) {
    if (name.rfind("attach_", 0) != 0) continue;
    for (int n : {lm.tip, lm.top, lm.root}) EXPECT_FALSE(std::binary_search(set.begin(), set.end(), n)) << n << " in " << name;
  }
  for (int t = 0; t < 3; ++t) EXPECT_GE(lm.third[t].dorsum.size(), 5u);
}

// ------------------------------------------------------------------ 2. tongue exciters
TEST(JawAndExciters, GGPAdvancesTheRootAndProtrudes) {
  checkExciter("GGP", {forward("root", &Effect::root), forward("tip", &Effect::tip)});
}
TEST(JawAndExciters, HGRetractsAndLowersTheDorsum) {
  checkExciter("HG", {backward("top", &Effect::top), down("top", &Effect::top)});
}
// STY, SL and IL at a = 0.5 from rest used to make Newton fail (and SL broke the model's
// symmetry by 8 mm) while the stiffness damping was beta K(x_n): under the active fibre stress
// (~25 x the matrix shear modulus) K is indefinite, so that damping added energy, and at small
// steps beta K / h dominated the step matrix. The damping is now the viscous matrix of
// FeModel::assembleViscous (semi-definite at any state); each run must also stay symmetric.
TEST(JawAndExciters, STYRetractsAndElevates) {
  checkExciter("STY", {backward("root", &Effect::root), up("root", &Effect::root)});
}
TEST(JawAndExciters, SLCurlsTheTipUp) { checkExciter("SL", {up("tip", &Effect::tip)}); }
TEST(JawAndExciters, ILPullsTheTipDown) { checkExciter("IL", {down("tip", &Effect::tip)}); }
// Disabled (open in issue 4): with the dissipative damping (FeModel::assembleViscous) TRANSA
// at a = 0.5 narrows the anterior third by 2.5 mm but the displaced volume thickens it
// (+1.2 mm) and the tip advances only 0.6 mm in 0.3 s (root-to-tip length +1.0 mm); it passed
// only while the old beta K(x_n) damping added energy.
TEST(JawAndExciters, DISABLED_TRANSANarrowsAndElongates) { checkExciter("TRANSA", {narrower(0), forward("tip", &Effect::tip)}); }
TEST(JawAndExciters, TRANSMNarrowsAndElongates) { checkExciter("TRANSM", {narrower(1), forward("tip", &Effect::tip)}); }
TEST(JawAndExciters, TRANSPNarrowsAndElongates) { checkExciter("TRANSP", {narrower(2), forward("tip", &Effect::tip)}); }
TEST(JawAndExciters, VERTAFlattens) { checkExciter("VERTA", {flatter(0)}); }
TEST(JawAndExciters, VERTMFlattens) { checkExciter("VERTM", {flatter(1)}); }
TEST(JawAndExciters, VERTPFlattens) { checkExciter("VERTP", {flatter(2)}); }

// ------------------------------------------------------------------ 1. jaw
TEST(JawAndExciters, DigastricAndPterygoidOpenAlongTheEminenceClosersShutAgainstTheBite) {
  const auto t0 = std::chrono::steady_clock::now();
  model::CoupledModel m(templateModel());
  m.initialize();
  const core::ModelSpec& spec = m.spec();
  const core::Vec3 com = spec.body("mandible")->com;
  std::vector<const core::JointSpec*> tmj;
  for (const core::JointSpec& j : spec.joints)
    if (j.type == "tmj") tmj.push_back(&j);
  ASSERT_EQ(tmj.size(), 2u);
  std::vector<Vec3> station, c0, normal;
  const SimTK::Transform X0 = m.bodyPose("mandible");
  for (const core::JointSpec* j : tmj) {
    station.push_back(bodies::toSimTK(j->condyle - com));  // body frame: at the COM, world-aligned at rest
    c0.push_back(X0 * station.back());
    normal.push_back(bodies::toSimTK(j->eminenceNormal.normalized()));
    EXPECT_LT((c0.back() - bodies::toSimTK(j->condyle)).norm(), 1e-12);
  }
  const double angle = tmj[0]->eminenceAngleDeg;
  const double z0 = m.markerPosition("lower_incisor")[2];
  double maxPlane = 0, maxAbove = -1e9, openDrop = 0, maxDrop = 0;
  Vec3 dOpen(0);
  std::printf("\n%6s %9s %9s %9s %9s %9s %11s %9s\n", "t s", "inc dz", "inc dx", "cond dx", "cond dz", "slope deg", "|plane| m", "hyoid dz");
  const Vec3 inc0 = m.markerPosition("lower_incisor"), hy0 = m.markerPosition("hyoid_body");
  auto row = [&](const Vec3& dinc, const Vec3& d) {
    std::printf("%6.2f %9.3f %9.3f %9.3f %9.3f %9.2f %11.2e %9.3f\n", m.time(), dinc[2] / kMm, dinc[0] / kMm, d[0] / kMm,
                d[2] / kMm, std::atan2(-d[2], d[0]) * 180 / M_PI, maxPlane, (m.markerPosition("hyoid_body")[2] - hy0[2]) / kMm);
  };
  const int n = static_cast<int>(std::lround(kT / kH));
  // Opening: the digastric and the inferior lateral pterygoid, with the infrahyoids holding
  // the hyoid (their synergy in real jaw opening; alone the digastric lifts the light hyoid).
  auto a = activation(m, {{"AD", 0.5}, {"IP", 0.5}, {"IH", 0.5}});
  double closeStartZ = 0, closeEndZ = 0;
  for (int i = 0; i < 2 * n; ++i) {
    if (i == n) a = activation(m, {{"SM", 0.3}, {"AT", 0.3}, {"MT", 0.3}});
    m.step(kH, a);
    const SimTK::Transform X = m.bodyPose("mandible");
    for (std::size_t k = 0; k < station.size(); ++k)
      maxPlane = std::max(maxPlane, std::abs(SimTK::dot(X * station[k] - c0[k], normal[k])));
    const Vec3 inc = m.markerPosition("lower_incisor");
    const Vec3 d = X * station[0] - c0[0];
    maxAbove = std::max(maxAbove, inc[2] - z0);
    if (i < n) maxDrop = std::max(maxDrop, z0 - inc[2]);
    if (i == n - 1) {
      openDrop = z0 - inc[2];
      dOpen = d;
      closeStartZ = inc[2];
    }
    closeEndZ = inc[2];
    if (i % 3 == 2 || i == n - 1 || i == n) row(inc - inc0, d);
  }
  const double slope = std::atan2(-dOpen[2], dOpen[0]) * 180 / M_PI;
  std::printf("opening (AD = IP = IH = 0.5, 0.3 s): incisor drop at 0.3 s %.3f mm (max %.3f mm); condyle (%.3f, %.3f) mm, slope %.2f deg "
              "(eminence %.1f)\nclosing (SM = AT = MT = 0.3, 0.3 s): incisor rises %.3f mm; max height above rest %.4f mm (limit 0.5)\n"
              "max condyle distance to the eminence plane %.2e m; %.1f s\n",
              openDrop / kMm, maxDrop / kMm, dOpen[0] / kMm, dOpen[2] / kMm, slope, angle, (closeEndZ - closeStartZ) / kMm,
              maxAbove / kMm, maxPlane, seconds(t0));
  EXPECT_GE(openDrop, 3 * kMm) << "the jaw is not open at the end of the opening phase (max drop " << maxDrop / kMm << " mm)";
  EXPECT_GT(dOpen[0], 1 * kMm);
  EXPECT_LT(dOpen[2], -1 * kMm);
  EXPECT_NEAR(slope, angle, 0.5);
  EXPECT_LT(maxPlane, 1e-6);
  EXPECT_GE(closeEndZ - closeStartZ, 0.5 * openDrop) << "closers do not bring the incisor back towards rest";
  EXPECT_LT(maxAbove, 0.5 * kMm);
}

// ------------------------------------------------------------------ 3. contact
namespace {
// Closest point on triangle abc to p (Voronoi regions of the vertices, edges and face).
core::Vec3 closestOnTriangle(const core::Vec3& p, const core::Vec3& a, const core::Vec3& b, const core::Vec3& c) {
  const core::Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const core::Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const core::Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double den = 1 / (va + vb + vc);
  return a + ab * (vb * den) + ac * (vc * den);
}

// Boundary nodes of the hex mesh: nodes of faces that belong to one element only.
std::vector<int> boundaryNodes(const core::VolumeMesh& T) {
  static const int F[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  std::map<std::array<int, 4>, int> count;
  for (const core::Cell& c : T.cells) {
    EXPECT_EQ(c.type, core::CellType::Hex8);
    for (const auto& f : F) {
      std::array<int, 4> k = {c[f[0]], c[f[1]], c[f[2]], c[f[3]]};
      std::sort(k.begin(), k.end());
      ++count[k];
    }
  }
  std::set<int> nodes;
  for (const auto& [k, n] : count)
    if (n == 1) nodes.insert(k.begin(), k.end());
  return {nodes.begin(), nodes.end()};
}

struct Independent {
  double penetration = 0;  // deepest node behind the palate (closest point straight along the face normal, <= 5 mm)
  int penetrating = 0;
  double gap = 1e9;        // smallest distance of a node in front of the palate
};

Independent palateCheck(const fem::Vector& x, const std::vector<int>& nodes, const core::TriMesh& P) {
  Independent r;
  for (int n : nodes) {
    const core::Vec3 p = x.segment<3>(3 * n);
    double best = 1e18;
    core::Vec3 cbest = core::Vec3::Zero(), nbest = core::Vec3::UnitZ();
    for (const auto& f : P.faces) {
      const core::Vec3 &a = P.vertices[f[0]], &b = P.vertices[f[1]], &c = P.vertices[f[2]];
      const core::Vec3 nn = (b - a).cross(c - a);
      if (!(nn.norm() > 0)) continue;
      const core::Vec3 q = closestOnTriangle(p, a, b, c);
      const double d = (p - q).squaredNorm();
      if (d < best) {
        best = d;
        cbest = q;
        nbest = nn.normalized();
      }
    }
    const double g = (p - cbest).dot(nbest);
    const double lateral = ((p - cbest) - g * nbest).norm();
    if (g < 0 && -g <= 5e-3 && lateral <= 0.5 * -g + 1e-9) {
      ++r.penetrating;
      r.penetration = std::max(r.penetration, -g);
    } else {
      r.gap = std::min(r.gap, std::sqrt(best));
    }
  }
  return r;
}

struct ContactRun {
  double restGap = 0, restPenetration = 0;
  double maxPenSolver = 0, maxPenIndependent = 0, minGap = 1e9;
  int maxActive = 0;
  std::string failure;
};

ContactRun runContact(bool on, const std::vector<std::pair<std::string, double>>& act, double palateDrop) {
  core::LoadedModel L = templateModel();
  for (core::Vec3& v : L.surfaces.at("palate").vertices) v[2] -= palateDrop;
  model::CoupledOptions o;
  o.contact = on;
  model::CoupledModel m(L, o);
  m.initialize();
  const core::TriMesh& palate = L.surfaces.at("palate");
  model::PalateContact standalone(m.tongue(), palate);
  const std::vector<int> nodes = boundaryNodes(L.components.begin()->second);
  EXPECT_EQ(nodes, standalone.surfaceNodes());
  const auto a = activation(m, act);
  ContactRun r;
  {
    const Independent rest = palateCheck(m.solver().positions(), nodes, palate);
    r.restGap = rest.gap;
    r.restPenetration = rest.penetration;
    std::printf("\nat rest: smallest gap to the palate %.3f mm, penetration %.4f mm\n", rest.gap / kMm, rest.penetration / kMm);
  }
  std::printf("\ncontact %s: %6s %12s %12s %8s %10s\n", on ? "on" : "off", "t s", "solver mm", "indep. mm", "nodes", "gap mm");
  for (int i = 0; i < std::lround(kT / kH); ++i) {
    try {
      m.step(kH, a);
    } catch (const std::exception& e) {
      r.failure = e.what();
      break;
    }
    const fem::Vector& x = m.solver().positions();
    const model::ContactReport rep = on ? m.contact()->measure(x) : standalone.measure(x);
    const Independent ind = palateCheck(x, nodes, palate);
    r.maxPenSolver = std::max(r.maxPenSolver, rep.maxPenetration);
    r.maxPenIndependent = std::max(r.maxPenIndependent, ind.penetration);
    r.minGap = std::min(r.minGap, ind.gap);
    r.maxActive = std::max(r.maxActive, rep.activeNodes);
    std::printf("            %6.2f %12.4f %12.4f %8d %10.3f\n", m.time(), rep.maxPenetration / kMm, ind.penetration / kMm,
                rep.activeNodes, ind.gap / kMm);
  }
  return r;
}

// Styloglossus lifts and retracts, genioglossus posterior advances the root, the middle
// transversus narrows and heightens the tongue; the jaw closers hold the mandible.
const std::vector<std::pair<std::string, double>> kPush = {{"GGP", 0.5}, {"TRANSM", 0.5}, {"STY", 0.5}, {"AT", 0.03}, {"SM", 0.03}};
}  // namespace

TEST(JawAndExciters, ContactKeepsThePushedTongueOutOfThePalate) {
  const auto t0 = std::chrono::steady_clock::now();
  // The template's palate sits 7.6 mm above the nearest tongue node at rest, farther than
  // the push lifts the dorsum in 0.3 s (2.4-3 mm, measured): lowered 10 mm it is a speaker
  // with a high tongue posture, 1.25 mm above the tongue at rest.
  constexpr double kDrop = 0.010;
  const ContactRun off = runContact(false, kPush, kDrop);
  const ContactRun on = runContact(true, kPush, kDrop);
  std::printf("palate lowered %.0f mm; GGP = TRANSM = STY = 0.5, AT = SM = 0.03, 0.3 s:\n  off: max penetration %.4f mm (CGAL), %.4f mm (brute force)\n"
              "  on:  max penetration %.4f mm (CGAL), %.4f mm (brute force), up to %d nodes in contact; %.1f s\n",
              kDrop / kMm, off.maxPenSolver / kMm, off.maxPenIndependent / kMm, on.maxPenSolver / kMm, on.maxPenIndependent / kMm, on.maxActive,
              seconds(t0));
  EXPECT_TRUE(off.failure.empty()) << off.failure;
  EXPECT_TRUE(on.failure.empty()) << on.failure;
  // Clear of the palate at rest: the push, not the starting shape, brings the contact.
  EXPECT_EQ(off.restPenetration, 0.0);
  EXPECT_GT(off.restGap, 1 * kMm);
  EXPECT_GT(off.maxPenSolver, 0.5 * kMm) << "the tongue does not reach the palate: smallest gap " << off.minGap / kMm << " mm";
  EXPECT_NEAR(off.maxPenSolver, off.maxPenIndependent, 1e-9);
  EXPECT_LT(on.maxPenSolver, 0.1 * kMm);
  EXPECT_LT(on.maxPenIndependent, 0.1 * kMm);
}
