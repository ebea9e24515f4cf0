// Surface registration of a template to a target by ICP with an As-Similar-As-Possible
// regulariser (the first seed's E1 = wCorr E_corr + wASAP E_ASAP): each iteration finds
// symmetric closest-point pairs with rejection (registration/surface_correspondence.h) and
// moves the template by one local/global ASAP solve with point-to-plane (plus a little
// point-to-point) correspondence terms (registration/asap_deformation.h). Coarse to fine:
// the ASAP weight runs through a schedule from stiff to relaxed, each level iterating until
// no vertex moves more than `tolerance` times the target's bounding-box diagonal.
//
// A similarity pre-alignment (alignSimilarity) brings the template near the target first:
// centroids and principal axes (the four proper sign choices, each refined by similarity
// ICP, the one with the smallest mean symmetric distance kept), then symmetric
// point-to-point similarity ICP (Umeyama fits). An orientation search (axisRotations) adds
// the 24 axis-aligned rotations as candidates, screened on point samples, the best refined.
// Unit: that of the inputs (mm for MRI data).
#pragma once
#include <vector>

#include "registration/asap_deformation.h"
#include "registration/surface_correspondence.h"
#include "src/core/mesh.h"

namespace orosim::registration {

struct IcpAsapOptions {
  std::vector<double> asapSchedule = {10, 3, 1, 0.3, 0.1};  // wASAP per level, stiff -> relaxed
  double wCorr = 1;
  int iterationsPerLevel = 10;
  double tolerance = 1e-4;      // relative to the target's bounding-box diagonal
  double pointToPoint = 0.1;    // mu of AsapSolveOptions
  int localGlobalIterations = 2;
  bool allowScale = true;       // false: ARAP instead of ASAP
  EdgeWeights edgeWeights = EdgeWeights::Cotangent;
  CorrespondenceOptions correspondence;
};

struct IcpIteration {
  int level = 0;
  double wAsap = 0;
  CorrespondenceStats pairs;  // before this iteration's solve
  double maxMove = 0;         // largest vertex displacement of the solve
};

struct IcpAsapResult {
  core::TriMesh surface;             // the template's connectivity, deformed
  std::vector<IcpIteration> history;
  std::vector<double> scales;        // final per-vertex ASAP scales s_i
  std::vector<std::vector<core::Vec3>> levelVertices;  // the surface at the end of each level
};

// InputError when a surface is empty or invalid, the schedule is empty or has a weight <= 0,
// or wCorr <= 0.
IcpAsapResult registerIcpAsap(const core::TriMesh& templ, const core::TriMesh& target, const IcpAsapOptions& options = {});

struct SimilarityIcpOptions {
  bool principalAxes = true;  // false: start from the identity
  // Orientation search: the 24 rotations that map the coordinate axes onto each other (quarter
  // and half turns: another lab's MRI axes), about the centroids with the RMS radii's scale,
  // are candidates too (with the principal axes' or the identity). Every candidate is screened
  // by a similarity ICP of `searchPoints` farthest-point samples of each surface to the other
  // surface (at most `searchIterations` fits), and the one with the smallest mean symmetric
  // sample distance is refined by the full ICP; without principalAxes, a winner that keeps the
  // moving surface's axes (nearestAxisRotation the identity) is refined from the identity, as
  // without the search.
  bool axisRotations = false;
  int searchPoints = 300;
  int searchIterations = 20;
  bool allowScale = true;     // false: rigid
  int maxIterations = 60;
  double tolerance = 1e-7;    // stop when the mean distance changes by less (relative) or is 1e-12 of the diagonal
  // Symmetric pairs, 3 x median distance rejection above the default floor, and a laxer
  // normal test than ICP + ASAP's (90 deg: the start may be turned). Named members: the
  // positional {true, 3.0, 90} this replaced put the 90 into rejectFloor (no pair closer than
  // 90 mm was ever rejected, and the normal limit stayed 60 deg).
  CorrespondenceOptions correspondence = [] {
    CorrespondenceOptions c;
    c.symmetric = true;
    c.rejectFactor = 3.0;
    c.maxNormalAngleDeg = 90;
    return c;
  }();
};

struct SimilarityIcpResult {
  Similarity transform;       // moving -> target
  double meanDistance = 0;    // mean symmetric vertex distance after alignment
  int iterations = 0;         // similarity fits of the chosen start
  Similarity start;           // the chosen start (candidate) before ICP
  int candidates = 1;         // starts tried
  double searchScore = -1;    // orientation search: the chosen candidate's screening score (mean sample distance); -1 without
};

// The 24 proper rotations that permute the coordinate axes and flip their signs (det +1), the
// identity first.
std::vector<Eigen::Matrix3d> axisRotations();
// The one of them nearest R (largest trace of Q^T R): the quarter and half turns in R.
Eigen::Matrix3d nearestAxisRotation(const Eigen::Matrix3d& R);

SimilarityIcpResult alignSimilarity(const core::TriMesh& moving, const core::TriMesh& target,
                                    const SimilarityIcpOptions& options = {});
core::TriMesh transformed(const core::TriMesh& m, const Similarity& T);

}  // namespace orosim::registration
