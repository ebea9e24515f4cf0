// Skin points driven by an FE mesh. A point is attached to the element containing it at
// rest (natural coordinates xi, zero offset) or, outside the mesh, to the nearest element at
// its clamped natural coordinates plus the rest offset d0 = X - X(xi). Its current position
//   x = sum_a N_a(xi) x_a + R d0,
// R the rotation of the polar decomposition F = R U of the deformation gradient at xi (or
// at the element centre), so a rigid motion of the nodes moves the point rigidly and a
// translation translates it, exactly, wherever it lies.
//
// Local to src/airway (the FE library's embedded points have no offset or rotation).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "src/airway/rigid_math.h"
#include "src/core/closest_point.h"
#include "src/core/mesh.h"

namespace orosim::airway {

enum class FeRotation {
  AtPoint,          // F at the attachment's xi (default)
  AtElementCentre,  // F at the element centre (ArtiSynth's choice)
};

struct FeAttachment {
  int element = -1;
  Vec3 xi = Vec3::Zero();      // natural coordinates, inside the reference cell
  Vec3 offset = Vec3::Zero();  // rest offset X - X(xi), m (rounding-size when inside)
  bool inside = false;         // the rest point lies in the element
  Eigen::VectorXd N;           // shape functions at xi
  Eigen::MatrixXd G;           // n x 3: rest spatial gradients dN_a/dX at the rotation point
};

class FeEmbedding {
 public:
  explicit FeEmbedding(core::VolumeMesh rest, FeRotation rotation = FeRotation::AtPoint);

  const core::VolumeMesh& restMesh() const { return rest_; }
  std::size_t numNodes() const { return rest_.nodes.size(); }
  FeRotation rotation() const { return rotation_; }

  // The attachment of rest point X. Throws InputError for an empty mesh.
  FeAttachment attach(const Vec3& X) const;
  // Distance (m) from rest point X to the mesh: 0 inside, else to its boundary surface
  // (checkInside false: to the boundary surface whether inside or not).
  double restDistance(const Vec3& X, bool checkInside = true, Vec3* nearest = nullptr) const;

  // Current position for current node positions x (numNodes() of them).
  Vec3 position(const FeAttachment& a, const std::vector<Vec3>& x) const;
  Mat3 deformationGradient(const FeAttachment& a, const std::vector<Vec3>& x) const;
  // Adds to nodeForces the nodal forces equivalent (virtual work) to the force `weight * f`
  // at the point: N_a f, plus, with rotationTerm, the term of the offset's rotation
  // -R (g_a x H^-1 (d0 x R^T f)), H = tr(U) I - U (exact to first order in the nodes).
  void addNodeForces(const FeAttachment& a, const std::vector<Vec3>& x, const Vec3& f, double weight, bool rotationTerm,
                     std::vector<Vec3>& nodeForces) const;

 private:
  Vec3 closestNatural(int e, const Vec3& X) const;
  core::VolumeMesh rest_;
  FeRotation rotation_;
  std::vector<Eigen::AlignedBox3d> boxes_;
  core::TriangleTree boundary_;
};

// Projection of natural coordinates onto the reference cell of type t (Euclidean in xi).
Vec3 clampToReference(core::CellType t, const Vec3& xi);

}  // namespace orosim::airway
