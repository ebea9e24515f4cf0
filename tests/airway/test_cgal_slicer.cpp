// The hand-written plane slicer (src/airway/area_function.cpp) against CGAL's
// Polygon_mesh_slicer as the independent truth (the issue asked for CGAL slicing; the
// project's own slicer adds statuses, orientation and closure handling, see docs/airway.md):
// the same closed contours and areas at the template airway's 20 centreline planes, at
// tilted planes along it, on a segmentation-like (marching tetrahedra) bent tube, and none
// where a plane misses. CGAL lives in this one test file (about 20 s to compile).
#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_slicer.h>
#include <CGAL/Surface_mesh.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "src/airway/area_function.h"
#include "src/core/implicit_surface.h"
#include "src/template/generator.h"

using namespace orosim;
using core::Vec3;

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using Polyline = std::vector<K::Point_3>;

Mesh toCgal(const core::TriMesh& m) {
  Mesh out;
  std::vector<Mesh::Vertex_index> v;
  for (const Vec3& p : m.vertices) v.push_back(out.add_vertex(K::Point_3(p[0], p[1], p[2])));
  for (const auto& f : m.faces) {
    const auto fi = out.add_face(v[f[0]], v[f[1]], v[f[2]]);
    if (fi == Mesh::null_face()) throw std::runtime_error("CGAL: non-manifold face");
  }
  return out;
}

// Area of the closed CGAL contours that wind around the plane point (the same selection
// rule as the project's slicer: a contour elsewhere in the plane is a different part of the
// tract), |shoelace| in in-plane coordinates; `contours` counts them.
double cgalArea(const CGAL::Polygon_mesh_slicer<Mesh, K>& slicer, const airway::Plane& pl, int& contours, int& open) {
  const Vec3 n = pl.normal.normalized();
  const Vec3 u = (std::abs(n[0]) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized(), v = n.cross(u);
  std::vector<Polyline> lines;
  slicer(K::Plane_3(n[0], n[1], n[2], -n.dot(pl.point)), std::back_inserter(lines));
  double area = 0;
  contours = open = 0;
  for (const Polyline& L : lines) {
    if (L.size() < 4 || L.front() != L.back()) {
      ++open;
      continue;
    }
    std::vector<Eigen::Vector2d> P;
    for (std::size_t i = 0; i + 1 < L.size(); ++i) {
      const Vec3 q = Vec3(L[i].x(), L[i].y(), L[i].z()) - pl.point;
      P.emplace_back(q.dot(u), q.dot(v));
    }
    double a = 0;
    int winding = 0;
    for (std::size_t i = 0; i < P.size(); ++i) {
      const auto &p = P[i], &q = P[(i + 1) % P.size()];
      a += 0.5 * (p.x() * q.y() - p.y() * q.x());
      if ((p.y() > 0) != (q.y() > 0) && p.x() + (0 - p.y()) * (q.x() - p.x()) / (q.y() - p.y()) > 0) winding += q.y() > p.y() ? 1 : -1;
    }
    if (winding == 0) continue;
    ++contours;
    area += std::abs(a);
  }
  return area;
}

struct Compare {
  double worst = 0;
  int planes = 0;
  void check(const core::TriMesh& m, const CGAL::Polygon_mesh_slicer<Mesh, K>& slicer, const airway::Plane& pl, const std::string& what) {
    int contours, open;
    const double ref = cgalArea(slicer, pl, contours, open);
    const airway::CrossSection cs = airway::crossSection(m, pl);
    EXPECT_EQ(open, 0) << what;
    ASSERT_GT(ref, 0) << what;
    EXPECT_EQ(cs.status, airway::SectionStatus::Ok) << what;
    EXPECT_EQ(cs.contours, contours) << what;
    worst = std::max(worst, std::abs(cs.area / ref - 1));
    EXPECT_NEAR(cs.area / ref, 1.0, 1e-9) << what << ": ours " << cs.area << ", CGAL " << ref;
    ++planes;
  }
};

}  // namespace

TEST(CgalSlicer, TemplateAirwayPlanesAgreeWithCgal) {
  const tmpl::Template t = tmpl::generateTemplate(tmpl::TemplateParams{});
  const core::TriMesh& air = t.surfaces.at("airway");
  const Mesh cm = toCgal(air);
  const CGAL::Polygon_mesh_slicer<Mesh, K> slicer(cm);
  Compare c;
  const std::vector<airway::Plane> planes = airway::centrelinePlanes(t.centreline, 20);
  for (std::size_t j = 0; j < planes.size(); ++j) c.check(air, slicer, planes[j], "centreline plane " + std::to_string(j + 1));
  // Tilted planes (up to 25 degrees) at random points of the centreline: cuts across rings.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> U(-1, 1);
  const std::vector<airway::Plane> many = airway::centrelinePlanes(t.centreline, 60);
  for (std::size_t j = 0; j < many.size(); j += 3) {
    airway::Plane p = many[j];
    const Vec3 axis = p.normal.cross(Vec3(U(rng), U(rng), U(rng))).normalized();
    p.normal = Eigen::AngleAxisd(25 * M_PI / 180 * U(rng), axis) * p.normal;
    c.check(air, slicer, p, "tilted plane " + std::to_string(j));
  }
  std::printf("template airway: %d planes, largest relative area difference to CGAL %.1e\n", c.planes, c.worst);
  // A plane beyond the lips: CGAL finds no contour around its point, ours reports Missed and 0.
  airway::Plane beyond = planes.front();
  beyond.point = t.centreline.front() + 0.02 * (t.centreline.front() - t.centreline[3]).normalized();
  int contours, open;
  EXPECT_EQ(cgalArea(slicer, beyond, contours, open), 0.0);
  const airway::CrossSection miss = airway::crossSection(air, beyond);
  EXPECT_EQ(miss.area, 0.0);
  EXPECT_EQ(miss.status, airway::SectionStatus::Missed);
}

TEST(CgalSlicer, SegmentationLikeBentTubeAgreesWithCgal) {
  // A marching-tetrahedra surface (irregular triangles, no rings): a bent, flattened tube.
  auto f = [](const Vec3& p) {
    const double R = 0.04, th = std::atan2(p.y(), p.x());
    const double radial = std::hypot(p.x(), p.y()) - R;
    const double a = 0.009 + 0.003 * std::sin(3 * th), b = 0.006;
    const double tube = (std::sqrt(std::pow(radial / a, 2) + std::pow(p.z() / b, 2)) - 1) * b;
    return std::max({tube, -p.y(), p.dot(Vec3(-std::sin(2.0), std::cos(2.0), 0))});
  };
  const core::TriMesh m = core::meshImplicit(f, Vec3(-0.04, -0.01, -0.01), Vec3(0.06, 0.06, 0.01), 7e-4);
  const Mesh cm = toCgal(m);
  const CGAL::Polygon_mesh_slicer<Mesh, K> slicer(cm);
  Compare c;
  for (int k = 1; k < 20; ++k) {
    const double th = 2.0 * k / 20;
    const Vec3 er(std::cos(th), std::sin(th), 0), et(-std::sin(th), std::cos(th), 0);
    c.check(m, slicer, {0.04 * er + Vec3(0, 0, 0.001), (et + 0.2 * Vec3::UnitZ()).normalized()}, "bent tube plane " + std::to_string(k));
  }
  std::printf("bent tube (%zu faces): %d planes, largest relative area difference to CGAL %.1e\n", m.faces.size(), c.planes, c.worst);
}
