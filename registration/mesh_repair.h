// FE mesh repair by node relaxation (the second seed's repair step: every element must meet
// the minimum quality the FE solver accepts). An element passes when it is not inverted
// (ElementQuality::inverted) and
//   shape >= floors.shape and scaledJacobian >= floors.scaledJacobian (src/core/quality.h),
// optionally also jacobianRatio >= floors.jacobianRatio (off by default: the generated
// template's hexes have Jacobian ratios 0.48..0.81, 556 of 720 under HyperWorks' 0.7) and
// aspectRatio <= floors.aspectRatio; summarised by its score min(shape / floor,
// scaledJacobian / floor, ...) (>= 1 passes; < 0 when inverted). The search itself uses the
// corner-matrix part of the score (shape and scaled Jacobian), which stays continuous
// through inversion.
//
// Each sweep visits the nodes of the failing elements (growing by one ring of neighbours
// when a sweep fixes nothing) and moves each by a compass search (the step to its
// neighbours' centroid, then six axis steps halved on failure) that lowers the penalty
// sum max(0, 1.2 - score)^2 of the elements around it: local smoothing where it helps,
// untangling where an element is inverted. A sweep that fixes nothing is followed by a
// harmonic smoothing of the patch's interior nodes as a whole (kept when it lowers the
// penalty), which frees node clusters the one-node search cannot. Surface nodes move only when a target surface is given, and stay within
// `surfaceTolerance` of it (a trial farther away is pulled back to that distance along its
// offset from the nearest surface point). After every element passes, `polishSweeps` sweeps
// over all free nodes raise the mean score around each node while every element around it
// keeps passing (5 % margin). Unit: that of the mesh.
#pragma once
#include "src/core/mesh.h"
#include "src/core/quality.h"

namespace orosim::registration {

struct MeshRepairOptions {
  core::QualityFloors floors;
  bool checkJacobianRatio = false; // also require jacobianRatio >= floors.jacobianRatio
  bool checkAspectRatio = false;   // also require aspectRatio <= floors.aspectRatio
  double surfaceTolerance = 1e-4;  // mesh unit (0.1 mm for a mesh in m)
  int maxSweeps = 60;
  int maxStalledSweeps = 8;        // give up after this many sweeps at maxRing fixing nothing
  int polishSweeps = 3;
  int maxRing = 3;                 // widest neighbourhood around the failing elements
  int maxEvaluationsPerNode = 60;  // compass-search budget of one node visit
};

struct MeshRepairReport {
  core::QualitySummary before, after;
  int failingBefore = 0, failingAfter = 0;
  int sweeps = 0, nodeMoves = 0, patchSmoothings = 0;
  double maxSurfaceDistance = 0;  // of the surface nodes the repair moved, to the target
  bool passed() const { return failingAfter == 0; }
};

// >= 1 when the element passes the floors.
double elementScore(const core::ElementQuality& q, const MeshRepairOptions& options);

// Repairs `mesh` in place. `target` (may be null: surface nodes stay fixed) is the surface
// the boundary nodes must stay near. The report says whether every element passes; the
// caller decides whether a failure is an error (requireRepaired).
MeshRepairReport repairMesh(core::VolumeMesh& mesh, const core::TriMesh* target, const MeshRepairOptions& options = {});
// NumericalError naming the worst remaining elements unless the report passed.
void requireRepaired(const MeshRepairReport& report, const std::string& what);

}  // namespace orosim::registration
