#include "src/phantom/sampling.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "src/core/element_shape.h"
#include "src/core/error.h"
#include "src/core/surface_ops.h"

namespace orosim::phantom {

using core::Vec3;

MeshLocator::MeshLocator(const core::VolumeMesh& mesh, const std::vector<Vec3>& nodes) : mesh_(mesh) {
  if (nodes.size() != mesh.nodes.size()) throw InputError("mesh locator: node positions for the wrong number of nodes");
  deformed_.nodes = nodes;
  deformed_.cells = mesh.cells;
  box_ = core::boundingBox(nodes);
  const int ne = static_cast<int>(mesh.cells.size());
  const double side = std::cbrt(box_.volume() / std::max(ne, 1)) * 2;
  for (int a = 0; a < 3; ++a) n_[a] = std::max(1, static_cast<int>(std::ceil(box_.sizes()[a] / side)));
  cell_ = box_.sizes().cwiseQuotient(n_.cast<double>());
  buckets_.assign(std::size_t(n_.prod()), {});
  for (int e = 0; e < ne; ++e) {
    Eigen::AlignedBox3d b;
    for (int a = 0; a < mesh.cells[e].size(); ++a) b.extend(nodes[mesh.cells[e].v[a]]);
    // Slightly grown: a hex face may bulge past its corners' box only by round-off here
    // (trilinear faces stay in the corners' convex hull).
    boxes_.push_back(Eigen::AlignedBox3d(b.min() - Vec3::Constant(1e-6), b.max() + Vec3::Constant(1e-6)));
    Eigen::Vector3i lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::clamp(static_cast<int>((b.min()[a] - box_.min()[a]) / cell_[a]), 0, n_[a] - 1);
      hi[a] = std::clamp(static_cast<int>((b.max()[a] - box_.min()[a]) / cell_[a]), 0, n_[a] - 1);
    }
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) buckets_[(std::size_t(k) * n_[1] + j) * n_[0] + i].push_back(e);
  }
}

std::optional<core::MaterialPoint> MeshLocator::locate(const Vec3& x) const {
  if (!box_.contains(x)) return std::nullopt;
  Eigen::Vector3i c;
  for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>((x[a] - box_.min()[a]) / cell_[a]), 0, n_[a] - 1);
  for (int e : buckets_[(std::size_t(c[2]) * n_[1] + c[1]) * n_[0] + c[0]]) {
    if (!boxes_[e].contains(x)) continue;
    Vec3 xi;
    if (core::mapToNatural(deformed_, e, x, xi) && core::insideReference(mesh_.cells[e].type, xi, 1e-9)) return core::MaterialPoint{e, xi};
  }
  return std::nullopt;
}

core::Image makeGrid(const Eigen::AlignedBox3d& box, const Vec3& spacing, int ncomp) {
  core::Image g;
  for (int a = 0; a < 3; ++a) {
    if (!(spacing[a] > 0)) throw InputError("voxel grid: spacing must be positive");
    g.dims[a] = std::max(1, static_cast<int>(std::ceil(box.sizes()[a] / spacing[a])) + 1);
  }
  g.ncomp = ncomp;
  g.spacing = spacing;
  g.affine.setIdentity();
  g.affine.topLeftCorner<3, 3>() = spacing.asDiagonal();
  g.affine.topRightCorner<3, 1>() = box.min();
  g.data.assign(g.numVoxels() * ncomp, 0.0f);
  return g;
}

Vec3 materialPosition(const core::VolumeMesh& mesh, const std::vector<Vec3>& nodes, const core::MaterialPoint& p) {
  Eigen::VectorXd N;
  Eigen::MatrixXd dN;
  const core::Cell& c = mesh.cells.at(p.element);
  core::shapeFunctions(c.type, p.xi, N, dN);
  Vec3 x = Vec3::Zero();
  for (int a = 0; a < c.size(); ++a) x += N[a] * nodes[c.v[a]];
  return x;
}

std::vector<std::optional<core::MaterialPoint>> voxelMaterialPoints(const core::VolumeMesh& mesh, const core::Image& grid) {
  const MeshLocator loc(mesh);
  std::vector<std::optional<core::MaterialPoint>> out(grid.numVoxels());
  for (int k = 0; k < grid.dims[2]; ++k)
    for (int j = 0; j < grid.dims[1]; ++j)
      for (int i = 0; i < grid.dims[0]; ++i) out[grid.index(i, j, k)] = loc.locate(grid.worldOf(i, j, k));
  return out;
}

core::Image occupancy(const core::VolumeMesh& mesh, const std::vector<Vec3>& nodes, const core::Image& grid, int sub) {
  const MeshLocator loc(mesh, nodes);
  core::Image out = grid;
  out.ncomp = 1;
  out.data.assign(grid.numVoxels(), 0.0f);
  const double w = 1.0 / (sub * sub * sub);
  for (int k = 0; k < grid.dims[2]; ++k)
    for (int j = 0; j < grid.dims[1]; ++j)
      for (int i = 0; i < grid.dims[0]; ++i) {
        double f = 0;
        for (int c = 0; c < sub; ++c)
          for (int b = 0; b < sub; ++b)
            for (int a = 0; a < sub; ++a) {
              const double di = (a + 0.5) / sub - 0.5, dj = (b + 0.5) / sub - 0.5, dk = (c + 0.5) / sub - 0.5;
              if (loc.locate(grid.worldOf(i + di, j + dj, k + dk))) f += w;
            }
        out.at(i, j, k) = static_cast<float>(f);
      }
  return out;
}

core::TriMesh partialSurface(const core::TriMesh& bone, const Vec3& direction, double missing, double outliers, double sigma,
                             std::mt19937& rng) {
  if (!(missing >= 0 && missing < 1) || !(outliers >= 0)) throw InputError("partial surface: missing must be in [0, 1), outliers >= 0");
  const int nv = static_cast<int>(bone.vertices.size());
  std::vector<double> proj(nv);
  for (int v = 0; v < nv; ++v) proj[v] = bone.vertices[v].dot(direction.normalized());
  std::vector<int> order(nv);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return proj[a] < proj[b]; });
  const int keep = static_cast<int>(std::lround((1 - missing) * nv));
  std::vector<int> newId(nv, -1);
  core::TriMesh out;
  std::normal_distribution<double> noise(0, sigma);
  std::vector<int> kept(order.begin(), order.begin() + keep);
  std::sort(kept.begin(), kept.end());
  for (int v : kept) {
    newId[v] = static_cast<int>(out.vertices.size());
    out.vertices.push_back(bone.vertices[v] + Vec3(noise(rng), noise(rng), noise(rng)));
  }
  for (const auto& f : bone.faces)
    if (newId[f[0]] >= 0 && newId[f[1]] >= 0 && newId[f[2]] >= 0) out.faces.push_back({newId[f[0]], newId[f[1]], newId[f[2]]});
  Eigen::AlignedBox3d box = core::boundingBox(bone.vertices);
  box.extend(box.min() - Vec3::Constant(5));
  box.extend(box.max() + Vec3::Constant(5));
  const int no = static_cast<int>(std::lround(outliers * keep));
  for (int i = 0; i < no; ++i) {
    Vec3 p;
    for (int a = 0; a < 3; ++a) p[a] = std::uniform_real_distribution<double>(box.min()[a], box.max()[a])(rng);
    out.vertices.push_back(p);
  }
  return out;
}

core::TriMesh noisySurface(const core::TriMesh& s, double sigma, std::mt19937& rng) {
  std::vector<Vec3> normal(s.vertices.size(), Vec3::Zero());
  for (const auto& f : s.faces) {
    const Vec3 n = (s.vertices[f[1]] - s.vertices[f[0]]).cross(s.vertices[f[2]] - s.vertices[f[0]]);
    for (int v : f) normal[v] += n;
  }
  core::TriMesh out = s;
  std::normal_distribution<double> noise(0, sigma);
  for (std::size_t v = 0; v < s.vertices.size(); ++v)
    if (normal[v].norm() > 0) out.vertices[v] += noise(rng) * normal[v].normalized();
  return out;
}

}  // namespace orosim::phantom
