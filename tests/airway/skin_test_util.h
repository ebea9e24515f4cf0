// Shared fixtures for the skinning tests: small FE blocks, tubes, random rigid motions.
#pragma once
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "src/core/element_shape.h"
#include "src/core/mesh.h"

namespace orosim::testutil {

using core::Vec3;

// A block [0,a]x[0,b]x[0,c] of nx*ny*nz hex8 cells (metres), interior nodes jittered by up
// to `jitter` of a cell; `tets` splits each hex into 6 tet4.
inline core::VolumeMesh block(int nx, int ny, int nz, const Vec3& size, double jitter, bool tets, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  core::VolumeMesh m;
  auto id = [&](int i, int j, int k) { return (k * (ny + 1) + j) * (nx + 1) + i; };
  const Vec3 h(size[0] / nx, size[1] / ny, size[2] / nz);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        Vec3 p(i * h[0], j * h[1], k * h[2]);
        if (i > 0 && i < nx && j > 0 && j < ny && k > 0 && k < nz)
          for (int d = 0; d < 3; ++d) p[d] += jitter * h[d] * u(rng);
        m.nodes.push_back(p);
      }
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int c[8] = {id(i, j, k),         id(i + 1, j, k),         id(i + 1, j + 1, k),         id(i, j + 1, k),
                          id(i, j, k + 1),     id(i + 1, j, k + 1),     id(i + 1, j + 1, k + 1),     id(i, j + 1, k + 1)};
        if (!tets) {
          m.addCell(core::CellType::Hex8, {c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]});
          continue;
        }
        const int t[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6}, {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
        for (const auto& q : t) {
          int a = c[q[0]], b = c[q[1]], cc = c[q[2]], d = c[q[3]];
          if ((m.nodes[b] - m.nodes[a]).cross(m.nodes[cc] - m.nodes[a]).dot(m.nodes[d] - m.nodes[a]) < 0) std::swap(b, cc);
          m.addCell(core::CellType::Tet4, {a, b, cc, d});
        }
      }
  return m;
}

// A closed tube around the polyline-free straight axis x in [0, L], radius r: nphi points a
// ring, nring rings, capped with fans; outward.
inline core::TriMesh cylinder(double L, double r, int nphi, int nring) {
  core::TriMesh m;
  for (int i = 0; i < nring; ++i)
    for (int k = 0; k < nphi; ++k) {
      const double phi = 2 * M_PI * k / nphi;
      m.vertices.push_back(Vec3(L * i / (nring - 1), r * std::cos(phi), r * std::sin(phi)));
    }
  auto vid = [&](int i, int k) { return i * nphi + (k % nphi); };
  for (int i = 0; i + 1 < nring; ++i)
    for (int k = 0; k < nphi; ++k) {
      m.faces.push_back({vid(i, k), vid(i + 1, k + 1), vid(i + 1, k)});
      m.faces.push_back({vid(i, k), vid(i, k + 1), vid(i + 1, k + 1)});
    }
  const int c0 = static_cast<int>(m.vertices.size());
  m.vertices.push_back(Vec3(0, 0, 0));
  m.vertices.push_back(Vec3(L, 0, 0));
  for (int k = 0; k < nphi; ++k) {
    m.faces.push_back({c0, vid(0, k + 1), vid(0, k)});
    m.faces.push_back({c0 + 1, vid(nring - 1, k), vid(nring - 1, k + 1)});
  }
  return m;
}

inline Eigen::Isometry3d randomRigid(std::mt19937& rng, double maxAngle, double maxShift) {
  std::uniform_real_distribution<double> u(-1, 1);
  Vec3 axis(u(rng), u(rng), u(rng));
  axis.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(maxAngle * u(rng), axis).toRotationMatrix();
  T.translation() = maxShift * Vec3(u(rng), u(rng), u(rng));
  return T;
}

}  // namespace orosim::testutil
