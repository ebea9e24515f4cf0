// Correspondence rejection on a thin plate (10 x 10 x 1 mm): the template's top vertices
// pushed 0.6 mm down are nearer the bottom face, whose normal is opposite theirs: the normal
// test rejects exactly those 25 forward pairs, and keeps them when it is switched off.
#include <gtest/gtest.h>

#include <cstdio>

#include "registration/surface_correspondence.h"

namespace orosim::registration {
namespace {

using core::Vec3;

// Two 10 x 10 mm sheets of 4 x 4 squares, z = 0 facing down and z = 1 facing up (the
// faces of a thin plate without its sides, so no vertex has a tie between faces).
core::TriMesh plate() {
  core::TriMesh m;
  const int n = 4;
  for (int s = 0; s < 2; ++s) {
    const int base = static_cast<int>(m.vertices.size());
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) m.vertices.push_back(Vec3(10.0 * i / n, 10.0 * j / n, s));
    const auto id = [&](int i, int j) { return base + j * (n + 1) + i; };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        if (s == 1) {
          m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
          m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        } else {
          m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
          m.faces.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
        }
      }
  }
  return m;
}

TEST(SurfaceCorrespondence, NormalTestRejectsTheOppositeSideOfAThinPlate) {
  const core::TriMesh target = plate();
  core::TriMesh tmpl = target;
  int pushed = 0;
  for (Vec3& v : tmpl.vertices)
    if (v.z() == 1.0) v.z() = 0.4, ++pushed;
  const TargetSurface tgt(target);
  CorrespondenceStats st;
  const std::vector<SurfaceConstraint> pairs = findCorrespondences(tmpl, tgt, {}, &st);
  CorrespondenceOptions off;
  off.maxNormalAngleDeg = 180;
  CorrespondenceStats all;
  findCorrespondences(tmpl, tgt, off, &all);
  std::printf("thin plate: %d forward + %d backward kept, %d rejected by normal (%d pushed vertices); without the test %d + %d, "
              "forward median %.2f mm\n",
              st.forward, st.backward, st.rejectedNormal, pushed, all.forward, all.backward, st.medianForward);
  EXPECT_EQ(pushed, 25);
  EXPECT_EQ(st.rejectedNormal, 25);
  EXPECT_EQ(st.rejectedDistance, 0);
  EXPECT_EQ(st.forward, 25);
  EXPECT_EQ(st.backward, 50);
  EXPECT_EQ(all.rejectedNormal, 0);
  EXPECT_EQ(all.forward, 50);
  EXPECT_EQ(static_cast<int>(pairs.size()), st.forward + st.backward);
  EXPECT_NEAR(st.medianForward, 0.4, 1e-12);
}

}  // namespace
}  // namespace orosim::registration
