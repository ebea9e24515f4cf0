// Closest points on triangle surfaces: the exact point-triangle query and a bounding-volume
// tree (median split of face centroids, boxes per node) for nearest-point searches over
// surfaces of tens of thousands of faces. Used for the automatic skinning weights.
#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "src/core/mesh.h"

namespace orosim::airway {

// The point of triangle (a, b, c) nearest to p.
core::Vec3 closestPointOnTriangle(const core::Vec3& p, const core::Vec3& a, const core::Vec3& b, const core::Vec3& c);

class TriangleTree {
 public:
  TriangleTree() = default;
  explicit TriangleTree(const core::TriMesh& surface);
  bool empty() const { return faces_.empty(); }
  // Distance (m) from p to the surface and the nearest point; +inf for an empty surface.
  double distance(const core::Vec3& p, core::Vec3* nearest = nullptr) const;

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1;  // children (inner node) or -1
    int begin = 0, end = 0;     // face range in faces_ (leaf)
  };
  int build(int begin, int end, std::vector<core::Vec3>& centroids);
  std::vector<core::Vec3> vertices_;
  std::vector<std::array<int, 3>> faces_;
  std::vector<Node> nodes_;
};

}  // namespace orosim::airway
