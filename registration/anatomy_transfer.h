// Anatomy transfer (the first seed's second step): a structure-preserving free-form
// deformation of a whole subgroup of template components, constrained to the correspondences
// of the first step (ICP + ASAP for soft tissue, CPD for bones). The unknowns are the
// positions x of every vertex of every part of the subgroup (surface vertices, FE nodes);
// the rest positions are p. The energy is
//
//   E2 = wCorr sum_c w_c |x_v(c) - q_c|^2                         (ECorr': soft correspondences)
//      + wSmooth sum_(i,j) w_ij |(x_i - x_j) - (p_i - p_j)|^2        (ESmooth: smooth displacement)
//      + wShape  sum_(i,j) w_ij s_ij |(x_i - x_j) - T_i (p_i - p_j)|^2  (EShape: local similarity / rigidity)
//      + wPrior  sum_i |x_i - S(p_i)|^2                            (a weak pull to the group's best similarity)
//
// over the edges (i, j) of every part (surface edges; for FE meshes every node pair sharing an
// element, so the edge set of each element keeps its shape: the element-quality term, weighted
// by `elementWeight` through s_ij) and the links between parts: each vertex is linked to the
// nearest vertex of every other part of the subgroup within `linkRadius`, so neighbouring
// structures move together and keep their relative posture (a part without its own target,
// e.g. the pharyngeal wall, follows its neighbours). Edge weights are w_ij = (h / |p_i - p_j|)^2
// (h the mean edge length of the subgroup: the energy measures relative edge change); links
// weigh `linkWeight`. T_i is the best similarity (or rotation, allowScale false) of vertex i's
// edges, and S the similarity fitted to all correspondences. Solved by local/global
// iterations (each global step one sparse SPD solve with three right-hand sides, the matrix
// factored once). Unit: that of the inputs (mm in the pipeline).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "registration/asap_deformation.h"
#include "src/core/mesh.h"

namespace orosim::registration {

struct TransferPart {
  std::string name;
  std::vector<core::Vec3> rest;
  std::vector<std::array<int, 2>> edges;  // vertex pairs within the part
  bool volumetric = false;                 // FE mesh: its edges carry the element-quality weight
  // Correspondences: vertex, target position and weight.
  std::vector<int> corrVertex;
  std::vector<core::Vec3> corrTarget;
  std::vector<double> corrWeight;  // empty: 1 each
  // When set, the part's correspondence targets are re-projected after every global step to
  // the closest point of this surface (not owned): the vertices may slide along the target,
  // so the element-quality term, not the first step's tangential placement, decides where
  // they sit on it.
  const core::TriMesh* slideOn = nullptr;

  static TransferPart fromSurface(const std::string& name, const core::TriMesh& m);
  static TransferPart fromVolume(const std::string& name, const core::VolumeMesh& m);
};

struct AnatomyTransferOptions {
  double wCorr = 100;
  double wSmooth = 0.1;
  double wShape = 1;
  double wPrior = 1e-4;
  double elementWeight = 4;  // extra factor on the EShape weight of FE element edges
  double linkRadius = 10;    // input unit
  double linkWeight = 1;
  bool allowScale = true;    // EShape with local similarities (false: local rotations)
  int maxIterations = 20;
  double tolerance = 1e-4;   // stop when no vertex moves more than this times the group's bounding-box diagonal
};

struct AnatomyTransferResult {
  std::vector<std::vector<core::Vec3>> deformed;  // per part
  Similarity prior;                               // the group's best similarity (rest -> target)
  int iterations = 0;
  int links = 0;                                  // inter-part edges
  std::vector<double> energy;                     // E2 after each global step
  double correspondenceRms = 0;                   // rms |x_v - q_c| at the end
};

// InputError naming the part when an edge or correspondence refers to a missing vertex, a
// weight is negative or non-finite, or the subgroup has fewer than 3 correspondences in all.
AnatomyTransferResult transferAnatomy(const std::vector<TransferPart>& parts, const AnatomyTransferOptions& options = {});

// Moving points with a deformation known at sample points (rest p_k -> deformed x_k): the
// moving-least-squares affine map at each query q, weights 1 / (|q - p_k|^2 + h^2)^2, exact
// for an affine deformation, local near the samples and a smooth blend far from them.
class PointTransfer {
 public:
  // InputError when the lists differ in size or hold fewer than 4 points. h: input unit.
  PointTransfer(std::vector<core::Vec3> rest, std::vector<core::Vec3> deformed, double h);
  core::Vec3 operator()(const core::Vec3& q) const;
  // The affine map's linear part at q (its inverse transpose carries normals).
  Eigen::Matrix3d jacobian(const core::Vec3& q) const;
  // Smallest distance from q to a rest sample.
  double distance(const core::Vec3& q) const;

 private:
  void fit(const core::Vec3& q, Eigen::Matrix3d& A, core::Vec3& b) const;
  std::vector<core::Vec3> rest_, deformed_;
  double h2_;
};

// The per-element affine deformation gradient (least squares over the element's nodes) at
// each cell of `rest` moved to `deformedNodes`; exact for an affine node map.
std::vector<Eigen::Matrix3d> elementDeformationGradients(const core::VolumeMesh& rest, const std::vector<core::Vec3>& deformedNodes);

}  // namespace orosim::registration
