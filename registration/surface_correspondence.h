// Closest-point correspondences between a (deformed) template surface and a target surface
// for ICP, in both directions:
//   forward   each template vertex -> its closest point on the target, normal = the target
//             face's normal there;
//   backward  each target vertex -> its closest point on the template (a barycentric point of
//             one template face), normal = the target vertex normal (area-weighted).
// A pair is rejected when its distance exceeds both k times the median distance of its
// direction and a floor (by default twice the template's mean edge length: once most of the
// surface fits, the median is tiny and would otherwise reject the parts still on their way),
// or
// when the template and target normals differ by more than maxNormalAngleDeg (so the
// opposite side of a thin part is never matched). Both surfaces must be oriented outward
// (counter-clockwise seen from outside). Unit: that of the inputs.
#pragma once
#include <string>
#include <vector>

#include "registration/asap_deformation.h"
#include "src/core/closest_point.h"
#include "src/core/mesh.h"

namespace orosim::registration {

// Unit area-weighted vertex normals (zero for a vertex of zero-area faces only).
std::vector<core::Vec3> vertexNormals(const core::TriMesh& m);
// Unit face normals (zero for a zero-area face).
std::vector<core::Vec3> faceNormals(const core::TriMesh& m);

// InputError naming `what` when m is invalid, has no faces, or is closed and oriented inward.
void requireOutward(const core::TriMesh& m, const std::string& what);

struct CorrespondenceOptions {
  bool symmetric = true;           // false: forward pairs only
  double rejectFactor = 3.0;       // k: distance > k * median is rejected (<= 0: keep all)
  double rejectFloor = -1;         // never reject closer pairs (input unit; < 0: 2 x mean edge)
  double maxNormalAngleDeg = 60;   // >= 180: no normal test
  // Backward pairs from at most this many target vertices per template vertex (a regular
  // stride through a much denser target, e.g. a 54k-vertex segmented airway against the
  // template's 4k); <= 0: every target vertex.
  double maxBackwardPerVertex = 2.0;
};

struct CorrespondenceStats {
  int forward = 0, backward = 0;  // pairs kept
  int rejectedDistance = 0, rejectedNormal = 0;
  double medianForward = 0, medianBackward = 0;
  double meanForward = 0, meanBackward = 0;  // over kept pairs
};

// The target with what the queries need, built once per registration.
class TargetSurface {
 public:
  explicit TargetSurface(const core::TriMesh& target);  // InputError as requireOutward
  const core::TriMesh& mesh() const { return mesh_; }
  const core::TriangleTree& tree() const { return tree_; }
  const std::vector<core::Vec3>& vertexNormals() const { return vertexNormals_; }
  const std::vector<core::Vec3>& faceNormals() const { return faceNormals_; }

 private:
  core::TriMesh mesh_;
  core::TriangleTree tree_;
  std::vector<core::Vec3> vertexNormals_, faceNormals_;
};

// Pairs as constraints on the template's vertices (SurfaceConstraint::v index `current`'s
// vertices, weight 1). `current` is the template in its present shape.
std::vector<SurfaceConstraint> findCorrespondences(const core::TriMesh& current, const TargetSurface& target,
                                                   const CorrespondenceOptions& options, CorrespondenceStats* stats = nullptr);

}  // namespace orosim::registration
