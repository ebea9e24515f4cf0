// Closest points on triangle surfaces: the exact point-triangle query and a bounding-volume
// tree (median split of face centroids, boxes per node) for nearest-point searches over
// surfaces of tens of thousands of faces. Used for the airway's automatic skinning weights
// and the registration's closest-point correspondences.
#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "src/core/mesh.h"

namespace orosim::core {

// The point of triangle (a, b, c) nearest to p.
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

class TriangleTree {
 public:
  TriangleTree() = default;
  explicit TriangleTree(const TriMesh& surface);
  bool empty() const { return faces_.empty(); }
  // Distance (m) from p to the surface and the nearest point; +inf for an empty surface.
  double distance(const Vec3& p, Vec3* nearest = nullptr) const;
  // The nearest point with the face it lies on (face -1 and +inf distance when empty).
  struct Hit {
    Vec3 point = Vec3::Zero();
    int face = -1;  // index into the surface's faces
    double distance = 0;
  };
  Hit nearest(const Vec3& p) const;

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1;  // children (inner node) or -1
    int begin = 0, end = 0;     // face range in faces_ (leaf)
  };
  int build(int begin, int end, std::vector<Vec3>& centroids);
  std::vector<Vec3> vertices_;
  std::vector<std::array<int, 3>> faces_;
  std::vector<int> faceId_;  // original index of faces_[k]
  std::vector<Node> nodes_;
};

}  // namespace orosim::core
