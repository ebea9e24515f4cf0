#include "registration/volume_transfer.h"

#include <Eigen/SparseCholesky>
#include <map>
#include <string>

#include "src/core/error.h"

namespace orosim::registration {

using core::Vec3;

std::vector<int> boundaryNodeIds(const core::VolumeMesh& mesh, const core::TriMesh& boundary) {
  std::map<std::array<double, 3>, int> byPosition;
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n)
    byPosition.emplace(std::array<double, 3>{mesh.nodes[n][0], mesh.nodes[n][1], mesh.nodes[n][2]}, static_cast<int>(n));
  std::vector<int> ids(boundary.vertices.size());
  for (std::size_t k = 0; k < boundary.vertices.size(); ++k) {
    const Vec3& v = boundary.vertices[k];
    const auto it = byPosition.find({v[0], v[1], v[2]});
    if (it == byPosition.end())
      throw InputError("boundary surface vertex " + std::to_string(k) + ": expected a node of the volume mesh at its position");
    ids[k] = it->second;
  }
  return ids;
}

VolumeTransferResult transferVolume(const core::VolumeMesh& templ, const std::vector<Vec3>& deformedBoundary) {
  templ.validate("volume transfer template mesh");
  VolumeTransferResult r;
  r.mesh = templ;
  r.boundaryNodes = boundaryNodeIds(templ, templ.boundarySurface());
  if (deformedBoundary.size() != r.boundaryNodes.size())
    throw InputError("volume transfer: expected " + std::to_string(r.boundaryNodes.size()) +
                     " deformed boundary vertices (one per boundarySurface() vertex), got " +
                     std::to_string(deformedBoundary.size()));
  const int N = static_cast<int>(templ.nodes.size());
  std::vector<int> unknown(N, -1);  // interior index or -1 on the boundary
  std::vector<Vec3> u(N, Vec3::Zero());
  std::vector<char> onBoundary(N, 0);
  for (std::size_t k = 0; k < r.boundaryNodes.size(); ++k) {
    const int n = r.boundaryNodes[k];
    onBoundary[n] = 1;
    u[n] = deformedBoundary[k] - templ.nodes[n];
    r.meanBoundaryDisplacement += u[n].norm();
  }
  r.meanBoundaryDisplacement /= static_cast<double>(std::max<std::size_t>(1, r.boundaryNodes.size()));
  int M = 0;
  for (int n = 0; n < N; ++n)
    if (!onBoundary[n]) unknown[n] = M++;
  if (M > 0) {
    // Graph Laplacian over node pairs sharing an element (each pair once).
    std::map<std::pair<int, int>, int> pairs;
    for (const core::Cell& c : templ.cells)
      for (int a = 0; a < c.size(); ++a)
        for (int b = a + 1; b < c.size(); ++b) pairs[{std::min(c[a], c[b]), std::max(c[a], c[b])}] = 1;
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(M, 3);
    for (const auto& [p, one] : pairs) {
      const int ij[2] = {p.first, p.second};
      for (int s = 0; s < 2; ++s) {
        const int i = ij[s], j = ij[1 - s];
        if (unknown[i] < 0) continue;
        trip.emplace_back(unknown[i], unknown[i], 1.0);
        if (unknown[j] >= 0)
          trip.emplace_back(unknown[i], unknown[j], -1.0);
        else
          rhs.row(unknown[i]) += u[j].transpose();
      }
    }
    Eigen::SparseMatrix<double> L(M, M);
    L.setFromTriplets(trip.begin(), trip.end());
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(L);
    if (ldlt.info() != Eigen::Success)
      throw NumericalError("volume transfer: the interior Laplacian is singular (an interior node set not connected to the boundary)");
    const Eigen::MatrixXd U = ldlt.solve(rhs);
    for (int n = 0; n < N; ++n)
      if (unknown[n] >= 0) {
        u[n] = U.row(unknown[n]).transpose();
        r.meanInteriorDisplacement += u[n].norm();
      }
    r.meanInteriorDisplacement /= M;
  }
  for (int n = 0; n < N; ++n) r.mesh.nodes[n] += u[n];
  return r;
}

TransferAndRepairResult transferAndRepair(const core::VolumeMesh& templ, const IcpAsapResult& icp, const core::TriMesh& target,
                                          const MeshRepairOptions& repair) {
  if (icp.levelVertices.empty()) throw InputError("transferAndRepair: the ICP result has no levels");
  TransferAndRepairResult r;
  for (int level = static_cast<int>(icp.levelVertices.size()) - 1; level >= 0; --level) {
    r.transfer = transferVolume(templ, icp.levelVertices[level]);
    r.repair = repairMesh(r.transfer.mesh, &target, repair);
    r.level = level;
    r.failingByLevel.push_back(r.repair.failingAfter);
    if (r.repair.passed()) break;
  }
  return r;
}

}  // namespace orosim::registration
