// Isoparametric shape functions, reference nodes and quadrature for every cell type.
// Natural coordinates: hex8 xi in [-1,1]^3; tet4/tet10 xi in the unit simplex (N0 = 1-x-y-z);
// wedge6 (r,s) in the unit triangle and t in [0,1]; pyramid5 (r,s,t) in [0,1]^3 (VTK's
// parametrisation, apex at t = 1). A cell is positively oriented when det(dx/dxi) > 0.
#pragma once
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "src/core/mesh.h"

namespace orosim::core {

struct QuadPoint {
  Vec3 xi;
  double weight;
};

// N (size n) and dN/dxi (n x 3) at xi.
void shapeFunctions(CellType t, const Vec3& xi, Eigen::VectorXd& N, Eigen::MatrixXd& dN);
// Natural coordinates of the cell's nodes (n x 3).
const Eigen::MatrixXd& referenceNodes(CellType t);
// Full-integration rule (exact for the mass matrix of the undistorted element).
const std::vector<QuadPoint>& quadrature(CellType t);
// One-point (reduced) rule, for selective-reduced integration.
const std::vector<QuadPoint>& reducedQuadrature(CellType t);
// Natural coordinates of the centroid.
Vec3 cellCentreXi(CellType t);

// Current position of natural point xi in the cell.
Vec3 mapToPhysical(const VolumeMesh& mesh, int cell, const Vec3& xi);
// Jacobian dx/dxi at xi.
Eigen::Matrix3d jacobian(const VolumeMesh& mesh, int cell, const Vec3& xi);
// Newton inverse of the isoparametric map; returns false when it does not converge.
bool mapToNatural(const VolumeMesh& mesh, int cell, const Vec3& x, Vec3& xi, double tol = 1e-12);
// True when xi lies inside the reference cell (with tolerance `eps`).
bool insideReference(CellType t, const Vec3& xi, double eps = 1e-9);
// Volume by quadrature of det J.
double cellVolume(const VolumeMesh& mesh, int cell);
Vec3 cellCentroid(const VolumeMesh& mesh, int cell);
// The element and natural coordinates of point X of `mesh`: the first element holding it,
// else (X on an element's surface up to rounding) the one it is nearest the centre of among
// those holding it within 1e-6 in natural coordinates; elements whose bounding box misses X
// by more than tol (relative to the box) are skipped. nullopt outside the mesh.
std::optional<MaterialPoint> locatePoint(const VolumeMesh& mesh, const Vec3& X, double tol = 1e-9);
// The position of material point p with the mesh's connectivity on the nodes `nodes`.
Vec3 materialPosition(const VolumeMesh& mesh, const std::vector<Vec3>& nodes, const MaterialPoint& p);

}  // namespace orosim::core
