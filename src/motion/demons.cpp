#include "src/motion/demons.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>

#include "src/core/error.h"

namespace orosim::motion {

namespace {

// A scalar or 3-vector field on an index grid, voxel units (no affine).
struct Grid {
  int nx = 0, ny = 0, nz = 0;
  std::size_t size() const { return std::size_t(nx) * ny * nz; }
  std::size_t at(int i, int j, int k) const { return (std::size_t(k) * ny + j) * nx + i; }
};

using Scalar = std::vector<float>;
struct Vector {
  Scalar c[3];
  explicit Vector(std::size_t n = 0) {
    for (auto& a : c) a.assign(n, 0.0f);
  }
};

double sampleScalar(const Grid& g, const Scalar& f, double x, double y, double z) {
  x = std::clamp(x, 0.0, double(g.nx - 1));
  y = std::clamp(y, 0.0, double(g.ny - 1));
  z = std::clamp(z, 0.0, double(g.nz - 1));
  const int i = std::min(int(x), std::max(g.nx - 2, 0)), j = std::min(int(y), std::max(g.ny - 2, 0)),
            k = std::min(int(z), std::max(g.nz - 2, 0));
  const double fx = x - i, fy = y - j, fz = z - k;
  const int i1 = std::min(i + 1, g.nx - 1), j1 = std::min(j + 1, g.ny - 1), k1 = std::min(k + 1, g.nz - 1);
  const double c00 = f[g.at(i, j, k)] * (1 - fx) + f[g.at(i1, j, k)] * fx;
  const double c10 = f[g.at(i, j1, k)] * (1 - fx) + f[g.at(i1, j1, k)] * fx;
  const double c01 = f[g.at(i, j, k1)] * (1 - fx) + f[g.at(i1, j, k1)] * fx;
  const double c11 = f[g.at(i, j1, k1)] * (1 - fx) + f[g.at(i1, j1, k1)] * fx;
  return (c00 * (1 - fy) + c10 * fy) * (1 - fz) + (c01 * (1 - fy) + c11 * fy) * fz;
}

// s(x) + s(x + s(x)): the displacement of phi o phi for phi = id + s.
Vector composeSelf(const Grid& g, const Vector& s) {
  Vector out(g.size());
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t v = g.at(i, j, k);
        const double x = i + s.c[0][v], y = j + s.c[1][v], z = k + s.c[2][v];
        for (int a = 0; a < 3; ++a) out.c[a][v] = float(s.c[a][v] + sampleScalar(g, s.c[a], x, y, z));
      }
  return out;
}

Vector expMap(const Grid& g, const Vector& v, int n) {
  Vector s = v;
  const float scale = float(std::ldexp(1.0, -n));
  for (auto& a : s.c)
    for (float& x : a) x *= scale;
  for (int it = 0; it < n; ++it) s = composeSelf(g, s);
  return s;
}

void smooth1d(const Grid& g, Scalar& f, double sigma, int axis) {
  if (!(sigma > 0)) return;
  const int r = std::max(1, int(std::ceil(3 * sigma)));
  std::vector<double> w(2 * r + 1);
  double sum = 0;
  for (int t = -r; t <= r; ++t) sum += w[t + r] = std::exp(-0.5 * t * t / (sigma * sigma));
  for (double& x : w) x /= sum;
  const int n[3] = {g.nx, g.ny, g.nz};
  const int len = n[axis];
  std::vector<double> line(len);
  const std::size_t stride = axis == 0 ? 1 : axis == 1 ? std::size_t(g.nx) : std::size_t(g.nx) * g.ny;
  const int o1 = axis == 0 ? 1 : 0, o2 = axis == 2 ? 1 : 2;
  for (int b = 0; b < n[o2]; ++b)
    for (int a = 0; a < n[o1]; ++a) {
      int idx[3] = {0, 0, 0};
      idx[o1] = a;
      idx[o2] = b;
      idx[axis] = 0;
      const std::size_t base = g.at(idx[0], idx[1], idx[2]);
      for (int t = 0; t < len; ++t) line[t] = f[base + t * stride];
      for (int t = 0; t < len; ++t) {
        double acc = 0;
        for (int q = -r; q <= r; ++q) acc += w[q + r] * line[std::clamp(t + q, 0, len - 1)];
        f[base + t * stride] = float(acc);
      }
    }
}

void smooth(const Grid& g, Scalar& f, double sigma) {
  for (int a = 0; a < 3; ++a) smooth1d(g, f, sigma, a);
}

Scalar warp(const Grid& g, const Scalar& m, const Vector& s) {
  Scalar out(g.size());
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t v = g.at(i, j, k);
        out[v] = float(sampleScalar(g, m, i + s.c[0][v], j + s.c[1][v], k + s.c[2][v]));
      }
  return out;
}

double gradientAt(const Grid& g, const Scalar& f, int i, int j, int k, int axis) {
  int lo[3] = {i, j, k}, hi[3] = {i, j, k};
  const int n[3] = {g.nx, g.ny, g.nz};
  lo[axis] = std::max(0, lo[axis] - 1);
  hi[axis] = std::min(n[axis] - 1, hi[axis] + 1);
  const int d = hi[axis] - lo[axis];
  return d ? (f[g.at(hi[0], hi[1], hi[2])] - f[g.at(lo[0], lo[1], lo[2])]) / double(d) : 0.0;
}

// Coarse grid of half the size: coarse voxel I sits at fine index 2 I + 1/2.
Grid coarser(const Grid& g) { return {std::max(2, (g.nx + 1) / 2), std::max(2, (g.ny + 1) / 2), std::max(2, (g.nz + 1) / 2)}; }

Scalar restrictScalar(const Grid& fine, const Scalar& f, const Grid& coarse) {
  Scalar s = f;
  smooth(fine, s, 1.0);
  Scalar out(coarse.size());
  for (int k = 0; k < coarse.nz; ++k)
    for (int j = 0; j < coarse.ny; ++j)
      for (int i = 0; i < coarse.nx; ++i) out[coarse.at(i, j, k)] = float(sampleScalar(fine, s, 2 * i + 0.5, 2 * j + 0.5, 2 * k + 0.5));
  return out;
}

Vector restrictVector(const Grid& fine, const Vector& v, const Grid& coarse) {
  Vector out(coarse.size());
  for (int a = 0; a < 3; ++a) {
    out.c[a] = restrictScalar(fine, v.c[a], coarse);
    for (float& x : out.c[a]) x *= 0.5f;
  }
  return out;
}

Vector prolongVector(const Grid& coarse, const Vector& v, const Grid& fine) {
  Vector out(fine.size());
  for (int k = 0; k < fine.nz; ++k)
    for (int j = 0; j < fine.ny; ++j)
      for (int i = 0; i < fine.nx; ++i)
        for (int a = 0; a < 3; ++a)
          out.c[a][fine.at(i, j, k)] = float(2.0 * sampleScalar(coarse, v.c[a], (i - 0.5) / 2, (j - 0.5) / 2, (k - 0.5) / 2));
  return out;
}

double meanSquared(const Scalar& a, const Scalar& b) {
  double s = 0;
  for (std::size_t v = 0; v < a.size(); ++v) s += double(a[v] - b[v]) * (a[v] - b[v]);
  return s / double(a.size());
}

// One level of demons iterations on v (voxel units of this level).
int demonsLevel(const Grid& g, const Scalar& F, const Scalar& M, Vector& v, const DemonsOptions& o, double& e0, double& e1) {
  const double K = o.maxStep * o.maxStep;
  std::vector<float> gF[3];
  for (int a = 0; a < 3; ++a) gF[a].resize(g.size());
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        for (int a = 0; a < 3; ++a) gF[a][g.at(i, j, k)] = float(gradientAt(g, F, i, j, k, a));
  double previous = -1;
  int it = 0;
  for (; it < o.iterations; ++it) {
    const Vector s = expMap(g, v, o.squaringSteps);
    const Scalar Mw = warp(g, M, s);
    const double err = meanSquared(F, Mw);
    if (it == 0) e0 = err;
    e1 = err;
    if (previous > 0 && std::abs(previous - err) < o.tolerance * previous) break;
    previous = err;
    Vector u(g.size());
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const std::size_t p = g.at(i, j, k);
          const double diff = F[p] - Mw[p];
          double J[3], jj = 0;
          for (int a = 0; a < 3; ++a) {
            J[a] = 0.5 * (gF[a][p] + gradientAt(g, Mw, i, j, k, a));
            jj += J[a] * J[a];
          }
          const double den = jj + diff * diff / K;
          if (den < 1e-12) continue;
          for (int a = 0; a < 3; ++a) u.c[a][p] = float(diff * J[a] / den);
        }
    for (auto& c : u.c) smooth(g, c, o.fluidSigma);
    for (int a = 0; a < 3; ++a) {
      for (std::size_t p = 0; p < g.size(); ++p) v.c[a][p] += u.c[a][p];
      smooth(g, v.c[a], o.diffusionSigma);
    }
  }
  return it;
}

Grid gridOf(const core::Image& im) { return {im.dims[0], im.dims[1], im.dims[2]}; }

}  // namespace

void gaussianSmooth(core::Image& image, double sigma) {
  const Grid g = gridOf(image);
  for (int c = 0; c < image.ncomp; ++c) {
    Scalar f(image.data.begin() + std::ptrdiff_t(c * g.size()), image.data.begin() + std::ptrdiff_t((c + 1) * g.size()));
    smooth(g, f, sigma);
    std::copy(f.begin(), f.end(), image.data.begin() + std::ptrdiff_t(c * g.size()));
  }
}

DisplacementField exponentialMap(const DisplacementField& v, int n) {
  const core::Image& im = v.image();
  const Grid g = gridOf(im);
  const Eigen::Matrix3d A = im.affine.topLeftCorner<3, 3>(), Ai = A.inverse();
  Vector vv(g.size());
  for (std::size_t p = 0; p < g.size(); ++p) {
    const Vec3 x = Ai * Vec3(im.data[p], im.data[g.size() + p], im.data[2 * g.size() + p]);
    for (int a = 0; a < 3; ++a) vv.c[a][p] = float(x[a]);
  }
  const Vector s = expMap(g, vv, n);
  core::Image out = im;
  for (std::size_t p = 0; p < g.size(); ++p) {
    const Vec3 x = A * Vec3(s.c[0][p], s.c[1][p], s.c[2][p]);
    for (int a = 0; a < 3; ++a) out.data[a * g.size() + p] = float(x[a]);
  }
  return DisplacementField(std::move(out), v.name() + " exp");
}

core::Image warpImage(const core::Image& image, const DisplacementField& s) {
  if (image.ncomp != 1) throw InputError("warpImage: expected a scalar image");
  const Eigen::Matrix4d inv = image.affine.inverse();
  const Grid g = gridOf(image);
  const Scalar f(image.data.begin(), image.data.end());
  core::Image out = image;
  out.dims = s.dims();
  out.affine = s.image().affine;
  out.data.assign(out.numVoxels(), 0.0f);
  for (int k = 0; k < out.dims[2]; ++k)
    for (int j = 0; j < out.dims[1]; ++j)
      for (int i = 0; i < out.dims[0]; ++i) {
        const Vec3 x = s.worldOf(i, j, k) + s.voxel(i, j, k);
        const Vec3 p = (inv * x.homogeneous()).head<3>();
        out.at(i, j, k) = float(sampleScalar(g, f, p[0], p[1], p[2]));
      }
  return out;
}

DemonsResult logDomainDemons(const core::Image& fixed, const core::Image& moving, const DemonsOptions& o,
                             const DisplacementField* initialVelocity) {
  core::validateImage(fixed, "demons fixed image");
  core::validateImage(moving, "demons moving image");
  if (fixed.ncomp != 1 || moving.ncomp != 1) throw InputError("demons: fixed and moving images must be scalar volumes");
  if (fixed.dims != moving.dims || (fixed.affine - moving.affine).cwiseAbs().maxCoeff() > 1e-6)
    throw InputError("demons: the fixed and moving volumes must share one grid");
  for (int a = 0; a < 3; ++a)
    if (fixed.dims[a] < 4) throw InputError("demons: at least 4 voxels per axis");
  if (o.levels < 1 || o.iterations < 1 || !(o.maxStep > 0) || o.squaringSteps < 0 || !(o.fluidSigma >= 0) || !(o.diffusionSigma >= 0))
    throw InputError("demons: levels and iterations >= 1, maxStep > 0, sigmas >= 0");
  const Grid g0 = gridOf(fixed);
  // Normalise to the fixed image's 1st-99th percentile range.
  std::vector<float> sorted(fixed.data);
  std::sort(sorted.begin(), sorted.end());
  const double lo = sorted[sorted.size() / 100], hi = sorted[sorted.size() * 99 / 100];
  const double range = hi > lo ? hi - lo : 1.0;
  Scalar F(g0.size()), M(g0.size());
  for (std::size_t p = 0; p < g0.size(); ++p) {
    F[p] = float((fixed.data[p] - lo) / range);
    M[p] = float((moving.data[p] - lo) / range);
  }
  smooth(g0, F, o.imageSigma);
  smooth(g0, M, o.imageSigma);
  const Eigen::Matrix3d A = fixed.affine.topLeftCorner<3, 3>(), Ai = A.inverse();
  // The pyramid.
  std::vector<Grid> grids{g0};
  std::vector<Scalar> Fs{F}, Ms{M};
  for (int l = 1; l < o.levels; ++l) {
    const Grid c = coarser(grids.back());
    Fs.push_back(restrictScalar(grids.back(), Fs.back(), c));
    Ms.push_back(restrictScalar(grids.back(), Ms.back(), c));
    grids.push_back(c);
  }
  Vector v(g0.size());
  if (initialVelocity) {
    if (initialVelocity->dims() != fixed.dims) throw InputError("demons: the initial velocity is on another grid");
    for (std::size_t p = 0; p < g0.size(); ++p) {
      const core::Image& im = initialVelocity->image();
      const Vec3 x = Ai * Vec3(im.data[p], im.data[g0.size() + p], im.data[2 * g0.size() + p]);
      for (int a = 0; a < 3; ++a) v.c[a][p] = float(x[a]);
    }
  }
  std::vector<Vector> vs{v};
  for (int l = 1; l < o.levels; ++l) vs.push_back(restrictVector(grids[l - 1], vs.back(), grids[l]));
  DemonsResult r{DisplacementField::zeros(fixed.dims, fixed.affine, "demons s"), DisplacementField::zeros(fixed.dims, fixed.affine, "demons v")};
  r.initialError = meanSquared(F, warp(g0, M, expMap(g0, v, o.squaringSteps)));
  Vector cur = vs.back();
  for (int l = o.levels - 1; l >= 0; --l) {
    double e0 = 0, e1 = 0;
    r.iterations += demonsLevel(grids[l], Fs[l], Ms[l], cur, o, e0, e1);
    if (l > 0) cur = prolongVector(grids[l], cur, grids[l - 1]);
  }
  const Vector s = expMap(g0, cur, o.squaringSteps);
  r.finalError = meanSquared(F, warp(g0, M, s));
  core::Image si = r.displacement.image(), vi = r.velocity.image();
  for (std::size_t p = 0; p < g0.size(); ++p) {
    const Vec3 sm = A * Vec3(s.c[0][p], s.c[1][p], s.c[2][p]), vm = A * Vec3(cur.c[0][p], cur.c[1][p], cur.c[2][p]);
    for (int a = 0; a < 3; ++a) {
      si.data[a * g0.size() + p] = float(sm[a]);
      vi.data[a * g0.size() + p] = float(vm[a]);
    }
  }
  r.displacement = DisplacementField(std::move(si), "demons s");
  r.velocity = DisplacementField(std::move(vi), "demons v");
  return r;
}

}  // namespace orosim::motion
