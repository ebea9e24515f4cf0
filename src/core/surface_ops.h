// Geometric measures of triangle surfaces: area, enclosed volume, mass properties,
// topology checks (watertight, consistently oriented).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "src/core/mesh.h"

namespace orosim::core {

double surfaceArea(const TriMesh& m);
// Signed enclosed volume (positive for an outward-oriented closed surface).
double enclosedVolume(const TriMesh& m);

struct MassProperties {
  double volume = 0;
  double mass = 0;
  Vec3 centroid = Vec3::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the centroid, world axes
};
// Uniform solid bounded by a closed, outward-oriented surface.
MassProperties solidMassProperties(const TriMesh& m, double density);

struct SurfaceTopology {
  int boundaryEdges = 0;       // edges used by one face only
  int nonManifoldEdges = 0;    // edges used by more than two faces
  int inconsistentEdges = 0;   // interior edges traversed in the same direction by both faces
  int degenerateFaces = 0;     // zero-area faces
  bool watertight() const { return boundaryEdges == 0 && nonManifoldEdges == 0; }
  bool consistentlyOriented() const { return inconsistentEdges == 0; }
};
SurfaceTopology surfaceTopology(const TriMesh& m);

Eigen::AlignedBox3d boundingBox(const std::vector<Vec3>& pts);

// The faces of m with the given indices and only the vertices they use (renumbered in order
// of first use): a part of a surface, or (all faces) a surface without unreferenced vertices.
TriMesh faceSubset(const TriMesh& m, const std::vector<int>& faces);

}  // namespace orosim::core
