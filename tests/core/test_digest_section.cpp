// Content digests (FNV-1a 64, the published test vectors) and plane sections of surfaces
// (a cube cut exactly; a sphere's circle by its perimeter and radius).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "src/core/digest.h"
#include "src/core/error.h"
#include "src/core/mesh_section.h"
#include "tests/core/test_util.h"

using namespace orosim::core;
using orosim::testing::unitCube;

TEST(Digest, Fnv1aTestVectors) {
  EXPECT_EQ(fnv1a(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a("foobar"), 0x85944171f73967e8ull);
  EXPECT_EQ(textDigest("foobar"), "85944171f73967e8");
  const std::string path = orosim::testing::tmpDir("digest") + "/f.bin";
  std::ofstream(path, std::ios::binary) << "foobar";
  EXPECT_EQ(fileDigest(path), "85944171f73967e8:6");
  EXPECT_THROW(fileDigest(path + ".missing"), orosim::InputError);
}

namespace {


// A UV sphere of radius r.
TriMesh sphere(double r, int nu, int nv) {
  TriMesh m;
  m.vertices.emplace_back(0, 0, -r);
  for (int i = 1; i < nv; ++i)
    for (int j = 0; j < nu; ++j) {
      const double th = M_PI * i / nv - M_PI / 2, ph = 2 * M_PI * j / nu;
      m.vertices.emplace_back(r * std::cos(th) * std::cos(ph), r * std::cos(th) * std::sin(ph), r * std::sin(th));
    }
  m.vertices.emplace_back(0, 0, r);
  auto id = [&](int i, int j) { return 1 + (i - 1) * nu + (j % nu); };
  for (int j = 0; j < nu; ++j) m.faces.push_back({0, id(1, j + 1), id(1, j)});
  for (int i = 1; i < nv - 1; ++i)
    for (int j = 0; j < nu; ++j) {
      m.faces.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  const int top = static_cast<int>(m.vertices.size()) - 1;
  for (int j = 0; j < nu; ++j) m.faces.push_back({top, id(nv - 1, j), id(nv - 1, j + 1)});
  return m;
}

double length(const std::vector<std::array<double, 2>>& l) {
  double s = 0;
  for (std::size_t k = 1; k < l.size(); ++k) s += std::hypot(l[k][0] - l[k - 1][0], l[k][1] - l[k - 1][1]);
  return s;
}

}  // namespace

TEST(MeshSection, CubeCutIsOneClosedSquare) {
  const auto seg = planeSectionSegments(unitCube(), Vec3(0, 0.5, 0), Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1));
  EXPECT_EQ(seg.size(), 8u);  // two triangles per side face
  const auto lines = joinSegments(seg, 1e-9);
  ASSERT_EQ(lines.size(), 1u);
  const auto& l = lines.front();
  EXPECT_EQ(l.front(), l.back());  // closed
  EXPECT_NEAR(length(l), 4.0, 1e-12);
  double area = 0;  // shoelace: the unit square
  for (std::size_t k = 1; k < l.size(); ++k) area += l[k - 1][0] * l[k][1] - l[k][0] * l[k - 1][1];
  EXPECT_NEAR(std::abs(area) / 2, 1.0, 1e-12);
  for (const auto& p : l) {
    EXPECT_TRUE(std::abs(p[0]) < 1e-12 || std::abs(p[0] - 1) < 1e-12 || std::abs(p[1]) < 1e-12 || std::abs(p[1] - 1) < 1e-12);
  }
  EXPECT_TRUE(planeSectionSegments(unitCube(), Vec3(0, 2, 0), Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1)).empty());
}

TEST(MeshSection, SphereCutIsItsCircle) {
  const double r = 10, y0 = 4;
  const auto lines = joinSegments(planeSectionSegments(sphere(r, 96, 64), Vec3(0, y0, 0), Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1)), 1e-9);
  ASSERT_EQ(lines.size(), 1u);
  const double rc = std::sqrt(r * r - y0 * y0);
  EXPECT_EQ(lines[0].front(), lines[0].back());
  EXPECT_NEAR(length(lines[0]), 2 * M_PI * rc, 2 * M_PI * rc * 2e-3);
  for (const auto& p : lines[0]) {
    EXPECT_LE(std::hypot(p[0], p[1]), rc + 1e-9);  // on the chords: inside the true circle
    EXPECT_GT(std::hypot(p[0], p[1]), rc * 0.995);
  }
}
