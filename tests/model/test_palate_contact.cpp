// The palate-contact penalty against finite differences: push = -grad E and K = Hess E at
// points whose closest sheet point is inside a face, on an interior edge, on an interior
// vertex and beside the sheet's rim (the fade), and the force continuous where a point
// passes under the rim (the discontinuity that made the inverse's Newton solves cycle).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "src/model/contact.h"
#include "tests/fem/fem_test_util.h"

using namespace orosim;
using fem::Vec3;

namespace {

// A folded open sheet over x, y in [0, 10] mm: a 4 x 4 grid of squares, each cut in two, with
// a ridge along x = 5 mm (z = 0.8 mm there) and a peak on it at (5, 5) mm (z = 1.6 mm), so
// that edges and vertices have neighbouring faces of different normals. Normals point down
// (-z): the tissue side is below, "behind" is above.
core::TriMesh foldedSheet() {
  core::TriMesh m;
  const int n = 4;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = 10e-3 * i / n, y = 10e-3 * j / n;
      m.vertices.emplace_back(x, y, 0.8e-3 * (1 - std::abs(x - 5e-3) / 5e-3) + (i == 2 && j == 2 ? 0.8e-3 : 0.0));
    }
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
      m.faces.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
    }
  return m;
}

struct Fixture {
  fem::FeModel body;
  model::PalateContact contact;
  Fixture()
      : body(fem::testing::block(1, 1, 1, Vec3(1e-3, 1e-3, 1e-3)), fem::testing::mooneyRivlin(), nullptr, fem::FeSettings{}),
        contact(body, foldedSheet(), 1e4) {}
};

double energyAt(const model::PalateContact& c, const Vec3& p) {
  model::PalateContact::Penalty pe;
  return c.penalty(p, pe) ? pe.energy : 0.0;
}

Vec3 pushAt(const model::PalateContact& c, const Vec3& p) {
  model::PalateContact::Penalty pe;
  return c.penalty(p, pe) ? pe.push : Vec3::Zero();
}

}  // namespace

TEST(PalateContact, PushAndTangentMatchFiniteDifferencesOfTheEnergy) {
  const Fixture f;
  struct Case {
    const char* where;
    Vec3 p;
  };
  // Points behind (above, z > sheet) the sheet.
  const Case cases[] = {
      {"inside a face", Vec3(2.2e-3, 6.1e-3, 0.75e-3)},
      {"above the ridge edge", Vec3(5.0e-3, 1.3e-3, 1.3e-3)},
      {"above the peak vertex", Vec3(5.05e-3, 4.98e-3, 2.2e-3)},
      {"beside the rim (y < 0), within the fade", Vec3(2.3e-3, -0.4e-3, 0.9e-3)},
      {"beside a rim vertex", Vec3(-0.3e-3, -0.2e-3, 0.5e-3)},
  };
  const double h = 1e-8;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.where);
    model::PalateContact::Penalty pe;
    ASSERT_TRUE(f.contact.penalty(c.p, pe));
    Vec3 grad;
    fem::Mat3 hess;
    for (int k = 0; k < 3; ++k) {
      const Vec3 e = Vec3::Unit(k) * h;
      grad[k] = (energyAt(f.contact, c.p + e) - energyAt(f.contact, c.p - e)) / (2 * h);
      hess.col(k) = -(pushAt(f.contact, c.p + e) - pushAt(f.contact, c.p - e)) / (2 * h);
    }
    const double ge = (pe.push + grad).norm() / grad.norm(), he = (pe.K - hess).norm() / hess.norm();
    std::printf("%-42s depth %.3f mm, |push| %.3f N: gradient %.1e, Hessian %.1e relative; K symmetric to %.1e\n", c.where,
                pe.depth * 1e3, pe.push.norm(), ge, he, (pe.K - pe.K.transpose()).norm() / pe.K.norm());
    EXPECT_LT(ge, 1e-5);
    EXPECT_LT(he, 1e-4);
    EXPECT_LT((pe.K - pe.K.transpose()).norm(), 1e-9 * pe.K.norm());
  }
  // In front of the sheet (below it): no contact.
  model::PalateContact::Penalty pe;
  EXPECT_FALSE(f.contact.penalty(Vec3(2e-3, 6e-3, -0.5e-3), pe));
}

TEST(PalateContact, TheForceIsContinuousWherePointsPassUnderTheRimAndFadesBeyondIt) {
  const Fixture f;
  // 0.7 mm behind the sheet, walking out across its rim at y = 0 (x = 2.2 mm, inside a face
  // row): the push must not jump (it used to drop from k x 0.7 mm = 7 N to 0 at the rim).
  double worstJump = 0, atRim = 0;
  Vec3 prev = pushAt(f.contact, Vec3(2.2e-3, 0.5e-3, 0.8e-3 * 2.2 / 5 + 0.7e-3));
  for (double y = 0.5e-3; y > -1.5e-3; y -= 1e-6) {
    const double z = 0.8e-3 * 2.2 / 5 + 0.7e-3;  // 0.7 mm above the sheet there
    const Vec3 p = pushAt(f.contact, Vec3(2.2e-3, y, z));
    worstJump = std::max(worstJump, (p - prev).norm());
    if (std::abs(y) < 0.5e-6) atRim = p.norm();
    prev = p;
  }
  std::printf("walking out under the rim in 1 um steps: push at the rim %.3f N, largest change per step %.2e N\n", atRim, worstJump);
  EXPECT_GT(atRim, 6.5);           // k x 0.7 mm x the cosine of the sheet's slope
  EXPECT_LT(worstJump, 5e-2);      // continuous: about k x 1 um x a few
  EXPECT_EQ(pushAt(f.contact, Vec3(2.2e-3, -1.2e-3, 0.7e-3)), Vec3::Zero());  // beyond the 1 mm fade
}
