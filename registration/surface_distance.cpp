#include "registration/surface_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/core/error.h"

namespace orosim::registration {

using core::Vec3;

SurfaceDistance::SurfaceDistance(const core::TriMesh& surface) : mesh_(surface) {
  if (surface.faces.empty()) throw InputError("SurfaceDistance: the surface has no faces");
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& v : surface.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Vec3 ext = (hi - lo).cwiseMax(1e-12);
  // About two triangles a cell.
  h_ = std::cbrt(ext.prod() / std::max<double>(1.0, 0.5 * static_cast<double>(surface.faces.size())));
  h_ = std::max(h_, ext.maxCoeff() / 200);
  lo_ = lo;
  for (int d = 0; d < 3; ++d) dims_[d] = static_cast<int>(std::floor(ext[d] / h_)) + 1;
  const auto cell = [&](const Vec3& p, int d) {
    return std::clamp(static_cast<int>(std::floor((p[d] - lo_[d]) / h_)), 0, dims_[d] - 1);
  };
  std::vector<std::vector<int>> buckets(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2]);
  for (std::size_t f = 0; f < surface.faces.size(); ++f) {
    Vec3 a = surface.vertices[surface.faces[f][0]], b = a;
    for (int k = 1; k < 3; ++k) a = a.cwiseMin(surface.vertices[surface.faces[f][k]]),
                                b = b.cwiseMax(surface.vertices[surface.faces[f][k]]);
    for (int z = cell(a, 2); z <= cell(b, 2); ++z)
      for (int y = cell(a, 1); y <= cell(b, 1); ++y)
        for (int x = cell(a, 0); x <= cell(b, 0); ++x)
          buckets[(static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x].push_back(static_cast<int>(f));
  }
  start_.assign(buckets.size() + 1, 0);
  for (std::size_t i = 0; i < buckets.size(); ++i) {
    start_[i + 1] = start_[i] + static_cast<int>(buckets[i].size());
    tri_.insert(tri_.end(), buckets[i].begin(), buckets[i].end());
  }
}

Vec3 SurfaceDistance::closestPoint(const Vec3& p) const {
  int c[3];
  double outside = 0;  // distance from p to the grid box
  for (int d = 0; d < 3; ++d) {
    const double u = (p[d] - lo_[d]) / h_;
    c[d] = std::clamp(static_cast<int>(std::floor(u)), 0, dims_[d] - 1);
    const double o = std::max({0.0, -u, u - dims_[d]}) * h_;
    outside = std::max(outside, o);
  }
  double best = std::numeric_limits<double>::infinity();
  Vec3 bestP = p;
  const int maxShell = std::max({dims_[0], dims_[1], dims_[2]});
  for (int r = 0; r <= maxShell; ++r) {
    // Cells in shells >= r are at least (r - 1) h away from p, and no closer than the box.
    if (r > 0 && best <= std::max((r - 1) * h_, outside)) break;
    for (int z = c[2] - r; z <= c[2] + r; ++z)
      for (int y = c[1] - r; y <= c[1] + r; ++y)
        for (int x = c[0] - r; x <= c[0] + r; ++x) {
          if (std::max({std::abs(x - c[0]), std::abs(y - c[1]), std::abs(z - c[2])}) != r) continue;
          if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2]) continue;
          const std::size_t i = (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
          for (int k = start_[i]; k < start_[i + 1]; ++k) {
            const auto& f = mesh_.faces[static_cast<std::size_t>(tri_[k])];
            const Vec3 q = closestPointOnTriangle(p, mesh_.vertices[f[0]], mesh_.vertices[f[1]], mesh_.vertices[f[2]]);
            const double d = (q - p).norm();
            if (d < best) best = d, bestP = q;
          }
        }
  }
  return bestP;
}

double SurfaceDistance::distance(const Vec3& p) const { return (closestPoint(p) - p).norm(); }

SurfaceDistanceStats surfaceDistance(const core::TriMesh& a, const core::TriMesh& b) {
  SurfaceDistanceStats s;
  const SurfaceDistance da(a), db(b);
  for (const Vec3& v : a.vertices) {
    const double d = db.distance(v);
    s.meanAtoB += d;
    s.max = std::max(s.max, d);
  }
  for (const Vec3& v : b.vertices) {
    const double d = da.distance(v);
    s.meanBtoA += d;
    s.max = std::max(s.max, d);
  }
  s.meanAtoB /= static_cast<double>(std::max<std::size_t>(1, a.vertices.size()));
  s.meanBtoA /= static_cast<double>(std::max<std::size_t>(1, b.vertices.size()));
  s.symmetricMean = 0.5 * (s.meanAtoB + s.meanBtoA);
  return s;
}

}  // namespace orosim::registration
