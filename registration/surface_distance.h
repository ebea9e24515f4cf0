// Distances from points to a triangle surface (exact point-triangle distances over the
// bounding-volume tree of core::TriangleTree; it replaced a uniform grid searched in growing
// shells, whose cost grew with the fourth power of the distance: a template 100 mm from a
// speaker given in other axes took 55 s to measure), and the mean symmetric surface distance
// used to report registration accuracy. Unit: that of the inputs.
#pragma once
#include <array>
#include <vector>

#include "src/core/closest_point.h"
#include "src/core/mesh.h"

namespace orosim::registration {

class SurfaceDistance {
 public:
  explicit SurfaceDistance(const core::TriMesh& surface);  // InputError if it has no faces
  double distance(const core::Vec3& p) const;
  // Closest point on the surface.
  core::Vec3 closestPoint(const core::Vec3& p) const;

 private:
  core::TriangleTree tree_;  // its own copy of the surface
};

// Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
using core::closestPointOnTriangle;

struct SurfaceDistanceStats {
  double meanAtoB = 0, meanBtoA = 0;  // mean distance of one surface's vertices to the other
  double symmetricMean = 0;           // (meanAtoB + meanBtoA) / 2
  double max = 0;                     // largest vertex distance either way (Hausdorff over vertices)
};
SurfaceDistanceStats surfaceDistance(const core::TriMesh& a, const core::TriMesh& b);

}  // namespace orosim::registration
