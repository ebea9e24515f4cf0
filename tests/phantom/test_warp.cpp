// The speaker warp: bounded displacement and gradient, element quality kept, every
// component moved by the same map (attached tongue nodes keep their distance to the bone
// surface, markers and muscle points follow), deterministic per seed, different per seed.
#include <gtest/gtest.h>

#include <cmath>

#include "src/core/error.h"
#include "src/core/quality.h"
#include "src/phantom/warp.h"
#include "src/template/generator.h"

using namespace orosim;
using namespace orosim::phantom;
using core::Vec3;

namespace {

double nearest(const std::vector<Vec3>& pts, const Vec3& x) {
  double best = 1e300;
  for (const Vec3& p : pts) best = std::min(best, (p - x).squaredNorm());
  return std::sqrt(best);
}

}  // namespace

TEST(Warp, BoundedSmoothAndAppliedToEveryComponent) {
  const tmpl::Template base = tmpl::generateTemplate(tmpl::TemplateParams{});
  WarpOptions o;  // 2.5 mm, gradient <= 0.12
  const SmoothWarp w(templateBoxMm(base), o, 11);
  // The amplitude is reached unless the gradient bound scaled the warp down.
  EXPECT_LE(w.maxDisplacement(), o.amplitude + 1e-9);
  EXPECT_LE(w.maxGradientNorm(), o.maxGradient + 1e-12);
  EXPECT_TRUE(std::abs(w.maxDisplacement() - o.amplitude) < 1e-9 || std::abs(w.maxGradientNorm() - o.maxGradient) < 1e-9);
  EXPECT_GT(w.maxDisplacement(), 0.5 * o.amplitude);
  // The analytic gradient against central differences.
  const Vec3 x(20, 5, -25);
  Eigen::Matrix3d fd;
  for (int a = 0; a < 3; ++a) {
    Vec3 e = Vec3::Zero();
    e[a] = 1e-4;
    fd.col(a) = (w.displacement(x + e) - w.displacement(x - e)) / 2e-4;
  }
  EXPECT_LT((fd - w.gradient(x)).norm(), 1e-8);

  tmpl::Template t = base;
  warpTemplate(t, w);
  // Every tongue node moved by w (SI inside, mm warp); RMS motion well above zero.
  double rms = 0;
  for (std::size_t k = 0; k < t.tongue.nodes.size(); ++k) {
    const Vec3 want = w.apply(base.tongue.nodes[k] * 1e3) * 1e-3;
    ASSERT_LT((t.tongue.nodes[k] - want).norm(), 1e-12);
    rms += (t.tongue.nodes[k] - base.tongue.nodes[k]).squaredNorm() * 1e6;
  }
  rms = std::sqrt(rms / t.tongue.nodes.size());
  // Element quality: nothing inverted, the worst scaled Jacobian within the gradient bound's
  // reach of the template's ((1 - g) / (1 + g))^2 at most.
  const core::QualitySummary q0 = core::summarizeQuality(base.tongue), q1 = core::summarizeQuality(t.tongue);
  const double g = w.maxGradientNorm(), bound = std::pow((1 - g) / (1 + g), 2);
  std::printf("warp: max %.2f mm, max |grad| %.3f; tongue nodes moved %.2f mm RMS; scaled Jacobian min %.3f -> %.3f, mean %.3f "
              "-> %.3f (bound factor %.3f)\n",
              w.maxDisplacement(), g, rms, q0.scaledJacobian.min, q1.scaledJacobian.min, q0.scaledJacobian.mean,
              q1.scaledJacobian.mean, bound);
  EXPECT_GT(rms, 0.5);
  EXPECT_EQ(q1.inverted, 0);
  EXPECT_GE(q1.scaledJacobian.min, bound * q0.scaledJacobian.min);
  // Attached nodes keep their distance to the mandible surface to the gradient's order.
  const auto& attached = t.tongue.nodeSets.at("attach_mandible");
  const auto& bone0 = base.surfaces.at("mandible").vertices;
  const auto& bone1 = t.surfaces.at("mandible").vertices;
  double worst = 0;
  for (int n : attached) {
    const double d0 = nearest(bone0, base.tongue.nodes[n]) * 1e3, d1 = nearest(bone1, t.tongue.nodes[n]) * 1e3;
    worst = std::max(worst, std::abs(d1 - d0) - g * d0);
  }
  EXPECT_LT(worst, 0.05) << "an attached node moved away from the bone beyond the warp's gradient";
  // Bodies' markers and muscle endpoints follow the same map.
  const core::BodySpec* m0 = base.model.body("mandible");
  const core::BodySpec* m1 = t.model.body("mandible");
  ASSERT_TRUE(m0 && m1);
  for (std::size_t k = 0; k < m0->markers.size(); ++k)
    EXPECT_LT((m1->markers[k].position - w.apply(m0->markers[k].position * 1e3) * 1e-3).norm(), 1e-12);
  for (std::size_t k = 0; k < base.model.muscles.size(); ++k) {
    EXPECT_LT((t.model.muscles[k].origin.point - w.apply(base.model.muscles[k].origin.point * 1e3) * 1e-3).norm(), 1e-12);
    const double l0 = (base.model.muscles[k].insertion.point - base.model.muscles[k].origin.point).norm();
    const double l1 = (t.model.muscles[k].insertion.point - t.model.muscles[k].origin.point).norm();
    if (base.model.muscles[k].via.empty()) EXPECT_NEAR(t.model.muscles[k].optLength / base.model.muscles[k].optLength, l1 / l0, 1e-12);
  }
  // Fibres stay unit vectors.
  for (const auto& [name, f] : t.tongue.cellData)
    if (name.rfind("fibre:", 0) == 0)
      for (std::size_t e = 0; e < t.tongue.cells.size(); ++e) {
        const double n = f.vec(e).norm();
        if (n > 0) ASSERT_NEAR(n, 1.0, 1e-12);
      }
}

TEST(Warp, DeterministicPerSeedAndOffMeansIdentity) {
  const Eigen::AlignedBox3d box(Vec3(-80, -40, -90), Vec3(20, 40, 10));
  const SmoothWarp a(box, {}, 3), b(box, {}, 3), c(box, {}, 4);
  const Vec3 x(-30, 10, -40);
  EXPECT_EQ(a.displacement(x), b.displacement(x));
  EXPECT_GT((a.displacement(x) - c.displacement(x)).norm(), 1e-3);
  WarpOptions off;
  off.amplitude = 0;
  const SmoothWarp none(box, off, 3);
  EXPECT_TRUE(none.identity());
  EXPECT_EQ(none.displacement(x), Vec3::Zero());
  WarpOptions bad;
  bad.maxGradient = 0.9;
  EXPECT_THROW(SmoothWarp(box, bad, 1), InputError);
}
