#include "src/core/surface_ops.h"

#include <Eigen/Geometry>
#include <map>

namespace orosim::core {

double surfaceArea(const TriMesh& m) {
  double a = 0;
  for (const auto& f : m.faces)
    a += 0.5 * (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]).norm();
  return a;
}

double enclosedVolume(const TriMesh& m) {
  double v = 0;
  for (const auto& f : m.faces) v += m.vertices[f[0]].dot(m.vertices[f[1]].cross(m.vertices[f[2]])) / 6.0;
  return v;
}

MassProperties solidMassProperties(const TriMesh& m, double density) {
  // Sum over signed tetrahedra (origin, a, b, c); second moments by the closed form
  // int x_i x_j dV = det/120 * (sum_k a_i^k a_j^k + (sum_k a_i^k)(sum_k a_j^k)) over the corners.
  MassProperties p;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();  // int x x^T dV
  Vec3 first = Vec3::Zero();
  double vol = 0;
  for (const auto& f : m.faces) {
    const Vec3 &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
    const double d = a.dot(b.cross(c));  // 6 x signed volume
    vol += d / 6.0;
    first += d / 24.0 * (a + b + c);
    const Vec3 s = a + b + c;
    S += d / 120.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  p.volume = vol;
  p.mass = density * vol;
  if (vol == 0) return p;
  p.centroid = first / vol;
  Eigen::Matrix3d Sc = density * (S - vol * p.centroid * p.centroid.transpose());
  p.inertia = Sc.trace() * Eigen::Matrix3d::Identity() - Sc;
  return p;
}

SurfaceTopology surfaceTopology(const TriMesh& m) {
  SurfaceTopology t;
  std::map<std::pair<int, int>, std::pair<int, int>> edges;  // (min,max) -> (uses, forward uses)
  for (const auto& f : m.faces) {
    const Vec3 n = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
    if (n.norm() == 0) ++t.degenerateFaces;
    for (int k = 0; k < 3; ++k) {
      int a = f[k], b = f[(k + 1) % 3];
      auto& e = edges[{std::min(a, b), std::max(a, b)}];
      ++e.first;
      if (a < b) ++e.second;
    }
  }
  for (const auto& [key, e] : edges) {
    if (e.first == 1) ++t.boundaryEdges;
    if (e.first > 2) ++t.nonManifoldEdges;
    if (e.first == 2 && e.second != 1) ++t.inconsistentEdges;
  }
  return t;
}

Eigen::AlignedBox3d boundingBox(const std::vector<Vec3>& pts) {
  Eigen::AlignedBox3d b;
  for (const Vec3& p : pts) b.extend(p);
  return b;
}

TriMesh faceSubset(const TriMesh& m, const std::vector<int>& faces) {
  std::vector<int> id(m.vertices.size(), -1);
  TriMesh out;
  for (int f : faces) {
    std::array<int, 3> g{};
    for (int k = 0; k < 3; ++k) {
      const int v = m.faces.at(f)[k];
      if (id[v] < 0) id[v] = static_cast<int>(out.vertices.size()), out.vertices.push_back(m.vertices[v]);
      g[k] = id[v];
    }
    out.faces.push_back(g);
  }
  return out;
}

}  // namespace orosim::core
