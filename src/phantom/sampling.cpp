#include "src/phantom/sampling.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>

#include "src/core/closest_point.h"
#include "src/core/element_shape.h"
#include "src/core/implicit_surface.h"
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

namespace {

// A grid's voxel->world affine must be axis-aligned (diagonal linear part) for the line
// voxelisation; returns its spacing.
Vec3 axisAlignedSpacing(const core::Image& grid, const char* what) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (r != c && grid.affine(r, c) != 0)
        throw InputError(std::string(what) + ": the grid's axes must be the world's (a diagonal voxel->world affine)");
  const Vec3 h(grid.affine(0, 0), grid.affine(1, 1), grid.affine(2, 2));
  if (!(h.minCoeff() > 0)) throw InputError(std::string(what) + ": the grid's spacing must be positive on every axis");
  return h;
}

// Twice the signed area of (lo, hi, p) with the edge's end points in a fixed order, so the
// two triangles sharing an edge evaluate exactly opposite values.
double edgeFunction(const Eigen::Vector2d& u, const Eigen::Vector2d& v, const Eigen::Vector2d& p) {
  const bool swap = v.x() < u.x() || (v.x() == u.x() && v.y() < u.y());
  const Eigen::Vector2d& lo = swap ? v : u;
  const Eigen::Vector2d& hi = swap ? u : v;
  const double e = (hi.x() - lo.x()) * (p.y() - lo.y()) - (hi.y() - lo.y()) * (p.x() - lo.x());
  return swap ? -e : e;
}

// The top-left rule of a counter-clockwise triangle: a point exactly on edge u -> v belongs
// to the triangle only for a left edge (going down) or a top edge (horizontal, going left).
bool topLeft(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return v.y() < u.y() || (v.y() == u.y() && v.x() < u.x());
}

}  // namespace

core::Image occupancy(const core::TriMesh& surface, const core::Image& grid, int sub) {
  const Vec3 h = axisAlignedSpacing(grid, "occupancy");
  if (sub < 1) throw InputError("occupancy: at least one line per voxel and axis (sub >= 1)");
  const Vec3 o = grid.affine.topRightCorner<3, 1>();
  const int nx = grid.dims[0] * sub, ny = grid.dims[1] * sub;
  const double dx = h.x() / sub, dy = h.y() / sub;
  const auto lineX = [&](int g) { return o.x() - 0.5 * h.x() + (g + 0.5) * dx; };
  const auto lineY = [&](int g) { return o.y() - 0.5 * h.y() + (g + 0.5) * dy; };
  // Crossings per line: z and +1 entering (face normal down), -1 leaving.
  std::vector<std::vector<std::pair<double, int>>> cross(std::size_t(nx) * ny);
  for (const auto& f : surface.faces) {
    Eigen::Vector2d p[3];
    double z[3];
    for (int k = 0; k < 3; ++k) p[k] = surface.vertices[f[k]].head<2>(), z[k] = surface.vertices[f[k]].z();
    const double area = edgeFunction(p[0], p[1], p[2]);
    if (area == 0) continue;  // seen edge-on: its edges belong to its neighbours
    const int delta = area > 0 ? -1 : +1;
    if (area < 0) std::swap(p[1], p[2]), std::swap(z[1], z[2]);  // counter-clockwise from here
    const double lo[2] = {std::min({p[0].x(), p[1].x(), p[2].x()}), std::min({p[0].y(), p[1].y(), p[2].y()})};
    const double hi[2] = {std::max({p[0].x(), p[1].x(), p[2].x()}), std::max({p[0].y(), p[1].y(), p[2].y()})};
    const int gx0 = std::max(0, static_cast<int>(std::ceil((lo[0] - lineX(0)) / dx))),
              gx1 = std::min(nx - 1, static_cast<int>(std::floor((hi[0] - lineX(0)) / dx)));
    const int gy0 = std::max(0, static_cast<int>(std::ceil((lo[1] - lineY(0)) / dy))),
              gy1 = std::min(ny - 1, static_cast<int>(std::floor((hi[1] - lineY(0)) / dy)));
    for (int gy = gy0; gy <= gy1; ++gy)
      for (int gx = gx0; gx <= gx1; ++gx) {
        const Eigen::Vector2d q(lineX(gx), lineY(gy));
        double w[3];
        bool in = true;
        for (int k = 0; k < 3 && in; ++k) {
          const Eigen::Vector2d &u = p[(k + 1) % 3], &v = p[(k + 2) % 3];  // the edge opposite corner k
          w[k] = edgeFunction(u, v, q);
          in = w[k] > 0 || (w[k] == 0 && topLeft(u, v));
        }
        if (!in) continue;
        const double sum = w[0] + w[1] + w[2];
        cross[std::size_t(gy) * nx + gx].push_back({(w[0] * z[0] + w[1] * z[1] + w[2] * z[2]) / sum, delta});
      }
  }
  core::Image out = grid;
  out.ncomp = 1;
  out.data.assign(grid.numVoxels(), 0.0f);
  const double weight = 1.0 / (sub * sub);
  const double z0 = o.z() - 0.5 * h.z();  // the lower face of voxel layer 0
  const int nz = grid.dims[2];
  for (int gy = 0; gy < ny; ++gy)
    for (int gx = 0; gx < nx; ++gx) {
      auto& c = cross[std::size_t(gy) * nx + gx];
      if (c.empty()) continue;
      std::sort(c.begin(), c.end());
      int winding = 0;
      for (std::size_t m = 0; m < c.size(); ++m) {
        winding += c[m].second;
        if (winding <= 0 || m + 1 == c.size()) continue;
        // Inside from c[m] to c[m + 1]: add the overlap with each voxel layer.
        const double a = (c[m].first - z0) / h.z(), b = (c[m + 1].first - z0) / h.z();
        for (int k = std::max(0, static_cast<int>(std::floor(a))); k < std::min(nz, static_cast<int>(std::floor(b)) + 1); ++k) {
          const double len = std::min(b, k + 1.0) - std::max(a, static_cast<double>(k));
          if (len > 0) out.at(gx / sub, gy / sub, k) += static_cast<float>(weight * len);
        }
      }
      if (winding != 0)
        throw InputError("occupancy: a line along z at (" + std::to_string(lineX(gx)) + ", " + std::to_string(lineY(gy)) +
                         ") mm crosses the surface " + std::to_string(c.size()) +
                         " times without coming back out; expected a closed, consistently outward surface");
    }
  return out;
}

void cineIntensities(core::Image& image, double sigma, std::mt19937& rng) {
  if (!(sigma >= 0)) throw InputError("cine intensities: the noise sigma must be >= 0");
  std::normal_distribution<double> rn(0, sigma > 0 ? sigma : 1);
  for (float& v : image.data) {
    const double s = kCineBackground + (kCineTissue - kCineBackground) * v;
    const double re = s + (sigma > 0 ? rn(rng) : 0.0), im = sigma > 0 ? rn(rng) : 0.0;
    v = static_cast<float>(std::lround(std::sqrt(re * re + im * im)));
  }
}

core::TriMesh isoSurface(const core::Image& image, double level) {
  const Vec3 h = axisAlignedSpacing(image, "iso-surface");
  if (image.ncomp != 1) throw InputError("iso-surface: a scalar image is needed, this one has " + std::to_string(image.ncomp) + " components");
  const auto& d = image.dims;
  if (std::min({d[0], d[1], d[2]}) < 2) throw InputError("iso-surface: at least 2 voxels per axis");
  bool any = false;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i) {
        if (!(image.at(i, j, k) > level)) continue;
        any = true;
        if (i == 0 || j == 0 || k == 0 || i == d[0] - 1 || j == d[1] - 1 || k == d[2] - 1)
          throw InputError("iso-surface: voxel (" + std::to_string(i) + " " + std::to_string(j) + " " + std::to_string(k) +
                           ") on the image's border is above the level " + std::to_string(level) +
                           "; the object would be cut open (enlarge the image)");
      }
  if (!any) throw InputError("iso-surface: no voxel is above the level " + std::to_string(level));
  const Vec3 o = image.affine.topRightCorner<3, 1>();
  const auto f = [&](const Vec3& x) {
    const Vec3 q = (x - o).cwiseQuotient(h);
    int i0[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
      if (q[a] < 0 || q[a] > d[a] - 1) return 1.0;  // outside the image: background
      i0[a] = std::min(static_cast<int>(q[a]), d[a] - 2);
      t[a] = q[a] - i0[a];
    }
    double v = 0;
    for (int c = 0; c < 8; ++c) {
      const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
      v += (di ? t[0] : 1 - t[0]) * (dj ? t[1] : 1 - t[1]) * (dk ? t[2] : 1 - t[2]) * image.at(i0[0] + di, i0[1] + dj, i0[2] + dk);
    }
    return level - v;
  };
  return core::meshImplicit(f, o, image.worldOf(d[0] - 1, d[1] - 1, d[2] - 1), h.minCoeff());
}

core::TriMesh segmentedSurface(const core::TriMesh& closedSurface, const Vec3& spacing, double cineNoise, std::mt19937& rng) {
  Eigen::AlignedBox3d box = core::boundingBox(closedSurface.vertices);
  box.extend(box.min() - 2 * spacing);
  box.extend(box.max() + 2 * spacing);
  core::Image img = occupancy(closedSurface, makeGrid(box, spacing, 1), 4);
  cineIntensities(img, cineNoise, rng);
  return isoSurface(img, 0.5 * (kCineBackground + kCineTissue));
}

core::TriMesh solidBehind(const core::TriMesh& sheet, double depth) {
  if (!(depth > 0)) throw InputError("solid behind a sheet: the depth must be positive");
  const int n = static_cast<int>(sheet.vertices.size());
  std::vector<Vec3> normal(n, Vec3::Zero());
  for (const auto& f : sheet.faces) {
    const Vec3 a = (sheet.vertices[f[1]] - sheet.vertices[f[0]]).cross(sheet.vertices[f[2]] - sheet.vertices[f[0]]);
    for (int v : f) normal[v] += a;
  }
  core::TriMesh out = sheet;
  for (int v = 0; v < n; ++v) {
    if (!(normal[v].norm() > 0)) throw InputError("solid behind a sheet: vertex " + std::to_string(v) + " has no normal (no face or zero area)");
    out.vertices.push_back(sheet.vertices[v] - depth * normal[v].normalized());
  }
  std::map<std::pair<int, int>, int> directed;  // edge (a, b) as the faces run it -> count
  for (const auto& f : sheet.faces) {
    out.faces.push_back({f[0] + n, f[2] + n, f[1] + n});
    for (int k = 0; k < 3; ++k) ++directed[{f[k], f[(k + 1) % 3]}];
  }
  for (const auto& [e, count] : directed) {
    if (directed.count({e.second, e.first})) continue;  // interior edge
    const int a = e.first, b = e.second;  // boundary edge a -> b: the wall runs it b -> a
    out.faces.push_back({b, a, a + n});
    out.faces.push_back({b, a + n, b + n});
  }
  return out;
}

core::TriMesh facingPart(const core::TriMesh& surface, const core::TriMesh& reference, double maxDistance, double maxAngleDeg) {
  const core::TriangleTree tree(reference);
  const double cosMax = std::cos(maxAngleDeg * M_PI / 180);
  const auto normalOf = [](const core::TriMesh& m, const std::array<int, 3>& f) {
    return Vec3((m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]));
  };
  std::vector<int> keep;
  for (std::size_t fi = 0; fi < surface.faces.size(); ++fi) {
    const auto& f = surface.faces[fi];
    const Vec3 c = (surface.vertices[f[0]] + surface.vertices[f[1]] + surface.vertices[f[2]]) / 3;
    const core::TriangleTree::Hit hit = tree.nearest(c);
    if (hit.face < 0 || hit.distance > maxDistance) continue;
    const Vec3 a = normalOf(surface, f), b = normalOf(reference, reference.faces[hit.face]);
    if (!(a.norm() > 0 && b.norm() > 0) || a.dot(b) < cosMax * a.norm() * b.norm()) continue;
    keep.push_back(static_cast<int>(fi));
  }
  return core::faceSubset(surface, keep);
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
