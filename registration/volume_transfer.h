// Volume transfer (the second seed's "application of the computed deformation field to the
// inner nodes of the FE model via interpolation"): the boundary nodes of an FE mesh take the
// positions of the registered boundary surface and the interior nodes follow by harmonic
// interpolation of the boundary displacement,
//   sum_{j ~ i} (u_i - u_j) = 0 for every interior node i,  u = given on the boundary,
// where j ~ i when nodes i and j share an element (uniform weights). Affine boundary
// displacements are reproduced exactly when every interior node is the average of its
// neighbours in the rest mesh; otherwise the field is the smooth harmonic extension. Unit:
// that of the mesh (m for the template). transferAndRepair chains transfer and repair
// (registration/mesh_repair.h) over the levels of an ICP + ASAP registration.
#pragma once
#include <vector>

#include "registration/icp_asap.h"
#include "registration/mesh_repair.h"
#include "src/core/mesh.h"

namespace orosim::registration {

// The node id of each vertex of boundary = mesh.boundarySurface() (which copies node
// coordinates exactly). InputError naming the vertex when one matches no node.
std::vector<int> boundaryNodeIds(const core::VolumeMesh& mesh, const core::TriMesh& boundary);

struct VolumeTransferResult {
  core::VolumeMesh mesh;            // the template mesh with moved nodes (sets and fields kept)
  std::vector<int> boundaryNodes;   // node id of each boundary-surface vertex
  double meanBoundaryDisplacement = 0, meanInteriorDisplacement = 0;
};

// `deformedBoundary` holds the new positions of templ.boundarySurface()'s vertices, in order
// (its faces are not used). InputError when the vertex counts differ.
VolumeTransferResult transferVolume(const core::VolumeMesh& templ, const std::vector<core::Vec3>& deformedBoundary);

struct TransferAndRepairResult {
  VolumeTransferResult transfer;  // transfer.mesh is the repaired mesh
  MeshRepairReport repair;
  int level = -1;                 // the ICP level whose surface was used
  std::vector<int> failingByLevel;  // elements still failing after repair, per level tried
};

// Mesh-Match-and-Repair with a fallback: the surface of the most relaxed ICP level
// (icp.levelVertices, from registerIcpAsap on templ.boundarySurface()) is transferred into
// the volume and repaired against `target`; when elements still fail, the next stiffer
// level is tried, down to the first. Returns the first level that passes (or the stiffest,
// with its failing report). InputError when icp has no levels or the wrong vertex count.
TransferAndRepairResult transferAndRepair(const core::VolumeMesh& templ, const IcpAsapResult& icp, const core::TriMesh& target,
                                          const MeshRepairOptions& repair = {});

}  // namespace orosim::registration
