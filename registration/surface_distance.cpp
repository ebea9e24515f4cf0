#include "registration/surface_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/core/error.h"

namespace orosim::registration {

using core::Vec3;

SurfaceDistance::SurfaceDistance(const core::TriMesh& surface) {
  if (surface.faces.empty()) throw InputError("SurfaceDistance: the surface has no faces");
  tree_ = core::TriangleTree(surface);
}

Vec3 SurfaceDistance::closestPoint(const Vec3& p) const { return tree_.nearest(p).point; }

double SurfaceDistance::distance(const Vec3& p) const { return tree_.nearest(p).distance; }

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
