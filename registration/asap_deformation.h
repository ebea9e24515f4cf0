// As-Similar-As-Possible (ASAP) deformation of a triangle surface: ARAP's local/global
// scheme with a per-vertex scale. Each vertex i carries a similarity s_i R_i (R_i a rotation,
// s_i > 0) and the deformation x of the rest positions p pays
//
//   E_ASAP(x) = sum_i sum_{j in N(i)} w_ij |(x_i - x_j) - s_i R_i (p_i - p_j)|^2
//
// over the one-ring edges, with uniform weights (1) or cotangent weights
// (cot a_ij + cot b_ij) / 2, both normalised to mean 1 (cotangent weights of obtuse pairs are
// floored at 1e-3 of the mean so the Laplacian stays positive definite). A global similarity
// of the whole surface costs nothing.
//
// Soft surface constraints pull a point of the surface (barycentric on a face, or one vertex)
// towards a target point q, along the target normal n (point-to-plane) plus a fraction mu of
// the full distance (point-to-point):
//
//   E_corr(x) = (N / C) sum_c w_c [ (n_c . (B_c x - q_c))^2 + mu |B_c x - q_c|^2 ]
//
// (N vertices, C constraints: one correspondence weighs like one vertex whatever C is). A
// solve minimises wCorr E_corr + wAsap E_ASAP by alternating the local step (per-vertex best
// similarity of the current one-ring by SVD) and the global step (one sparse 3N x 3N linear
// least-squares solve, Eigen SimplicialLDLT). Unit: that of the inputs.
#pragma once
#include <Eigen/Core>
#include <array>
#include <vector>

#include "src/core/mesh.h"

namespace orosim::registration {

// x -> s R x + t.
struct Similarity {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double s = 1;
  core::Vec3 t = core::Vec3::Zero();
  core::Vec3 operator()(const core::Vec3& x) const { return s * (R * x) + t; }
};

// The rotation R (det +1) and scale s minimising sum w |e'_k - s R e_k|^2 given the
// cross-covariance S = sum w e'_k e_k^T and the source moment m = sum w |e_k|^2 (Umeyama).
// s = 1 when allowScale is false or m = 0.
void bestRotationScale(const Eigen::Matrix3d& S, double m, bool allowScale, Eigen::Matrix3d& R, double& s);
// The similarity (or rigid motion, allowScale false) taking p onto q in weighted least
// squares (Umeyama 1991). InputError when the sizes differ or fewer than 3 points are given.
Similarity fitSimilarity(const std::vector<core::Vec3>& p, const std::vector<core::Vec3>& q,
                         const std::vector<double>& weights = {}, bool allowScale = true);

enum class EdgeWeights { Uniform, Cotangent };

// A point sum_k b[k] x_{v[k]} of the deformed surface and where it should go.
struct SurfaceConstraint {
  std::array<int, 3> v{};
  core::Vec3 b = core::Vec3(1, 0, 0);  // barycentric weights (a vertex: (1, 0, 0))
  core::Vec3 target = core::Vec3::Zero();
  core::Vec3 normal = core::Vec3::Zero();  // unit, for the point-to-plane term
  double weight = 1;
};

struct AsapSolveOptions {
  double wCorr = 1;
  double wAsap = 1;
  double pointToPoint = 0.1;    // mu
  int localGlobalIterations = 2;
  bool allowScale = true;       // false: ARAP
};

class AsapDeformation {
 public:
  // InputError naming the surface when it is empty, has bad indices or non-finite vertices.
  explicit AsapDeformation(const core::TriMesh& rest, EdgeWeights weights = EdgeWeights::Cotangent);
  std::size_t numVertices() const { return rest_.size(); }
  // From the current positions x, `localGlobalIterations` local/global rounds. Throws
  // InputError for a constraint with a bad vertex id and NumericalError when the system is
  // singular (no constraint and wCorr or mu zero).
  std::vector<core::Vec3> solve(const std::vector<core::Vec3>& x, const std::vector<SurfaceConstraint>& constraints,
                                const AsapSolveOptions& options) const;
  // E_ASAP(x) with each vertex's best similarity, and the scales s_i of those similarities.
  double energy(const std::vector<core::Vec3>& x, bool allowScale = true, std::vector<double>* scales = nullptr) const;

 private:
  struct Edge {
    int j;
    double w;
  };
  // Per vertex, best s_i R_i for the current positions.
  std::vector<Eigen::Matrix3d> localStep(const std::vector<core::Vec3>& x, bool allowScale, std::vector<double>* scales) const;
  std::vector<core::Vec3> rest_;
  std::vector<std::vector<Edge>> ring_;  // one-ring with weights, per vertex
};

}  // namespace orosim::registration
